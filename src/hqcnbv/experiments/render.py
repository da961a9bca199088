"""The Markdown of ``REPORT.md`` (rules first, then the summary, setup, claims with one row per
check, the experiments with their comparison tables, timing and failures), a function of
:class:`~hqcnbv.experiments.report.ReportData` alone, so that the same data gives the same
text whether it was read from ``runs/`` or from ``results.parquet``.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import numpy as np

from hqcnbv.experiments import bootstrap
from hqcnbv.experiments.claims import RULES, ClaimResult
from hqcnbv.experiments.compare import METRICS
from hqcnbv.experiments.controls import control_lines
from hqcnbv.experiments.cover_ratio import cover_ratio_lines
from hqcnbv.experiments.experiment_table import NOISE, TEAM_ID
from hqcnbv.experiments.noise import noise_lines
from hqcnbv.experiments.readme import summary_lines
from hqcnbv.experiments.render_compare import bound_lines, comparison_lines, difference_lines
from hqcnbv.experiments.reportdata import ReportData, ReportFigures
from hqcnbv.experiments.results import BoundRow, Results, RunSeries
from hqcnbv.experiments.scenes import scene_label
from hqcnbv.experiments.stats import stat
from hqcnbv.experiments.tasks import SUITE_BUDGET_S, TEAM_SUITE_BUDGET_S
from hqcnbv.experiments.team import team_lines

__all__ = ["TABLE_RULES", "render_report", "verdict_text", "session_lines"]

#: How the comparison tables are read (written once, at the top, with the claims' rules).
TABLE_RULES: tuple[str, ...] = (
    "Comparison tables: every cell is the mean over runs with its "
    f"{100 * bootstrap.CONFIDENCE:g} % percentile-bootstrap interval [low, high] "
    f"({bootstrap.RESAMPLES:,} resamples of the runs). Paired differences pair each arm's run "
    "with the reference arm's run of the same seed and scene. Pooled rows (over all scenes, "
    "and per scene kind) use a cluster (two-stage) bootstrap: scenes resampled, then seeds "
    "within each, every scene weighing the same; their n counts scenes. An arm is "
    "**better** or **worse** than the reference when the interval of the difference excludes "
    "0, else there is no difference.",
    "Columns: " + "; ".join(m.title for m in METRICS) + ". Views to a level count runs that "
    "never reach it at their budget (reached/runs in parentheses), so where few runs reach the "
    "level the column mostly measures the budget; the mean coverage over the view budget (the "
    "area under coverage against views, divided by the budget) has no censored value and is "
    "given beside it. Coverage at n views, and the area, hold the final coverage of runs that "
    "stopped earlier. The common level and path of a scene are "
    "computed over every run of every arm of that experiment on that scene; a paired "
    "difference reads its two arms at the level and path common to the two of them.",
    "Arms marked (ours) are planners of this package that the paper does not have; arms "
    "marked (control) replace the circuit by a classical solve of the same problem.",
)


def _md(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _mark(p: bool | None) -> str:
    return "n/a" if p is None else ("pass" if p else "fail")


def verdict_text(c: ClaimResult) -> str:
    """``**holds**``, or ``**partly** (fails 9.1, 9.3)`` naming the checks that did not pass."""
    v = c.verdict
    if v in ("partly", "does not hold") and c.failed:
        ids = ", ".join(ch.id for ch in c.failed)
        return f"**{v}** (fails {ids})" if v == "partly" else f"**{v}**"
    return f"**{v}**"


def session_lines(sessions: Sequence[dict[str, Any]]) -> list[str]:
    """The sweep sessions: when, where, which commit, how long."""
    out = []
    for s in sessions:
        rev = (s.get("revision") or {}).get("describe", "unknown")
        argv = list(s.get("argv") or [])
        only = argv[argv.index("--only") + 1] if "--only" in argv[:-1] else "all"
        out.append(f"  - session {s.get('started_utc', '?')}: backend {s.get('backend', '?')}, "
                   f"commit {rev}, experiments {only}, "
                   f"{float(s.get('wall_time_s') or 0):.1f} s, ran "
                   f"{s.get('ran', '?')}, skipped {s.get('skipped', '?')}, failed "
                   f"{s.get('failed', '?')}" + (", interrupted" if s.get("interrupted") else ""))
    return out


def _setup(data: ReportData, counts: tuple[int, int, int]) -> list[str]:
    suite, tasks, results, sessions = data.suite, data.tasks, data.results, data.sessions
    info = next((s["machine"] for s in reversed(sessions) if s.get("machine")), None)
    revs = sorted({(s.get("revision") or {}).get("commit", "unknown") for s in sessions}) \
        or ["unknown"]
    # a bound has one row per level: count its times once
    timed: list[RunSeries | BoundRow] = [*results.runs,
                                         *{b.run_id: b for b in results.bounds}.values()]
    walls = [r.wall_time_s for r in timed]
    run_wall = float(np.nansum(walls)) if walls else 0.0
    cpus = [r.cpu_time_s for r in timed]
    n_cpu = int(np.isfinite(cpus).sum()) if cpus else 0
    run_cpu = float(np.nansum(cpus)) if n_cpu else 0.0
    versions = sorted({r.package_version for r in results.runs if r.package_version})
    L = ["## Setup", ""]
    L.append("- Produced by commit " + ", ".join(f"`{r}`" for r in revs)
             + (" (**mixed**: sessions ran different commits)" if len(revs) > 1 else ""))
    if info:
        L.append(f"- Machine: {info['platform']}, {info['processor']}, {info['cpu_count']} "
                 f"CPUs; Python {info['python']}")
        L.append("- Packages: " + ", ".join(f"{k} {v}" for k, v in info["packages"].items()))
    else:
        L.append("- Machine: not recorded (no sweep session)")
    L.append(f"- Package versions in the run records: {', '.join(versions) or 'none'}"
             + (" (**mixed**: runs from different versions)" if len(versions) > 1 else ""))
    per_seeds = ", ".join(f"{e.id} {min(e.seeds or suite.seeds, suite.seeds)}"
                          for e in suite.selected())
    L.append(f"- Seeds per arm and scene: {per_seeds} (at most {suite.seeds}); master seed "
             f"{suite.master_seed}; run i uses `SeedSequence(entropy={suite.master_seed}, "
             "spawn_key=(i,))` (recorded in each run's config)")
    L.append(f"- Configuration: {'quick (CI)' if suite.quick else 'full'}; coverage target "
             f"{suite.coverage_target:g} (runs go to the view budget so that curves extend); "
             f"view budget {dict(suite.max_views)}; stall after {suite.stall_views} views "
             f"without new cells; resolution "
             f"{'scene default' if suite.resolution is None else suite.resolution}; common "
             f"coverage level capped at {100 * suite.stop_level:g} %")
    L.append(f"- Experiments: {', '.join(e.id for e in suite.selected())}")
    L.append(f"- Runs: {len(tasks)} tasks, {counts[0]} finished, {counts[1]} failed, "
             f"{counts[2]} not run")
    per_exp = {e.id: sum(1 for t in tasks if any(m[0] == e.id for m in t.memberships))
               for e in suite.selected()}
    L.append("- Tasks per experiment (a task shared by experiments counts in each): "
             + ", ".join(f"{k} {v}" for k, v in per_exp.items()))
    total = sum(float(s.get("wall_time_s") or 0.0) for s in sessions)
    L.append(f"- Wall time: {total:.1f} s over {len(sessions)} sweep session(s) (the report "
             f"is built after them); compute time (sum over recorded runs) {run_wall:.1f} s")
    L += session_lines(sessions)
    if n_cpu:
        # the CPU time does not grow with the machine's load as the wall time does
        L.append(f"- CPU time of the {n_cpu} runs that record it: {run_cpu:.1f} s, "
                 f"{run_cpu / 120:.1f} min on 2 cores kept busy")
        if not suite.quick:
            L += _budget_lines(data, timed)
    return L


def _budget_lines(data: ReportData, timed: Sequence[RunSeries | BoundRow]) -> list[str]:
    """CPU time by experiment (a shared run counted with the first experiment listing it) and
    the suite's budgets on 2 cores, without the team experiment and with it."""
    first = {t.id: t.memberships[0][0] for t in data.tasks if t.memberships}
    by_exp: dict[str, float] = {}
    for r in timed:
        if np.isfinite(r.cpu_time_s):
            e = first.get(r.run_id, "?")
            by_exp[e] = by_exp.get(e, 0.0) + float(r.cpu_time_s)
    order = [e.id for e in data.suite.selected() if e.id in by_exp]
    L = ["- CPU time by experiment [s]: " + ", ".join(f"{e} {by_exp[e]:.1f}" for e in order)]
    rest = sum(v for e, v in by_exp.items() if e != TEAM_ID)
    for label, cpu, cap in (("without TEAM", rest, SUITE_BUDGET_S),
                            ("with TEAM", sum(by_exp.values()), TEAM_SUITE_BUDGET_S)):
        if label == "with TEAM" and TEAM_ID not in by_exp:
            continue
        L.append(f"- The suite {label}: {cpu:.1f} s of CPU, {cpu / 120:.1f} min on 2 cores "
                 f"kept busy: {'within' if cpu / 2 <= cap else 'above'} its budget of "
                 f"{cap / 60:.0f} min")
    return L


