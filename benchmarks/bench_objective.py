"""Issue 10's targets for the ``hqc`` planner's objective formulation (default options).

Parts (``--parts``, all by default):

- ``decision``: the share of planning steps whose decision equals the argmin of ``J``, on the
  statevector engine with the default budget, per run (scene x seed) on T1-T3 and S1-S4, and
  the ``random-shots`` control's share *on the same steps* (each step's ``J``, as many uniform used
  codes as the circuit gets shots, the lowest kept; its own generator): the paired difference
  over runs with its 95 % bootstrap interval (target: at least 0.90, and the interval above 0).
- ``coverage``: coverage after the paper's budgets (S1@16, S2@11, S3@13, S4@56) and path
  length to 90 % coverage against ``greedy`` on S1-S4, paired by seed (runs go on to twice
  the budget, so that 90 % can be reached; a run that never reaches it has no path figure).
- ``maps``: on the shipped real maps (depot, tb3_sandbox), whether the objective planner
  reaches 95 % of the coverage ``greedy`` ends with within greedy's view count + 20 %.
- ``timing``: the planning step on S1 (statevector, default budget): median per part
  (features, candidate paths, J, optimisation, readout) and in total, the same on Aer (its
  default budget: adaptive SPSA, 167 iterations) beside it, and greedy's step as the
  reference measured in the same run (the machine may be shared: read the ratio).

    python benchmarks/bench_objective.py                      # everything, 10 seeds
    python benchmarks/bench_objective.py --quick              # 2 seeds, fewer scenes
    python benchmarks/bench_objective.py --parts timing --seeds 1

The decision rates of the ``decision`` part come from the same runs as the ``coverage`` part
on S1-S4.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.experiments.bootstrap import Interval, excludes_zero, paired_difference
from hqcnbv.loop import Episode, ExplorationEnv
from hqcnbv.planners import make_planner
from hqcnbv.planners.hqc.objective.solve import solve_random_shots
from hqcnbv.planners.hqc.objective.step import TIMING_KEYS
from hqcnbv.world import load_scene
from hqcnbv.world.scenemodel import Scene

ROOT = Path(__file__).resolve().parent
TUNING = ROOT / "tuning_scenes"
MAPS = ROOT.parent / "tests" / "data" / "maps"
BUDGETS = {"S1": 16, "S2": 11, "S3": 13, "S4": 56, "T1": 16, "T2": 16, "T3": 16}
OBJECTIVE: dict[str, Any] = {"formulation": "objective"}
PARTS = ("decision", "coverage", "maps", "timing")


def scene_of(name: str) -> Scene:
    """A built-in scene, a tuning scene (T1-T3) or a shipped map (``depot``,
    ``tb3_sandbox``)."""
    if name.upper().startswith("T") and (TUNING / f"{name.upper()}.yaml").exists():
        return load_scene(TUNING / f"{name.upper()}.yaml")
    if (MAPS / f"{name}.yaml").exists():
        return load_scene(MAPS / f"{name}.yaml")
    return load_scene(name)


def episode(scene: Scene, planner: str, options: dict[str, Any], seed: int, max_views: int,
            step_hook: Callable[[Any], None] | None = None) -> Episode:
    """One run through the loop's step API; ``step_hook(planner)`` after every plan."""
    env = ExplorationEnv(scene, max_views=max_views)
    p = make_planner(planner, options)
    obs, _ = env.reset(seed=seed)
    p.reset(env.context, env.planner_rng)
    while not env.done:
        t = time.perf_counter()
        prop = p.plan(obs)
        dt = time.perf_counter() - t
        if step_hook is not None:
            step_hook(p)
        obs = env.step(prop, plan_time_s=dt).observation
    return env.episode(p)


def path_to(ep: Episode, level: float) -> float:
    """Path length [units] when coverage first reaches ``level`` (NaN if never)."""
    k = ep.views_to(level)
    return ep.views[k - 1].path_length if k else math.nan


def fmt(iv: Interval | None, digits: int = 1, scale: float = 1.0, unit: str = "") -> str:
    return iv.fmt(digits, scale, unit, signed=True) if iv is not None else "n/a"


# -- decision and coverage -----------------------------------------------------------------

