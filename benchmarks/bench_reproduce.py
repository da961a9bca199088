"""How long the full default reproduction takes on this machine (statevector, and on aer).

By default this *measures a sample and extrapolates* (clearly labelled): for every cost class
of the default suite (planner, engine, optimizer, scene) one seed-0 run with a short view
budget is timed; the time per view of each class, times the view budget of every task of that
class, summed and divided by the number of workers, estimates the suite's wall time. This is an
upper bound for runs that stop early (stalling, planner done) and ignores pool start-up. The
oracle bound is estimated from its build time plus its solver limit per level unless
``--oracle`` measures it.

The ``aer`` line replaces the time per view of every ``hqc`` class (except the ``exact``
optimizer control, kept as measured) by the one measured with ``engine="aer"`` on the same
scene. Oracle bounds are measured when the suite computes them without the MILP (the
default), else estimated from the solver's time limit. One short warm-up run first pays the
one-off costs (imports, loading the compiled kernel) that a worker pays once, not per view.

``--full`` runs ``hqcnbv reproduce`` (default suite, 10 seeds) for real into a temporary
directory and prints the MEASURED wall time (15 minutes target on 2 cores), then the sample
estimate and, beside the measured time, the aer time EXTRAPOLATED from it: measured time x
(sampled aer suite cost / sampled statevector suite cost).

    .venv/bin/python benchmarks/bench_reproduce.py [--sample-views 5] [--workers 2] [--full]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from collections import defaultdict
from typing import Any

from hqcnbv.experiments import build_tasks, default_suite, execute_task
from hqcnbv.experiments.experiment_table import BOUND_PLANNER
from hqcnbv.experiments.tasks import TaskSpec

TARGET_S = 15 * 60.0


def cost_class(t: TaskSpec) -> tuple[str, str, str, str]:
    o = t.config.get("options") or {}
    return (t.planner, str(o.get("engine", "")), str(o.get("optimizer", "")), t.scene)


def sample(t: TaskSpec, views: int, **override: Any) -> tuple[float, str]:
    """Seconds per view of ``t`` run with a budget of ``views`` (and option overrides)."""
    cfg = json.loads(json.dumps(dict(t.config)))
    cfg["max_views"] = min(views, int(cfg["max_views"]))
    cfg["options"] = {**cfg["options"], **override}
    t0 = time.perf_counter()
    rec = execute_task("bench", cfg)
    wall = time.perf_counter() - t0
    if rec["status"] != "ok":
        return float("nan"), rec["error"]["message"].splitlines()[0][:90]
    n = len(rec["episode"]["views"])
    return wall / max(1, n), f"{n} views"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sample-views", type=int, default=5, help="view budget of each sample")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="workers the suite would run on")
    ap.add_argument("--seeds", type=int, default=10, help="seeds of the estimated suite")
    ap.add_argument("--oracle", action="store_true", help="measure the oracle bound too")
    ap.add_argument("--full", action="store_true", help="run the real suite and time it")
    args = ap.parse_args()

    measured = None
    if args.full:
        from hqcnbv.cli import reproduce

        out = tempfile.mkdtemp(prefix="bench_reproduce_")
        ns = argparse.Namespace(
            out=out, seeds=args.seeds, master_seed=2025, only=None, quick=False, engine=None,
            iterations=None, workers=args.workers, scheduler=None, dask_local=None,
            max_tasks=None, no_retry_failed=False, no_progress=True, no_report=False)
        t0 = time.perf_counter()
        code = reproduce.run(ns)
        measured = time.perf_counter() - t0
        print(f"MEASURED full suite ({args.seeds} seeds, {args.workers} workers, statevector): "
              f"{measured:.1f} s = {measured / 60:.1f} min (target 15 min; ratio "
              f"{measured / TARGET_S:.2f}); exit {code}; output {out}")
    tasks = build_tasks(default_suite(seeds=args.seeds))
    groups: dict[tuple[str, str, str, str], list[TaskSpec]] = defaultdict(list)
    for t in tasks:
        groups[cost_class(t)].append(t)
    per_view: dict[tuple[str, str, str, str], float] = {}
    aer_per_view: dict[str, float] = {}
    print(f"default suite: {len(tasks)} tasks, {len(groups)} cost classes; sampling "
          f"{args.sample_views} views per class (seed 0)")
    warm = min((t for t in tasks if t.planner == "hqc"
                and (t.config.get("options") or {}).get("engine") == "statevector"),
               key=lambda x: x.seed_index)
    sample(warm, 1)  # warm-up: imports and the compiled kernel, paid once per worker
    total = total_aer = 0.0
    missing = []
    for key, ts in sorted(groups.items()):
        t = min(ts, key=lambda x: x.seed_index)
        if key[0] == BOUND_PLANNER:
            if args.oracle or not (t.config.get("options") or {}).get("exact", True):
                t0 = time.perf_counter()
                rec = execute_task("bench", dict(t.config))
                est = time.perf_counter() - t0
                how = "measured" if rec["status"] == "ok" else "failed"
            else:
                limit = 60.0
                est = limit * len(t.config.get("levels", (0.9, 0.95))) + 10.0
                how = "estimated: solver limit per level + 10 s build"
            print(f"  {key[0]:9s} {key[3]}: {est:7.1f} s per bound ({how})")
            total += est * len(ts)
            total_aer += est * len(ts)
            continue
        spv, note = sample(t, args.sample_views)
        per_view[key] = spv
        views = sum(int(x.config["max_views"]) for x in ts)
        print(f"  {'/'.join(k for k in key[:3] if k):32s} {key[3]}: {1000 * spv:8.1f} ms/view "
              f"({note}) x {views} views in {len(ts)} runs")
        if spv != spv:  # nan: the planner failed
            missing.append(key)
            continue
        total += spv * views
        aer = spv
        if key[0] == "hqc" and key[1] != "aer" and key[2] != "exact":
            if key[3] not in aer_per_view:
                aer_per_view[key[3]], note = sample(t, args.sample_views, engine="aer")
                print(f"  {'hqc/aer':32s} {key[3]}: {1000 * aer_per_view[key[3]]:8.1f} ms/view "
                      f"({note})")
            aer = aer_per_view[key[3]]
        total_aer += aer * views
    wall = total / max(1, args.workers)
    wall_aer = total_aer / max(1, args.workers)
    print(f"EXTRAPOLATED full suite, statevector: {wall:.0f} s = {wall / 60:.1f} min on "
          f"{args.workers} workers (target 15 min; ratio {wall / TARGET_S:.2f})")
    print(f"EXTRAPOLATED full suite, aer engine:  {wall_aer:.0f} s = {wall_aer / 60:.1f} min "
          f"(aer/statevector ratio {wall_aer / wall if wall else float('nan'):.2f}; aer "
          f"per view sampled on {sorted(aer_per_view)})")
    if measured is not None and total:
        aer_s = measured * total_aer / total
        print(f"MEASURED statevector {measured:.0f} s = {measured / 60:.1f} min; aer "
              f"EXTRAPOLATED from it (x {total_aer / total:.2f}): {aer_s:.0f} s = "
              f"{aer_s / 60:.1f} min")
    hqc = [v for k, v in per_view.items() if k[0] == "hqc" and k[1] == "statevector"
           and k[2] == "adaptive-spsa" and v == v]
    if hqc:
        print(f"hqc statevector time per view of an episode: median "
              f"{1000 * statistics.median(hqc):.0f} ms (planning incl. the diagnostics' exact "
              f"ground energy, sensing, records; the planning step alone: bench_hqc_step.py)")
    if missing:
        print(f"not estimated (planner failed): {missing}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