def _options(data: ReportData) -> list[str]:
    resolved: dict[str, list[str]] = {}
    for t in data.tasks:
        key = f"{t.planner} {json.dumps(dict(t.config.get('options') or {}), sort_keys=True)}"
        labels = resolved.setdefault(key, [])
        for e, a in t.memberships:
            if f"{e}:{a}" not in labels:
                labels.append(f"{e}:{a}")
    L = ["", "<details><summary>Every option: each arm's resolved planner options (defaults "
         "filled in; part of the run hash)</summary>", ""]
    L += [f"- {', '.join(v)}: `{k}`" for k, v in resolved.items()]
    L += ["", "</details>", "", "<details><summary>The suite (suite.json)</summary>", "",
          "```json", json.dumps(data.suite.to_dict(), indent=1), "```", "", "</details>", ""]
    return L


def _claims(claims: Sequence[ClaimResult]) -> list[str]:
    L = ["## Claims", "", "| # | paper | claim | ours | verdict |", "|---|---|---|---|---|"]
    for c in claims:
        L.append(f"| {c.number} | {c.figure} | {_md(c.paper)} | {_md(c.ours)} | "
                 f"{verdict_text(c)} |")
    L += ["", "### Checks", "", "One row per check; *context* rows compare with arms the paper "
          "does not name and never enter a verdict.", "",
          "| check | what | rule | ours | result |", "|---|---|---|---|---|"]
    for c in claims:
        for ch in c.checks:
            res = _mark(ch.passed) + (" (context)" if ch.context else "")
            L.append(f"| {ch.id} | {_md(ch.description)} | {_md(ch.rule)} | {_md(ch.value)} | "
                     f"{res} |")
    L.append("")
    return L


