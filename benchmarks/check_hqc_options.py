"""Smoke matrix: the ``hqc`` planner explores every scene with every ansatz, Hamiltonian,
engine and optimizer option (one option changed at a time from the defaults; the aer
row with a noise model on request).

Short runs (``--views`` views, ``--iterations`` optimizer iterations) to show that each
combination works end to end through the loop; not a quality measurement.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/check_hqc_options.py [--views 3]``
"""

from __future__ import annotations

import argparse
import time

from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene

OPTIONS: dict[str, tuple[str, ...]] = {
    "ansatz": ("FA", "NE", "IG", "EG"),
    "hamiltonian": ("CH", "NC", "SQX"),
    "engine": ("statevector", "qiskit", "aer"),
    "optimizer": ("adaptive-spsa", "spsa", "cobyla", "powell", "exact"),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--views", type=int, default=3)
    ap.add_argument("--iterations", type=int, default=30)
    ap.add_argument("--scenes", nargs="+", default=["S1", "S2", "S3", "S4"])
    ap.add_argument("--noise", default=None,
                    help="noise model for the aer row, e.g. p1=0.001,p2=0.01,readout=0.02 "
                         "(density-matrix simulation: minutes per view)")
    args = ap.parse_args()
    print(f"{'scene':5} {'option':12} {'value':14} {'views':>5} {'coverage':>8} "
          f"{'fallbacks':>9} {'time s':>7}")
    for name in args.scenes:
        scene = load_scene(name)
        for key, values in OPTIONS.items():
            for value in values:
                opts = {key: value, "iterations": args.iterations}
                if key == "engine" and value == "aer" and args.noise:
                    opts["engine_options"] = {"noise": args.noise}
                t0 = time.perf_counter()
                ep = explore(scene, make_planner("hqc", opts), max_views=args.views, seed=0)
                print(f"{name:5} {key:12} {value:14} {len(ep.views):5d} {ep.final_coverage:8.3f} "
                      f"{sum(v.fallback for v in ep.views):9d} {time.perf_counter() - t0:7.1f}",
                      flush=True)


if __name__ == "__main__":
    main()