def objective_runs(scenes: list[str], seeds: int) -> dict[tuple[str, int], dict[str, Any]]:
    """The objective planner's runs with, per run, its decision rate, the random-shots rate
    on the same steps, the coverage after the budget and the path to 90 %."""
    out: dict[tuple[str, int], dict[str, Any]] = {}
    for name in scenes:
        scene = scene_of(name)
        budget = BUDGETS.get(name, 16)
        for seed in range(seeds):
            control: list[bool] = []
            rng = np.random.default_rng([seed, 10])
            seen: list[Any] = [None]

            def hook(p: Any, control: list[bool] = control, rng: Any = rng,
                     seen: list[Any] = seen) -> None:
                cost = p.step.last_cost
                if cost is not None and cost is not seen[0]:  # a step that built J
                    seen[0] = cost
                    sol = solve_random_shots(cost.diagonal, p.options.shots, rng,
                                             codes=cost.used_codes())
                    control.append(cost.diagonal.rank(sol.code) == 0)

            t = time.perf_counter()
            ep = episode(scene, "hqc", OBJECTIVE, seed, 2 * budget, hook)
            steps = [v.diagnostics for v in ep.views[1:] if "decision_is_argmin" in v.diagnostics]
            out[(name, seed)] = {
                "rate": float(np.mean([d["decision_is_argmin"] for d in steps])),
                "control": float(np.mean(control)), "steps": len(steps),
                "coverage": ep.coverage_after(budget), "p90": path_to(ep, 0.9),
                "p_argmin": float(np.mean([d["p_argmin"] for d in steps])),
                "ends": ep.terminated_by, "wall": time.perf_counter() - t,
            }
            print(f"  {name} seed {seed}: decision = argmin {out[(name, seed)]['rate']:.2f} "
                  f"(random-shots {out[(name, seed)]['control']:.2f}, {len(steps)} steps), "
                  f"coverage@{budget} {100 * out[(name, seed)]['coverage']:.1f} %, "
                  f"{out[(name, seed)]['wall']:.1f} s", flush=True)
    return out


def report_decision(runs: dict[tuple[str, int], dict[str, Any]]) -> None:
    keys = sorted(runs)
    rate = [runs[k]["rate"] for k in keys]
    control = [runs[k]["control"] for k in keys]
    n_steps = sum(runs[k]["steps"] for k in keys)
    pooled = sum(runs[k]["rate"] * runs[k]["steps"] for k in keys) / max(n_steps, 1)
    d = paired_difference(rate, control)
    print(f"\ndecision = argmin J (statevector, default budget), {len(keys)} runs, "
          f"{n_steps} steps:")
    for name in sorted({k[0] for k in keys}):
        ks = [k for k in keys if k[0] == name]
        print(f"  {name}: {np.mean([runs[k]['rate'] for k in ks]):.3f} "
              f"(random-shots {np.mean([runs[k]['control'] for k in ks]):.3f}; final-state "
              f"p(argmin) {np.mean([runs[k]['p_argmin'] for k in ks]):.3f})")
    ends = sorted({runs[k]["ends"] for k in keys})
    counts = {e: sum(runs[k]["ends"] == e for k in keys) for e in ends}
    print(f"  runs end by: {counts} (stalled: "
          f"{'none' if not counts.get('stalled') else counts['stalled']})")
    print(f"  all: mean over runs {np.mean(rate):.3f}, pooled over steps {pooled:.3f} "
          f"(target >= 0.90: {'met' if np.mean(rate) >= 0.9 else 'MISSED'}); random-shots "
          f"{np.mean(control):.3f}; paired difference {fmt(d, 3)} "
          f"(interval above 0: {excludes_zero(d)})")


def report_coverage(runs: dict[tuple[str, int], dict[str, Any]], scenes: list[str],
                    seeds: int) -> None:
    print("\nagainst greedy, paired by seed (coverage after the paper's budget; path to 90 %):")
    for name in scenes:
        budget = BUDGETS[name]
        scene = scene_of(name)
        g_cov, g_p90, o_cov, o_p90 = [], [], [], []
        for seed in range(seeds):
            ep = episode(scene, "greedy", {}, seed, 2 * budget)
            g_cov.append(ep.coverage_after(budget))
            g_p90.append(path_to(ep, 0.9))
            o_cov.append(runs[(name, seed)]["coverage"])
            o_p90.append(runs[(name, seed)]["p90"])
        dc, dp = paired_difference(o_cov, g_cov), paired_difference(o_p90, g_p90)
        miss = (sum(math.isnan(v) for v in o_p90), sum(math.isnan(v) for v in g_p90))
        print(f"  {name}@{budget}: coverage {100 * np.mean(o_cov):.1f} % vs greedy "
              f"{100 * np.mean(g_cov):.1f} %, difference {fmt(dc, 1, 100, ' pp')} "
              f"(target >= 0: {'met' if dc and dc.estimate >= 0 else 'MISSED'}); path to 90 % "
              f"{np.nanmean(o_p90):.1f} vs {np.nanmean(g_p90):.1f}, difference {fmt(dp)} "
              f"(target <= 0: {'met' if dp and dp.estimate <= 0 else 'MISSED'}; runs "
              f"without 90 %: {miss[0]} / {miss[1]})", flush=True)


# -- real maps -----------------------------------------------------------------------------

