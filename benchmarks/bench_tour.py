"""The ``tour`` planner: step time on S4 and the shipped maps, and views to 95 % against
``greedy`` and the oracle cover on the tuning split.

Usage: python benchmarks/bench_tour.py [--part time|views|both] [--views 60]

``time``: one tour episode per scene (S4, depot, tb3_sandbox; ``--views`` views at most),
the median planning step and its parts as the planner records them (frontier update, tour,
refinement), the incremental frontier update against a full recompute of the same structure
on the same maps, and greedy's median step on the same scene (all measured in this run, the
ratios printed).

``views``: on the tuning split only (T1-T3 and generated scenes from the tuning seed range),
views to 95 % coverage of ``tour`` (deterministic: one run) and ``greedy`` (seeds 0-2), and
the oracle's best cover at 95 % (``hqcnbv bound``; it reads the ground truth). Held-out
figures come from ``hqcnbv reproduce``, not from here.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from hqcnbv.experiments.scenes import resolve_scene
from hqcnbv.experiments.splits import tuning_scene_refs
from hqcnbv.loop.env import ExplorationEnv
from hqcnbv.loop.explore import explore
from hqcnbv.planners import make_planner
from hqcnbv.planners.oracle import oracle_bound
from hqcnbv.planners.tour import TourOptions
from hqcnbv.planners.tour.info import full_info

ROOT = Path(__file__).resolve().parents[1]
TIME_SCENES = ("S4", str(ROOT / "tests/data/maps/depot.yaml"),
               str(ROOT / "tests/data/maps/tb3_sandbox.yaml"))


def _ms(xs: list[float]) -> float:
    return 1e3 * statistics.median(xs) if xs else float("nan")


def bench_time(max_views: int) -> None:
    """Step times and the incremental-versus-full ratio."""
    print(f"{'scene':12} {'steps':>5} {'step':>7} {'update':>7} {'tour':>7} {'refine':>7} "
          f"{'full':>7} {'full/inc':>8} {'recomp':>6} {'clust':>5} {'greedy':>7} {'x greedy':>8}"
          "   [ms, medians]")
    for ref in TIME_SCENES:
        scene = resolve_scene(ref)
        env = ExplorationEnv(scene, max_views=max_views)
        planner = make_planner("tour")
        obs, _ = env.reset(seed=0)
        planner.reset(env.context, env.planner_rng)
        step, upd, tour, ref_t, full, recomp, clust = [], [], [], [], [], [], []
        opts = planner.options if isinstance(planner.options, TourOptions) else TourOptions()
        while not env.done:
            t0 = time.perf_counter()
            prop = planner.plan(obs)
            step.append(time.perf_counter() - t0)
            d = prop.diagnostics
            upd.append(float(d["frontier_time_s"]))
            tour.append(float(d.get("tour_time_s", 0.0)))
            ref_t.append(float(d.get("refine_time_s", 0.0)))
            recomp.append(int(d["n_recomputed"]))
            clust.append(int(d["n_clusters"]))
            t1 = time.perf_counter()
            full_info(obs.map, env.context, opts)
            full.append(time.perf_counter() - t1)
            obs = env.step(prop).observation
        name = Path(ref).stem
        greedy = explore(scene, make_planner("greedy"), max_views=max_views, seed=0)
        g_ms = _ms([v.plan_time_s for v in greedy.views[1:]])
        print(f"{name:12} {len(step):>5} {_ms(step):>7.1f} {_ms(upd):>7.1f} {_ms(tour):>7.1f} "
              f"{_ms(ref_t):>7.1f} {_ms(full):>7.1f} {_ms(full) / max(_ms(upd), 1e-9):>8.2f} "
              f"{statistics.median(recomp):>6.0f} {statistics.median(clust):>5.0f} "
              f"{g_ms:>7.1f} {_ms(step) / g_ms:>8.2f}", flush=True)


def _views_to(ep: object, level: float) -> int | None:
    cov = [v.coverage for v in ep.views]  # type: ignore[attr-defined]
    return next((i + 1 for i, c in enumerate(cov) if c >= level - 1e-12), None)


def bench_views(max_views: int, per_kind: int) -> None:
    """Views to 95 % on the tuning split: tour, greedy (3 seeds), the oracle cover."""
    print(f"{'scene':14} {'oracle':>6} {'tour':>5} {'greedy s0-2':>14} {'tour/oracle':>11} "
          f"{'greedy/oracle':>13} {'tour path':>9} {'greedy path':>11}")
    ratios_t, ratios_g = [], []
    for ref in tuning_scene_refs(per_kind):
        scene = resolve_scene(ref)
        ob = oracle_bound(scene, levels=(0.95,), time_limit=20.0).levels[0].best_views
        ep = explore(scene, make_planner("tour"), max_views=max_views, seed=0)
        vt = _views_to(ep, 0.95)
        greedy = [explore(scene, make_planner("greedy"), max_views=max_views, seed=s)
                  for s in range(3)]
        vg = [_views_to(e, 0.95) for e in greedy]
        miss = max_views + 1  # a run that never reaches 95 % counts as one more than the budget
        mt = vt or miss
        mg = statistics.mean(v or miss for v in vg)
        if ob:
            ratios_t.append(mt / ob)
            ratios_g.append(mg / ob)
        pg = statistics.mean(e.views[-1].path_length for e in greedy)
        label = Path(ref).stem if ref.endswith(".yaml") else ref
        print(f"{label:14} {ob!s:>6} {vt!s:>5} {'/'.join(map(str, vg)):>14} "
              f"{mt / ob if ob else float('nan'):>11.2f} {mg / ob if ob else float('nan'):>13.2f} "
              f"{ep.views[-1].path_length:>9.1f} {pg:>11.1f}", flush=True)
    print(f"mean ratio to the oracle cover: tour {statistics.mean(ratios_t):.2f}, greedy "
          f"{statistics.mean(ratios_g):.2f} (misses count as {max_views + 1} views)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--part", choices=("time", "views", "both"), default="both")
    ap.add_argument("--views", type=int, default=60, help="views per episode at most")
    ap.add_argument("--per-kind", type=int, default=2,
                    help="generated tuning scenes per kind (seeds 0..N-1)")
    args = ap.parse_args()
    if args.part in ("time", "both"):
        bench_time(args.views)
    if args.part in ("views", "both"):
        bench_views(args.views, args.per_kind)


if __name__ == "__main__":
    main()
