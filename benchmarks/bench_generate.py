"""The scene generator and the coverage ceiling: cost, repairs and ceilings.

Prints, per kind, the CPU time of ``generate`` and of ``ceiling`` (against the ceiling of S2
measured in the same run, since absolute times on a shared machine mean little), how often the
repair removed obstacles or filled cells, and the ceilings; then the ceilings of S1-S4 and of
the shipped real maps (the figures of the README's "Generated scenes" section).

Examples
--------
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_generate.py --seeds 30
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from hqcnbv.sensor.ceiling import ceiling
from hqcnbv.world import load_scene
from hqcnbv.world.generate import KINDS, generate

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=30, help="seeds per kind (from 0)")
    ap.add_argument("--size", type=float, nargs=2, default=(20.0, 20.0), metavar=("W", "H"))
    args = ap.parse_args()
    t0 = time.process_time()
    ceiling(load_scene("S2"))
    ref = time.process_time() - t0
    print(f"reference: ceiling of S2 {1000 * ref:.1f} ms CPU")
    for kind in KINDS:
        t0 = time.process_time()
        gens = [generate(kind, s, size=tuple(args.size)) for s in range(args.seeds)]
        t_gen = (time.process_time() - t0) / args.seeds
        t0 = time.process_time()
        ceils = [ceiling(g.scene).ceiling for g in gens]
        t_ceil = (time.process_time() - t0) / args.seeds
        removed = [g.repairs["removed"] for g in gens]
        filled = [g.repairs["filled_cells"] for g in gens]
        redrawn = sum(g.repairs["draws"] > 1 for g in gens)
        print(f"{kind:8s} generate {t_gen / ref:5.2f} x ref, ceiling {t_ceil / ref:5.2f} x ref; "
              f"redrawn {redrawn}, obstacles removed in {sum(r > 0 for r in removed)}, cells "
              f"filled in {sum(f > 0 for f in filled)} (at most {max(filled)}) of "
              f"{args.seeds}; ceiling min {min(ceils):.4f}, mean {np.mean(ceils):.4f}")
    for ref_name in ("S1", "S2", "S3", "S4", ROOT / "tests/data/maps/depot.yaml",
                     ROOT / "tests/data/maps/tb3_sandbox.yaml"):
        scene = load_scene(ref_name)
        c = ceiling(scene)
        print(f"{scene.name:12s} ceiling {100 * c.ceiling:6.2f} % ({c.n_visible} of {c.n_free} "
              f"free cells, {c.n_reachable} reachable cells)")


if __name__ == "__main__":
    main()