def report_maps(seeds: int) -> None:
    print("\nreal maps: the objective planner's coverage within greedy's views + 20 %:")
    for name in ("depot", "tb3_sandbox"):
        scene = scene_of(name)
        ok = 0
        for seed in range(seeds):
            g = episode(scene, "greedy", {}, seed, 400)
            cap = math.ceil(1.2 * len(g.views))
            o = episode(scene, "hqc", OBJECTIVE, seed, cap)
            best = max(v.coverage for v in o.views)
            hit = best >= 0.95 * g.final_coverage - 1e-12
            ok += hit
            print(f"  {name} seed {seed}: greedy {100 * g.final_coverage:.1f} % in "
                  f"{len(g.views)} views ({g.terminated_by}); objective {100 * best:.1f} % "
                  f"within {cap} ({o.terminated_by}, {len(o.views)} views), needs "
                  f"{100 * 0.95 * g.final_coverage:.1f} %: {'met' if hit else 'MISSED'}",
                  flush=True)
        print(f"  {name}: {ok}/{seeds} seeds meet the target")


# -- timing --------------------------------------------------------------------------------

def step_timings(options: dict[str, Any], seed: int, views: int
                 ) -> tuple[dict[str, float], float]:
    """Median per-part timings [ms] and the median planning step [ms] on S1."""
    ep = episode(load_scene("S1"), "hqc", options, seed, views)
    steps = [v for v in ep.views[1:] if "timings" in v.diagnostics]
    parts = {k: 1e3 * statistics.median(v.diagnostics["timings"][k] for v in steps)
             for k in TIMING_KEYS}
    return parts, 1e3 * statistics.median(v.plan_time_s for v in steps)


def report_timing(seeds: int, views: int) -> None:
    ref = episode(load_scene("S1"), "greedy", {}, 0, views)
    greedy_ms = 1e3 * statistics.median(v.plan_time_s for v in ref.views[1:])
    print(f"\nplanning step on S1 (median over {views - 1} steps x {seeds} seed(s)) [ms]; "
          f"greedy's step in the same run: {greedy_ms:.1f} ms")
    rows = []
    for label, options in (("statevector", OBJECTIVE),
                           ("aer", {**OBJECTIVE, "engine": "aer"})):
        per = [step_timings(options, seed, views) for seed in range(seeds)]
        parts = {k: statistics.median(p[0][k] for p in per) for k in TIMING_KEYS}
        total = statistics.median(p[1] for p in per)
        rows.append((label, parts, total))
    names = [k.removesuffix("_time_s") for k in TIMING_KEYS]
    print("  " + f"{'engine':<12}" + "".join(f"{n:>14}" for n in names) + f"{'step':>10}"
          + f"{'/ greedy':>10}")
    for label, parts, total in rows:
        print("  " + f"{label:<12}" + "".join(f"{parts[k]:>14.2f}" for k in TIMING_KEYS)
              + f"{total:>10.1f}" + f"{total / greedy_ms:>10.2f}")
    sv = rows[0][2]
    print(f"  statevector step median {sv:.1f} ms (target <= 50 ms: "
          f"{'met' if sv <= 50 else 'MISSED'}; measured on this machine, see the load)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--parts", default=",".join(PARTS), help="comma-separated: "
                    + ", ".join(PARTS))
    ap.add_argument("--seeds", type=int, default=None, help="seeds (default 10; quick 2)")
    ap.add_argument("--scenes", nargs="+", default=None,
                    help="scenes of the decision part (default T1-T3 and S1-S4; the "
                         "coverage part uses the S scenes among them)")
    ap.add_argument("--quick", action="store_true",
                    help="2 seeds, T1, S1 and S2, one map seed, 6 timed views")
    args = ap.parse_args(argv)
    parts = [p.strip() for p in args.parts.split(",") if p.strip()]
    bad = sorted(set(parts) - set(PARTS))
    if bad:
        ap.error(f"unknown part(s) {', '.join(bad)}")
    seeds = args.seeds if args.seeds is not None else (2 if args.quick else 10)
    scenes = args.scenes or (["T1", "S1", "S2"] if args.quick else
                             ["T1", "T2", "T3", "S1", "S2", "S3", "S4"])
    try:
        import os
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; seeds "
              f"{seeds}; scenes {' '.join(scenes)}", flush=True)
    except OSError:
        pass
    t0 = time.perf_counter()
    if "decision" in parts or "coverage" in parts:
        runs = objective_runs(scenes, seeds)
        if "decision" in parts:
            report_decision(runs)
        s_scenes = [s for s in scenes if s in ("S1", "S2", "S3", "S4")]
        if "coverage" in parts and s_scenes:
            report_coverage(runs, s_scenes, seeds)
    if "maps" in parts:
        report_maps(1 if args.quick else seeds)
    if "timing" in parts:
        report_timing(1 if args.quick else min(seeds, 3), 6 if args.quick else 16)
    print(f"\nwall time {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
