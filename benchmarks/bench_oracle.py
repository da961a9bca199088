"""Oracle bound for S1-S4 (levels 0.9, 0.95): best cover, lower bound, greedy, sizes, times.

Usage: python benchmarks/bench_oracle.py [--time-limit-small 20] [--time-limit-large 40]
The time limits are HiGHS's own per level (S1-S3 small, S4 large), to keep the run short.

``--phases`` instead times the phases of ``oracle_bound(scene, exact=False)`` (how the
reproduction suite runs it) on each scene (a name ``resolve_scene`` knows: a built-in, a YAML
path or ``gen:KIND:SEED``): candidates, reduction, greedy and Lagrangian bound per level, and the
whole call, e.g. ``--phases --scenes benchmarks/tuning_scenes/T2.yaml,gen:rooms:3``.

``--rhnbv`` instead runs the rhnbv planner on the same scenes (seeds 0-2, 56 views at most,
coverage target 0.95) and prints what the bound is compared with: coverage after 11, 13, 16
and 56 views, views to 90 %, path length, termination, median plan time and tree size.
"""

from __future__ import annotations

import argparse
import json
import time

from hqcnbv.planners.oracle import oracle_bound
from hqcnbv.world.scene import load_scene


def bench_rhnbv(scenes: list[str], seeds: range) -> None:
    """rhnbv episodes: the figures the oracle bound is compared with."""
    import statistics

    from hqcnbv.loop.explore import explore
    from hqcnbv.planners import make_planner

    print(f"{'scene':5} {'seed':>4} {'c@11':>6} {'c@13':>6} {'c@16':>6} {'c@56':>6} "
          f"{'v90':>4} {'views':>5} {'path':>6} {'terminated':>11} {'plan_ms':>7} {'tree':>5}")
    for name in scenes:
        scene = load_scene(name)
        for seed in seeds:
            ep = explore(scene, make_planner("rhnbv"), max_views=56, seed=seed)
            cov = [v.coverage for v in ep.views]

            def at(n: int, cov: list[float] = cov) -> float:
                return cov[min(n, len(cov)) - 1]

            v90 = next((i + 1 for i, c in enumerate(cov) if c >= 0.9 - 1e-12), None)
            plan = [v.plan_time_s for v in ep.views[1:]]
            tree = [v.diagnostics.get("tree_size", 0) for v in ep.views[1:]]
            print(f"{name:5} {seed:>4} {at(11):>6.3f} {at(13):>6.3f} {at(16):>6.3f} "
                  f"{at(56):>6.3f} {v90!s:>4} {len(cov):>5} {ep.views[-1].path_length:>6.1f} "
                  f"{ep.terminated_by:>11} {1e3 * statistics.median(plan):>7.1f} "
                  f"{statistics.median(tree):>5.0f}", flush=True)


def bench_phases(scenes: list[str], repeat: int) -> None:
    """Wall time [s] of each phase of the oracle bound with ``exact=False`` (best of
    ``repeat``), and of the whole call."""
    import math

    from hqcnbv.experiments.scenes import resolve_scene
    from hqcnbv.planners.oracle import (
        OracleOptions,
        candidate_views,
        greedy_cover,
        lagrangian_bound,
        reduce_cover,
    )

    opts = OracleOptions(exact=False)
    print(f"{'scene':32} {'cands':>6} {'reduce':>6} {'greedy':>6} {'lagr':>6} {'total':>6}")
    for name in scenes:
        scene = resolve_scene(name, None)
        best: dict[str, float] = {}
        for _ in range(repeat):
            t: dict[str, float] = {}
            t0 = time.perf_counter()
            cands = candidate_views(scene, spacing=opts.spacing, headings=opts.headings,
                                    camera=opts.camera, clearance=opts.clearance)
            t["cands"] = time.perf_counter() - t0
            t0 = time.perf_counter()
            red = reduce_cover(cands.cover, cands.start_cells, prune=opts.prune,
                               merge=opts.merge)
            t["reduce"] = time.perf_counter() - t0
            t["greedy"] = t["lagr"] = 0.0
            for level in opts.levels:
                need = int(math.ceil(level * cands.n_free - 1e-9)) - int(cands.start_cells.size)
                if need <= 0 or int(red.weights.sum()) < need:
                    continue
                t0 = time.perf_counter()
                greedy_cover(red.mat, red.weights, need)
                t["greedy"] += time.perf_counter() - t0
                t0 = time.perf_counter()
                # its own greedy run included: the call is the same before and after `upper`
                lagrangian_bound(red.mat, red.weights, need, iterations=opts.lagrange_iterations)
                t["lagr"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            oracle_bound(scene, options=opts)
            t["total"] = time.perf_counter() - t0
            best = {k: min(v, best.get(k, math.inf)) for k, v in t.items()}
        print(f"{name:32} {best['cands']:>6.2f} {best['reduce']:>6.2f} {best['greedy']:>6.2f} "
              f"{best['lagr']:>6.2f} {best['total']:>6.2f}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scenes", default="S1,S2,S3,S4")
    ap.add_argument("--time-limit-small", type=float, default=20.0)
    ap.add_argument("--time-limit-large", type=float, default=40.0)
    ap.add_argument("--json", default=None, help="write every result here")
    ap.add_argument("--rhnbv", action="store_true", help="run the rhnbv episodes instead")
    ap.add_argument("--phases", action="store_true",
                    help="time the phases of the bound with exact=False instead")
    ap.add_argument("--repeat", type=int, default=1, help="--phases: best of this many runs")
    args = ap.parse_args()
    if args.phases:
        bench_phases(args.scenes.split(","), args.repeat)
        return
    if args.rhnbv:
        bench_rhnbv(args.scenes.split(","), range(3))
        return
    out = {}
    print(f"{'scene':5} {'level':>5} {'best':>4} {'lower':>5} {'by':>10} {'opt':>4} "
          f"{'greedy':>6} {'status':>8} {'cands':>6} {'pruned':>6} {'elems':>6} "
          f"{'build':>6} {'reduce':>6} {'solve':>6} {'total':>6}")
    for name in args.scenes.split(","):
        scene = load_scene(name)
        tl = args.time_limit_large if scene.width * scene.height > 400 else args.time_limit_small
        t0 = time.perf_counter()
        b = oracle_bound(scene, levels=(0.9, 0.95), time_limit=tl)
        total = time.perf_counter() - t0
        st = b.stats
        for lb in b.levels:
            print(f"{name:5} {lb.level:>5.2f} {lb.best_views!s:>4} {lb.lower_bound!s:>5} "
                  f"{lb.lower_bound_source:>10} {'yes' if lb.optimal else 'no':>4} "
                  f"{lb.greedy_views!s:>6} {lb.status:>8} {st['candidates']:>6} "
                  f"{st['candidates_after_pruning']:>6} {st['elements']:>6} "
                  f"{st['build_time_s']:>6.1f} {st['reduce_time_s']:>6.1f} "
                  f"{lb.solve_time_s:>6.1f} {total:>6.1f}", flush=True)
        out[name] = {**b.to_dict(), "total_time_s": total, "time_limit": tl}
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()
