"""The ``tour`` planner: step time on S4 and the shipped maps, and views to 95 % against
``greedy`` and the oracle cover on the tuning split.

Usage: python benchmarks/bench_tour.py [--part time|views|both] [--views 60] [--per-kind 2]
[--option KEY=VALUE ...] [--cache FILE.json] [--against-objective]

``time``: one tour episode per scene (S4, depot, tb3_sandbox; ``--views`` views at most),
the median planning step (wall clock and CPU time) and its parts as the planner records them
(frontier update, tour, refinement; CPU time), the incremental frontier update against a full
recompute of the same structure on the same maps, and greedy's median step on the same scene
(all measured in this run, the ratios printed), with the machine's load before and after.

``views``: on the tuning split only (T1-T3 and ``--per-kind`` generated scenes per kind from
the tuning seed range), views to 95 % coverage of ``tour`` (deterministic: one run; options
from ``--option``) and ``greedy`` (seeds 0-2), and the oracle's best cover at 95 % (``hqcnbv
bound``; it reads the ground truth), with the mean ratio to the oracle per kind. ``--cache``
keeps the oracle's and greedy's results between runs (they do not depend on the tour's
options). Held-out figures come from ``hqcnbv reproduce``, not from here.

``--against-objective`` (with ``--part views``): the held-out experiment's protocol on the
tuning split instead: every (scene, seed) for seeds 0-2 starts from its own random start
(:func:`hqcnbv.loop.starts.random_start`, master seed 2025, as ``hqcnbv reproduce``), the
same for ``tour``, ``greedy`` and the objective formulation (``hqc`` with ``{"formulation":
"objective"}``, its default CVaR-VQE on the statevector engine); views to 95 % (a run that
never reaches it counts at the budget, as the report does), the path to the scene's common
coverage level (the lowest final coverage of the three arms' runs, at most 95 %), and the
paired differences ``tour - greedy`` and ``tour - objective`` per (scene, seed), pooled with
the scene-level (cluster) bootstrap interval of the report. ``--cache`` keeps greedy's, the
objective's and the oracle's runs (the objective's cost about a second a view).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from hqcnbv.experiments.bootstrap import cluster_paired_difference
from hqcnbv.experiments.scenes import resolve_scene
from hqcnbv.experiments.splits import tuning_scene_refs
from hqcnbv.loop.env import ExplorationEnv
from hqcnbv.loop.explore import explore
from hqcnbv.loop.starts import random_start
from hqcnbv.planners import make_planner
from hqcnbv.planners.oracle import oracle_bound
from hqcnbv.planners.tour import TourOptions
from hqcnbv.planners.tour.info import full_info

ROOT = Path(__file__).resolve().parents[1]
TIME_SCENES = ("S4", str(ROOT / "tests/data/maps/depot.yaml"),
               str(ROOT / "tests/data/maps/tb3_sandbox.yaml"))


def _ms(xs: list[float]) -> float:
    return 1e3 * statistics.median(xs) if xs else float("nan")


def _step_times(scene: object, name: str, max_views: int, *, full: bool
                ) -> dict[str, list[float]]:
    """One episode of planner ``name`` (seed 0): wall and CPU time of every planning step, the
    tour's parts (CPU), and (``full``) the CPU time of a full recompute of the frontier
    structure on every map."""
    env = ExplorationEnv(scene, max_views=max_views)  # type: ignore[arg-type]
    planner = make_planner(name)
    obs, _ = env.reset(seed=0)
    planner.reset(env.context, env.planner_rng)
    out: dict[str, list[float]] = {k: [] for k in ("wall", "cpu", "update", "tour", "refine",
                                                   "full", "recomp", "clust")}
    opts = planner.options if isinstance(planner.options, TourOptions) else TourOptions()
    while not env.done:
        t0, c0 = time.perf_counter(), time.process_time()
        prop = planner.plan(obs)
        out["wall"].append(time.perf_counter() - t0)
        out["cpu"].append(time.process_time() - c0)
        d = prop.diagnostics
        if name == "tour":
            out["update"].append(float(d["frontier_cpu_time_s"]))
            out["tour"].append(float(d.get("tour_cpu_time_s", 0.0)))
            out["refine"].append(float(d.get("refine_cpu_time_s", 0.0)))
            out["recomp"].append(int(d["n_recomputed"]))
            out["clust"].append(int(d["n_clusters"]))
        if full:
            c1 = time.process_time()
            full_info(obs.map, env.context, opts, getattr(planner, "unseen", None))
            out["full"].append(time.process_time() - c1)
        obs = env.step(prop).observation
    return out


def bench_time(max_views: int) -> None:
    """Step times, the incremental-versus-full ratio and greedy's step on the same scene.

    Wall-clock medians depend on the machine's load (printed before and after); CPU medians
    (``time.process_time``, the process's own CPU time) much less so, and the parts and the
    full recompute are CPU times. The full recompute of the frontier structure and greedy's
    step are measured in the same run as references. The first step of each episode (numba
    kernels loaded or compiled) is left out of greedy's median; the tour's median keeps it.
    """
    print(f"load average (1, 5, 15 min): {os.getloadavg()}")
    print(f"{'scene':12} {'steps':>5} {'wall':>7} {'cpu':>7} {'update':>7} {'tour':>7} "
          f"{'refine':>7} {'full':>7} {'full/inc':>8} {'recomp':>6} "
          f"{'clust':>5} {'greedy':>7} {'g cpu':>7} {'cpu/g':>6}   [ms, medians; parts: CPU]")
    for ref in TIME_SCENES:
        scene = resolve_scene(ref)
        t = _step_times(scene, "tour", max_views, full=True)
        g = _step_times(scene, "greedy", max_views, full=False)
        name = Path(ref).stem
        print(f"{name:12} {len(t['wall']):>5} {_ms(t['wall']):>7.1f} {_ms(t['cpu']):>7.1f} "
              f"{_ms(t['update']):>7.1f} {_ms(t['tour']):>7.1f} {_ms(t['refine']):>7.1f} "
              f"{_ms(t['full']):>7.1f} {_ms(t['full']) / max(_ms(t['update']), 1e-9):>8.2f} "
              f"{statistics.median(t['recomp']):>6.0f} {statistics.median(t['clust']):>5.0f} "
              f"{_ms(g['wall'][1:]):>7.1f} {_ms(g['cpu'][1:]):>7.1f} "
              f"{_ms(t['cpu']) / _ms(g['cpu'][1:]):>6.2f}", flush=True)
    print(f"load average (1, 5, 15 min): {os.getloadavg()}")


def _views_to(ep: object, level: float) -> int | None:
    cov = [v.coverage for v in ep.views]  # type: ignore[attr-defined]
    return next((i + 1 for i, c in enumerate(cov) if c >= level - 1e-12), None)


def _kind(ref: str) -> str:
    """``T`` for T1-T3, else the generated kind (``gen:KIND:SEED``)."""
    return "T" if ref.endswith(".yaml") else ref.split(":")[1]


def _references(ref: str, max_views: int, cache: Path | None) -> dict[str, Any]:
    """The oracle cover at 95 % and greedy's runs (seeds 0-2) on ``ref``, read from (and
    written to) ``cache`` when given: they do not depend on the tour's options."""
    key = f"{ref}|{max_views}"
    store: dict[str, Any] = json.loads(cache.read_text()) if cache and cache.exists() else {}
    if key not in store:
        scene = resolve_scene(ref)
        ob = oracle_bound(scene, levels=(0.95,), time_limit=20.0).levels[0].best_views
        greedy = [explore(scene, make_planner("greedy"), max_views=max_views, seed=s)
                  for s in range(3)]
        store[key] = {"oracle": ob, "views": [_views_to(e, 0.95) for e in greedy],
                      "path": [e.views[-1].path_length for e in greedy]}
        if cache:
            cache.write_text(json.dumps(store, indent=1, sort_keys=True))
    return dict(store[key])


