"""HQC-NBV quality from a reproduction's ``results.csv`` (no re-running): coverage after the
paper's view budgets (S1 16, S2 11, S3 13, S4 56) and views to 90 %, over the seeds of the
E4 arm (FA + CH, statevector, adaptive SPSA), beside the E5 baselines when present.

Run: ``.venv/bin/python benchmarks/quality_from_results.py DIR`` (DIR from ``hqcnbv reproduce``)
"""

from __future__ import annotations

import argparse
import csv
import statistics
from collections import defaultdict
from pathlib import Path

BUDGET = {"S1": 16, "S2": 11, "S3": 13, "S4": 56}
ARMS = ("E4:HQC-NBV", "E5:HQC-exact", "E5:Greedy", "E5:RH-NBV", "E5:Frontier")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=Path)
    args = ap.parse_args()
    runs: dict[tuple[str, str, str], dict[int, float]] = defaultdict(dict)
    with open(args.dir / "results.csv", newline="") as fh:
        for row in csv.DictReader(fh):
            if row["status"] != "ok" or row["kind"] != "episode":
                continue
            for arm in row["memberships"].split():
                if arm in ARMS:
                    runs[(arm, row["scene"], row["run_id"])][int(row["view"])] = \
                        float(row["coverage"])
    print(f"{'arm':14} {'scene':5} {'n':>3} {'coverage after budget':>24} {'views to 90%':>16}")
    for arm in ARMS:
        for scene, budget in BUDGET.items():
            eps = [v for (a, s, _), v in runs.items() if a == arm and s == scene]
            if not eps:
                continue
            cov = [ep[min(budget, max(ep))] for ep in eps]
            v90 = [min((k for k, c in ep.items() if c >= 0.9), default=None) for ep in eps]
            got = [v for v in v90 if v is not None]
            sd = statistics.stdev(cov) if len(cov) > 1 else 0.0
            v90s = f"{statistics.median(got):g} ({len(got)}/{len(eps)})" if got else \
                f"- (0/{len(eps)})"
            print(f"{arm:14} {scene:5} {len(eps):3d} {100 * statistics.mean(cov):13.1f} ± "
                  f"{100 * sd:4.1f} % @{budget:<3d} {v90s:>16}")


if __name__ == "__main__":
    main()
