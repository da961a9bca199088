"""Tuning harness of the ranked-decoding defaults (tuning scenes T1-T3 only, never S1-S4).

Prints, per scene, the mean [min, max] coverage after ``VIEWS`` views over the seeds, the median
views to 90 % (999 = not reached within 3x the views), the mean frequency of the majority-vote
bitstring and the wall time.

Run (one configuration per call; planner options as JSON)::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/tune_ranked.py '{"optimizer": "exact"}'
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/tune_ranked.py \\
        '{"optimizer_options": {"decay": true, "target_magnitude": 0.3}}' --seeds 0 1 2
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene

HERE = Path(__file__).parent / "tuning_scenes"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("options", nargs="?", default="{}", help="hqc planner options (JSON)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--scenes", nargs="+", default=["T1", "T2", "T3"])
    ap.add_argument("--views", type=int, default=15)
    args = ap.parse_args()
    opts = json.loads(args.options)
    for name in args.scenes:
        scene = load_scene(HERE / f"{name}.yaml")
        covs, v90s, freqs = [], [], []
        t0 = time.perf_counter()
        for seed in args.seeds:
            ep = explore(scene, make_planner("hqc", opts), max_views=3 * args.views, seed=seed)
            covs.append(ep.coverage_after(args.views))
            v90s.append(ep.views_to(0.9) or 999)
            freqs.append(np.mean([v.diagnostics.get("frequency", 0.0) for v in ep.views[1:]]))
        print(f"{name} cov@{args.views} {np.mean(covs):.3f} [{min(covs):.3f},{max(covs):.3f}] "
              f"v90 {np.median(v90s)} freq {np.mean(freqs):.3f} "
              f"t {time.perf_counter() - t0:.1f}s", flush=True)


if __name__ == "__main__":
    main()
