"""HQC-NBV exploration quality: FA + CH on the statevector engine (the paper's setting).

For each scene, over seeds 0-9: coverage after the paper's view budget (16 views on S1, 11 on
S2, 13 on S3, 56 on S4) and the number of views to reach 90 % coverage (within a budget of
twice the paper's views). The paper reports 95.8 % (S1, 16 views), 95.5 % (S2, 11), 92.2 %
(S3, 13) and about four times S1's views for S4. For scale: an offline set cover that knows
the map needs about 11, 9, 11, 32 views for 95 %; a plain online greedy NBV took about 18, 10,
20, 46.

This takes minutes. Run subsets with ``--seeds`` and ``--scenes``; ``--optimizer exact``
samples the exact ground state instead of running the VQE.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_hqc_quality.py [--seeds 0 1]
[--scenes S1 S2]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

from hqcnbv.loop.explore import explore
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene

BUDGET = {"S1": 16, "S2": 11, "S3": 13, "S4": 56}
PAPER = {"S1": "95.8 %", "S2": "95.5 %", "S3": "92.2 %", "S4": "~4x S1's views"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(range(10)), help="seeds")
    ap.add_argument("--scenes", nargs="+", default=list(BUDGET), help="scenes (S1..S4)")
    ap.add_argument("--optimizer", default="adaptive-spsa", help="hqc optimizer")
    ap.add_argument("--options", default="{}", help="extra hqc options as JSON")
    ap.add_argument("--json", default=None, help="write the per-episode figures here")
    args = ap.parse_args()
    extra: dict[str, Any] = json.loads(args.options)
    rows = []
    per_episode: dict[str, Any] = {}
    for name in args.scenes:
        scene = load_scene(name)
        budget = BUDGET[name]
        covs, v90s = [], []
        t0 = time.perf_counter()
        for seed in args.seeds:
            planner = make_planner("hqc", {"ansatz": "FA", "hamiltonian": "CH",
                                           "engine": "statevector",
                                           "optimizer": args.optimizer,
                                           "reference_ground": False, **extra})
            ep = explore(scene, planner, max_views=2 * budget, seed=seed,
                         coverage_target=1.0, stall_views=None)
            c = [v.coverage for v in ep.views]
            cov_at = c[min(budget, len(c)) - 1]
            v90 = next((i + 1 for i, x in enumerate(c) if x >= 0.9), None)
            covs.append(cov_at)
            v90s.append(v90)
            per_episode[f"{name}/{seed}"] = {"coverage_at_budget": cov_at, "views_to_90": v90,
                                             "coverage": c}
            print(f"  {name} seed {seed}: {100 * cov_at:5.1f} % after {budget} views, "
                  f"90 % at view {v90}", flush=True)
        reached = [v for v in v90s if v is not None]
        rows.append((name, budget, statistics.mean(covs), min(covs), max(covs),
                     statistics.median(reached) if reached else None, len(reached),
                     len(v90s), time.perf_counter() - t0))
    print(f"\nHQC-NBV FA + CH, statevector, optimizer {args.optimizer}, seeds {args.seeds}")
    print("scene  views  coverage mean [min, max]     views to 90 % (median, reached)  "
          "paper        time")
    for name, budget, mean, lo, hi, v90, n_r, n, secs in rows:
        v = f"{v90:5.1f}" if v90 is not None else "  n/a"
        print(f"{name:5}  {budget:5d}  {100 * mean:5.1f} % [{100 * lo:5.1f}, {100 * hi:5.1f}]"
              f"      {v}  ({n_r}/{n})                     {PAPER[name]:12} {secs:6.0f} s")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(per_episode, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
