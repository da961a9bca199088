"""The classical baselines over seeds: coverage after 11, 13, 16 and 56 views, views to 90 %,
path length and efficiency for rhnbv, frontier and greedy on S1-S4.

Each run: coverage target 0.95, at most 56 views (the paper's S4 budget; a run that reaches
95 % earlier keeps its final coverage for the later columns), seed ``i`` (a SeedSequence).
Figures are mean +- std over the seeds; views to 90 % is the median over the runs that reached
it, with the count. Path length and efficiency are at the end of the run.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_baselines.py [--seeds 10] [--workers 2]``
"""

from __future__ import annotations

import argparse
import statistics
from concurrent.futures import ProcessPoolExecutor

from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene

CHECKPOINTS = (11, 13, 16, 56)


def _one(job: tuple[str, str, int]) -> tuple[str, str, int, list[float], int | None, float,
                                               float | None, str, float]:
    planner, scene, seed = job
    ep = explore(load_scene(scene), make_planner(planner), coverage_target=0.95, max_views=56,
                 seed=seed)
    plan = [v.plan_time_s for v in ep.views[1:]]
    return (planner, scene, seed, [ep.coverage_after(n) for n in CHECKPOINTS], ep.views_to(0.9),
            ep.total_path_length, ep.efficiency, ep.terminated_by,
            statistics.median(plan) if plan else 0.0)


def _ms(xs: list[float]) -> str:
    if len(xs) < 2:
        return f"{xs[0]:.3f}" if xs else "-"
    return f"{statistics.mean(xs):.3f} ± {statistics.stdev(xs):.3f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--planners", default="rhnbv,frontier,greedy")
    ap.add_argument("--scenes", default="S1,S2,S3,S4")
    args = ap.parse_args()
    jobs = [(p, s, i) for p in args.planners.split(",") for s in args.scenes.split(",")
            for i in range(args.seeds)]
    with ProcessPoolExecutor(args.workers) as pool:
        out = list(pool.map(_one, jobs))
    print(f"{'planner':8} {'scene':5} " + " ".join(f"{'cov@' + str(n):>15}" for n in CHECKPOINTS)
          + f" {'views to 90%':>13} {'path':>15} {'efficiency':>15} {'plan ms':>8}  ended")
    for p in args.planners.split(","):
        for s in args.scenes.split(","):
            rows = [r for r in out if r[0] == p and r[1] == s]
            covs = [" ".join(f"{_ms([r[3][k] for r in rows]):>15}" for k in range(4))]
            v90 = [r[4] for r in rows if r[4] is not None]
            v90s = f"{statistics.median(v90):g} ({len(v90)}/{len(rows)})" if v90 else \
                f"- (0/{len(rows)})"
            eff = [r[6] for r in rows if r[6] is not None]
            ended = {}
            for r in rows:
                ended[r[7]] = ended.get(r[7], 0) + 1
            plan_ms = 1e3 * statistics.median(r[8] for r in rows)
            print(f"{p:8} {s:5} {covs[0]} {v90s:>13} {_ms([r[5] for r in rows]):>15} "
                  f"{_ms(eff):>15} {plan_ms:8.1f}  "
                  + ", ".join(f"{k} {v}" for k, v in sorted(ended.items())))


if __name__ == "__main__":
    main()