def _optimizer(r: RunSeries) -> str:
    try:
        return str(json.loads(r.options).get("optimizer", "-")) if r.planner == "hqc" else "-"
    except (ValueError, AttributeError):
        return "-"


def _timing(results: Results) -> list[str]:
    L = ["## Planning time per view", "",
         "Wall time of `planner.plan` per view (view 1 excluded), all runs of this sweep; "
         "machine shared with other jobs, so times are indicative.", "",
         "| planner | engine | optimizer | mean ± std [ms] | median [ms] | views | runs |",
         "|---|---|---|---|---|---|---|"]
    groups: dict[tuple[str, str, str], list[RunSeries]] = {}
    for r in results.runs:
        groups.setdefault((r.planner, r.engine or "-", _optimizer(r)), []).append(r)
    for (planner, engine, optimizer), runs in sorted(groups.items()):
        t = np.concatenate([r.plan_time_s[1:] for r in runs]) if runs else np.zeros(0)
        t = t[np.isfinite(t)]
        if t.size == 0:
            continue
        s = stat(1000.0 * t)
        L.append(f"| {planner} | {engine} | {optimizer} | {s.fmt(1).split(' (')[0]} | "
                 f"{1000 * np.median(t):.1f} | {t.size} | {len(runs)} |")
    L.append("")
    return L


