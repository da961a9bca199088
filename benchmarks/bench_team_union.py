"""Union against pairwise: how far the team cost's pairwise estimate of the chosen views' new
cells (``sum_i g_i - sum_{i<j} |V_i & V_j|``) falls below their true union, per round of
``joint-exact`` on the tuning scenes T1-T3 with random starts.

    PYTHONPATH=src python benchmarks/bench_team_union.py [--seeds 4]
"""

from __future__ import annotations

import argparse

import numpy as np

from hqcnbv.loop import explore_team
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--robots", type=int, nargs="+", default=[2, 4])
    args = ap.parse_args()
    for k in args.robots:
        rel: list[float] = []
        under = 0
        for name in ("T1", "T2", "T3"):
            scene = load_scene(f"benchmarks/tuning_scenes/{name}.yaml")
            for seed in range(args.seeds):
                ep = explore_team(scene, make_planner("joint-exact"), robots=k,
                                  starts="random", max_views=80, seed=seed)
                assert ep.team is not None
                for r in ep.team.rounds[1:]:
                    d = r.diagnostics
                    if d.get("union_gain", 0) > 0:
                        rel.append((d["union_gain"] - d["pairwise_gain"]) / d["union_gain"])
                        under += d["union_gain"] > d["pairwise_gain"]
        a = np.array(rel)
        print(f"K = {k}: {a.size} rounds (T1-T3 x {args.seeds} random-start seeds); the "
              f"pairwise estimate is below the union in {under}; (union - pairwise) / union "
              f"median {np.median(a):.4f}, mean {a.mean():.4f}, max {a.max():.4f}")


if __name__ == "__main__":
    main()