def bench_views(max_views: int, per_kind: int, options: dict[str, Any],
                cache: Path | None) -> None:
    """Views to 95 % on the tuning split: tour, greedy (3 seeds), the oracle cover; the mean
    ratio to the oracle per kind and over all."""
    print(f"tour options: {options or 'defaults'}")
    print(f"{'scene':14} {'oracle':>6} {'tour':>5} {'greedy s0-2':>14} {'tour/oracle':>11} "
          f"{'greedy/oracle':>13} {'tour path':>9} {'greedy path':>11}")
    miss = max_views + 1  # a run that never reaches 95 % counts as one more than the budget
    ratios: dict[str, list[tuple[float, float]]] = {}
    total_t, total_g = 0, 0.0
    for ref in tuning_scene_refs(per_kind):
        ref_data = _references(ref, max_views, cache)
        ob, vg = ref_data["oracle"], ref_data["views"]
        ep = explore(resolve_scene(ref), make_planner("tour", options), max_views=max_views,
                     seed=0)
        vt = _views_to(ep, 0.95)
        mt = vt or miss
        mg = statistics.mean(v or miss for v in vg)
        total_t, total_g = total_t + mt, total_g + mg
        if ob:
            ratios.setdefault(_kind(ref), []).append((mt / ob, mg / ob))
        label = Path(ref).stem if ref.endswith(".yaml") else ref
        end = "" if vt else f" (ends {100 * ep.views[-1].coverage:.1f} %)"
        print(f"{label:14} {ob!s:>6} {vt!s:>5} {'/'.join(map(str, vg)):>14} "
              f"{mt / ob if ob else float('nan'):>11.2f} {mg / ob if ob else float('nan'):>13.2f} "
              f"{ep.views[-1].path_length:>9.1f} {statistics.mean(ref_data['path']):>11.1f}"
              f"{end}", flush=True)
    every = [r for rs in ratios.values() for r in rs]
    for kind, rs in [*ratios.items(), ("all", every)]:
        print(f"mean ratio to the oracle cover, {kind:7}: tour "
              f"{statistics.mean(r[0] for r in rs):.2f}, greedy "
              f"{statistics.mean(r[1] for r in rs):.2f}")
    print(f"sum of views to 95 % (misses count {miss}): tour {total_t}, greedy (seed mean) "
          f"{total_g:.1f}")