def _experiments(data: ReportData, figures: ReportFigures) -> list[str]:
    L = ["## Experiments", ""]
    for exp in data.suite.selected():
        L += [f"### {exp.id}: {exp.title}" + (f" ({exp.figure})" if exp.figure else ""), ""]
        L.append("Arms: " + "; ".join(
            f"{a.label} = `{a.planner}` {json.dumps(dict(a.options), sort_keys=True)}"
            for a in exp.arms) + f". Scenes: {', '.join(scene_label(s) for s in exp.scenes)}.")
        L.append("")
        L += [f"![{exp.id}]({p.name})\n" for eid, p in figures.paths if eid == exp.id]
        if exp.kind == "samples":
            L += [f"Drawn with: {figures.samples_drawing}; views "
                  f"{[v for g in data.suite.sample_views for v in g]} of seed 0.", ""]
        comp = data.comparisons.get(exp.id)
        if comp is not None:
            L += comparison_lines(comp) + [""]
            if len(comp.arms) > 1:
                L += difference_lines(comp) + [""]
            bounds = bound_lines(data.results, exp, data.suite)
            L += bounds + ([""] if bounds else [])
            ratios = cover_ratio_lines(data.results, exp)
            L += ratios + ([""] if ratios else [])
        controls = control_lines(data.results, exp)
        L += controls + ([""] if controls else [])
        if exp.id == NOISE:
            L += noise_lines(data.results, exp) + [""]
        if exp.kind == "team":
            team = team_lines(data.results, exp)
            L += team + ([""] if team else [])
    return L


def _failures(results: Results, missing: int) -> list[str]:
    L = ["## Failed runs", ""]
    if not results.failed:
        L += ["None.", ""]
    else:
        L += ["A rerun of `hqcnbv reproduce` with the same options retries them.", "",
              "| run | planner | scene | used by | error |", "|---|---|---|---|---|"]
        for f in results.failed:
            L.append(f"| `{f['run_id']}` | {f['planner']} | {scene_label(f['scene'])} | "
                     f"{f['memberships']} | {_md(f['error'])[:200]} |")
        L.append("")
    if missing:
        L += [f"{missing} task(s) have not run yet (interrupted sweep or `--max-tasks`).", ""]
    return L


def render_report(data: ReportData, figures: ReportFigures, counts: tuple[int, int, int]
                  ) -> str:
    """The text of ``REPORT.md``."""
    L = ["# HQC-NBV reproduction report", "",
         "Built by `hqcnbv report` from the results table `results.parquet` (one row per run "
         "and view; `hqcnbv report --results results.parquet` rebuilds this report and its "
         "figures from it alone). Every number below is computed from that table.", "",
         "## How to read this report", ""]
    L += [f"- {r}" for r in (*RULES, *TABLE_RULES)]
    L += ["", "## Summary", ""]
    L += summary_lines({"claims": [c.to_dict() for c in data.claims],
                        "comparisons": {k: v.to_dict() for k, v in data.comparisons.items()}})
    L += [""] + _setup(data, counts) + _options(data)
    L += _claims(data.claims) + _experiments(data, figures) + _timing(data.results)
    L += _failures(data.results, counts[2])
    return "\n".join(L)
