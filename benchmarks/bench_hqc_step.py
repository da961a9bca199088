"""One full HQC planning step: features, Hamiltonian, 150 adaptive-SPSA iterations on the
10-qubit, 5-layer FA ansatz, 1024-shot readout, decode. Median time on ``statevector``
(target 50 ms on the 2-core machine) and the same step on ``aer`` beside it; the ratio is
printed. The step is also split: features alone, and the quantum part alone (optimise +
sample) on a fixed Hamiltonian.

The map is S1 after its start view. ``reference_ground`` (exact diagonalisation for the
diagnostics) is off in the timed step and timed separately.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_hqc_step.py [--repeats 7]``
"""

from __future__ import annotations

import argparse

import numpy as np

from _timing import median_ms
from hqcnbv.loop.world import World
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners import make_planner
from hqcnbv.planners.base import Observation, PlanningContext
from hqcnbv.quantum.exact import ground_energy
from hqcnbv.sensor.camera import Camera
from hqcnbv.world import load_scene


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7, help="timed repetitions per figure")
    args = ap.parse_args()
    scene = load_scene("S1")
    cam = Camera()
    motion = MotionModel(scene.width, scene.height, scene.resolution)
    world = World(scene, cam, motion)
    world.view(scene.start)
    ctx = PlanningContext(scene.width, scene.height, scene.resolution, cam, motion)
    m = world.map.copy()
    m.setflags(write=False)
    obs = Observation(m, scene.start, 1, ctx)

    results: dict[str, float] = {}
    for engine in ("statevector", "aer"):
        planner = make_planner("hqc", {"engine": engine, "reference_ground": False})
        planner.reset(ctx, np.random.default_rng(0))
        planner.plan(obs)  # warm-up (imports, circuit build, engine set-up)
        results[engine] = median_ms(lambda p=planner: p.plan(obs), args.repeats)
        if engine == "statevector":
            step = planner.step
            f = step.features(obs)
            h = step.hamiltonian(f)
            results["features"] = median_ms(lambda s=step: s.features(obs), args.repeats)
            results["quantum"] = median_ms(lambda s=step, h=h: s.solve(h), args.repeats)
            results["ground"] = median_ms(lambda h=h: ground_energy(h), 3)
    print("HQC planning step (S1 after the start view; 150 adaptive-SPSA iterations, "
          "1024 shots, FA, L=5, 10 qubits)")
    print(f"  statevector full step   {results['statevector']:8.1f} ms median  (target 50 ms)")
    print(f"    of which features     {results['features']:8.1f} ms")
    print(f"    of which optimise+read{results['quantum']:8.1f} ms")
    print(f"  aer full step           {results['aer']:8.1f} ms median")
    print(f"  aer / statevector       {results['aer'] / results['statevector']:8.1f} x")
    print(f"  exact ground energy (diagnostics, off above) {results['ground']:8.1f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