MASTER_SEED = 2025  # the reproduction's master seed: the same random starts per seed index
SEEDS = (0, 1, 2)
OBJECTIVE: dict[str, Any] = {"formulation": "objective"}


def _load(cache: Path | None) -> dict[str, Any]:
    return json.loads(cache.read_text()) if cache and cache.exists() else {}


def _store(cache: Path | None, key: str, value: Any) -> None:
    """Add one entry to ``cache``, re-read first and replaced atomically, so that two runs
    sharing the file (one filling the objective's runs) lose nothing."""
    if cache is None:
        return
    store = _load(cache)
    store[key] = value
    tmp = cache.with_suffix(".tmp")
    tmp.write_text(json.dumps(store, indent=1, sort_keys=True))
    tmp.replace(cache)


def _run(ref: str, planner: str, options: dict[str, Any], seed: int, max_views: int
         ) -> dict[str, list[float]]:
    """One run from seed ``seed``'s random start: coverage and path length per view."""
    scene = resolve_scene(ref)
    scene = scene.with_start(random_start(scene, master_seed=MASTER_SEED, seed_index=seed))
    ep = explore(scene, make_planner(planner, dict(options)), max_views=max_views,
                 coverage_target=0.95,
                 seed=np.random.SeedSequence(entropy=MASTER_SEED, spawn_key=(seed,)))
    return {"coverage": [v.coverage for v in ep.views],
            "path": [v.path_length for v in ep.views]}


def _cached_run(cache: Path | None, ref: str, planner: str, options: dict[str, Any],
                seed: int, max_views: int) -> dict[str, list[float]]:
    key = f"random-start|{ref}|{max_views}|{planner}|{json.dumps(options, sort_keys=True)}|{seed}"
    hit = _load(cache).get(key)
    if hit is None:
        hit = _run(ref, planner, options, seed, max_views)
        _store(cache, key, hit)
    return dict(hit)


def _first(run: dict[str, list[float]], level: float) -> int | None:
    return next((i + 1 for i, c in enumerate(run["coverage"]) if c >= level - 1e-12), None)


