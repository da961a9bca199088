"""Every team planner on S4 and both shipped maps: the Explore-Bench figures of one team
episode per (scene, start seed), as ``hqcnbv run --robots K`` would record them.

Prints, per scene and planner, the makespan to 90 % and 95 % coverage, the final coverage,
rounds, total path over all robots, overlap rate, spread of per-robot coverage and the median
plan time per round. An evaluation run: nothing here is tuned (the tuning split is
``benchmarks/tune_team.py``).

    PYTHONPATH=src python benchmarks/bench_team_maps.py [--robots 4] [--seeds 0] [--starts scene]
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

from hqcnbv.experiments.scenes import resolve_scene
from hqcnbv.loop import explore_team
from hqcnbv.planners import make_planner

SCENES = ("S4", "map:depot", "map:tb3_sandbox")
PLANNERS: dict[str, tuple[str, dict[str, Any]]] = {
    "independent": ("independent", {}),
    "coordinated": ("coordinated", {}),
    "coordinated-greedy": ("coordinated-greedy", {}),
    "joint-exact": ("joint-exact", {}),
    "joint-anneal": ("joint-anneal", {}),
    # 4 x (2 + 2) = 16 qubits, 10 Adam steps: the default 20 qubits take about 46 s a round
    # (bench_team.py --rounds)
    "hqc team 16q": ("hqc", {"formulation": "team", "iterations": 10,
                             "team": {"position_bits": 2, "heading_bits": 2}}),
    "coordinated pairmax": ("coordinated", {"travel": "pairmax"}),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=4)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--starts", default="scene", choices=("scene", "random"))
    ap.add_argument("--max-rounds", type=int, default=60)
    ap.add_argument("--scenes", nargs="+", default=list(SCENES))
    ap.add_argument("--planners", nargs="+", default=list(PLANNERS))
    args = ap.parse_args()
    print(f"K = {args.robots}, starts {args.starts}, seeds {args.seeds}, at most "
          f"{args.max_rounds} rounds")
    print(f"{'scene':<16} {'planner':<20} {'seed':>4} {'to 90 %':>8} {'to 95 %':>8} "
          f"{'final':>6} {'rounds':>6} {'path':>7} {'overlap':>7} {'spread':>6} "
          f"{'plan s':>7} {'wall s':>7}")
    for ref in args.scenes:
        scene = resolve_scene(ref, None)
        for label in args.planners:
            name, options = PLANNERS[label]
            for seed in args.seeds:
                t0 = time.perf_counter()
                ep = explore_team(scene, make_planner(name, options), robots=args.robots,
                                  starts=args.starts, max_views=args.max_rounds, seed=seed)
                wall = time.perf_counter() - t0
                m = ep.to_dict()["team"]["metrics"]
                assert ep.team is not None

                def lvl(key: str, m: dict[str, Any] = m) -> str:
                    v = m["makespan_to"][key]
                    return "-" if v is None else f"{v:.1f}"

                plan = statistics.median(r.plan_time_s for r in ep.team.rounds[1:])
                print(f"{ref:<16} {label:<20} {seed:>4} {lvl('0.9'):>8} {lvl('0.95'):>8} "
                      f"{100 * ep.final_coverage:>5.1f}% {m['n_rounds']:>6} "
                      f"{m['total_path']:>7.1f} {m['overlap_rate']:>7.3f} "
                      f"{m['coverage_spread']:>6.3f} {plan:>7.3f} {wall:>7.1f}", flush=True)


if __name__ == "__main__":
    main()