def bench_against(max_views: int, per_kind: int, options: dict[str, Any],
                  cache: Path | None) -> None:
    """``tour`` against greedy and the objective formulation under the held-out protocol (the
    module docstring's ``--against-objective``)."""
    print(f"tour options: {options or 'defaults'}; {max_views} views, seeds {SEEDS}, random "
          f"starts (master seed {MASTER_SEED}); miss = {max_views} (the budget)")
    print(f"{'scene':14} {'oracle':>6} {'tour':>12} {'greedy':>12} {'objective':>12} "
          f"{'level':>6} {'tour path':>17} {'greedy path':>17} {'obj path':>17}")
    arms = ("tour", "greedy", "objective")
    views: dict[str, dict[str, dict[int, float]]] = {a: {} for a in arms}
    paths: dict[str, dict[str, dict[int, float]]] = {a: {} for a in arms}
    ratio: dict[str, list[list[float]]] = {}
    for ref in tuning_scene_refs(per_kind):
        okey = f"oracle|{ref}"
        ob = _load(cache).get(okey)
        if ob is None:
            ob = oracle_bound(resolve_scene(ref), levels=(0.95,),
                              time_limit=20.0).levels[0].best_views
            _store(cache, okey, ob)
        runs = {"tour": [_run(ref, "tour", options, s, max_views) for s in SEEDS],
                "greedy": [_cached_run(cache, ref, "greedy", {}, s, max_views) for s in SEEDS],
                "objective": [_cached_run(cache, ref, "hqc", OBJECTIVE, s, max_views)
                              for s in SEEDS]}
        finals = [r["coverage"][-1] for rs in runs.values() for r in rs]
        level = round(min(0.95, math.floor(min(finals) / 0.001 + 1e-9) * 0.001), 6)
        cells = []
        for a in arms:
            vs = [_first(r, 0.95) for r in runs[a]]
            ps = [r["path"][(_first(r, level) or len(r["path"])) - 1] for r in runs[a]]
            views[a][ref] = {s: float(v or max_views) for s, v in zip(SEEDS, vs, strict=True)}
            paths[a][ref] = dict(zip(SEEDS, ps, strict=True))
            cells.append("/".join("-" if v is None else str(v) for v in vs))
        if ob:
            for a in arms:
                hits = [v / ob for r in runs[a] if (v := _first(r, 0.95)) is not None]
                ratio.setdefault(f"{a}|{_kind(ref)}", []).append(hits)
        label = Path(ref).stem if ref.endswith(".yaml") else ref
        path_cells = ["/".join(f"{p:.0f}" for p in paths[a][ref].values()) for a in arms]
        print(f"{label:14} {ob!s:>6} {cells[0]:>12} {cells[1]:>12} {cells[2]:>12} "
              f"{100 * level:>5.1f}% {path_cells[0]:>17} {path_cells[1]:>17} "
              f"{path_cells[2]:>17}", flush=True)
    for a in arms:
        allv = [v for sc in views[a].values() for v in sc.values()]
        allp = [p for sc in paths[a].values() for p in sc.values()]
        print(f"{a:10} views to 95 % (mean over runs) {statistics.mean(allv):6.2f}, path to "
              f"the common level {statistics.mean(allp):6.1f}")
    for other in arms[1:]:
        for name, table in (("views to 95 %", views), ("path to the common level", paths)):
            iv = cluster_paired_difference(table["tour"], table[other])
            text = "no pairs" if iv is None else iv.fmt(2, signed=True)
            print(f"tour - {other}, {name}: {text} ({len(table['tour'])} scenes)")
    print("views to 95 % over the oracle cover (runs that reach 95 %; mean over scenes of "
          "their runs' mean):")
    for key, per_scene in ratio.items():
        reached = [x for x in per_scene if x]
        n_hit, n_all = sum(map(len, per_scene)), len(per_scene) * len(SEEDS)
        mean = (f"{statistics.mean(statistics.mean(x) for x in reached):.2f}" if reached
                else "-")
        arm, kind = key.split("|")
        print(f"  {arm:10} {kind:8} {mean:>5} ({n_hit} of {n_all} runs)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--part", choices=("time", "views", "both"), default="both")
    ap.add_argument("--views", type=int, default=60, help="views per episode at most")
    ap.add_argument("--per-kind", type=int, default=2,
                    help="generated tuning scenes per kind (seeds 0..N-1)")
    ap.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                    help="a tour option for the views part (VALUE as YAML); repeatable")
    ap.add_argument("--cache", type=Path, default=None,
                    help="JSON file keeping the oracle's and greedy's results between runs")
    ap.add_argument("--against-objective", action="store_true",
                    help="views part: the held-out protocol against greedy and the objective "
                         "formulation (module docstring)")
    args = ap.parse_args()
    options = {k: yaml.safe_load(v) for k, v in (o.split("=", 1) for o in args.option)}
    if args.part in ("time", "both"):
        bench_time(args.views)
    if args.part in ("views", "both") and args.against_objective:
        bench_against(args.views, args.per_kind, options, args.cache)
    elif args.part in ("views", "both"):
        bench_views(args.views, args.per_kind, options, args.cache)


if __name__ == "__main__":
    main()
