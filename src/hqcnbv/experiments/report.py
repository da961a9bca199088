"""Rebuilding ``results.csv``, ``claims.json`` and ``REPORT.md`` from ``DIR/runs/``.

The sweep directory is described in :mod:`hqcnbv.experiments.directory`. The figures are drawn
by the plotting layer: :func:`build_report` takes the drawing function
(:func:`hqcnbv.plotting.figures.write_report_figures`, which ``hqcnbv report`` and
``hqcnbv reproduce`` pass) and embeds the figures it returns.
"""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import json
import os
import platform
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.experiments import directory, table
from hqcnbv.experiments.claims import RULES, ClaimResult, evaluate_claims
from hqcnbv.experiments.directory import load_sessions, load_suite, load_tasks
from hqcnbv.experiments.results import Results, RunSeries, write_results_csv
from hqcnbv.experiments.runner import load_record, run_path
from hqcnbv.experiments.stats import stat
from hqcnbv.experiments.table import BOUND_PLANNER, Experiment
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec, build_tasks
from hqcnbv.foundation.deprecation import moved_names
from hqcnbv.foundation.io import write_json_atomic, write_text_atomic

__all__ = [
    "ReportData",
    "ReportFigures",
    "ReportSummary",
    "build_report",
    "machine_info",
]

#: Names that moved, by the module they moved to (aliases for one release).
__getattr__ = moved_names(__name__, {"FIGURE_NAMES": table, "save_suite": directory,
                                     "save_tasks": directory, "append_session": directory})

_PACKAGES = ("hqcnbv", "numpy", "scipy", "qiskit", "qiskit-aer", "matplotlib", "dask",
             "distributed", "rich")


def machine_info() -> dict[str, Any]:
    """Platform, CPU count, Python and package versions."""
    versions = {}
    for p in _PACKAGES:
        try:
            versions[p] = importlib.metadata.version(p)
        except importlib.metadata.PackageNotFoundError:
            versions[p] = "not installed"
    return {"platform": platform.platform(), "machine": platform.machine(),
            "processor": platform.processor() or platform.machine(),
            "cpu_count": os.cpu_count(), "python": platform.python_version(),
            "packages": versions}


@dataclass(frozen=True)
class ReportData:
    """What a report is built from; the figures are drawn from it too.

    Attributes
    ----------
    out_dir : Path
        The sweep directory (figures are written into it).
    suite : SuiteConfig
        The suite.
    tasks : tuple of TaskSpec
        The suite's tasks.
    records : Mapping
        Run records by task id (tasks not run yet have none).
    results : Results
        The results table read back from ``results.csv``.
    claims : tuple of ClaimResult
        The claims evaluated on ``results``.
    """

    out_dir: Path
    suite: SuiteConfig
    tasks: tuple[TaskSpec, ...]
    records: Mapping[str, Mapping[str, Any]]
    results: Results
    claims: tuple[ClaimResult, ...]


@dataclass(frozen=True)
class ReportFigures:
    """The figures drawn for a report.

    Attributes
    ----------
    paths : tuple of (str, Path)
        ``(experiment id, PNG)`` in the order they are embedded.
    samples_drawing : str
        What drew the sample panels (``"none"`` without any).
    """

    paths: tuple[tuple[str, Path], ...] = ()
    samples_drawing: str = "none"


@dataclass(frozen=True)
class ReportSummary:
    """What :func:`build_report` produced."""

    report: Path
    results_csv: Path
    figures: tuple[Path, ...]
    claims: tuple[ClaimResult, ...]
    n_tasks: int
    n_ok: int
    n_failed: int
    n_missing: int
    samples_drawing: str


def _load_records(out_dir: Path, tasks: Sequence[TaskSpec]) -> dict[str, dict[str, Any]]:
    out = {}
    for t in tasks:
        rec = load_record(run_path(out_dir, t.id))
        if rec is not None:
            out[t.id] = rec
    return out


def _md_escape(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _optimizer(r: RunSeries) -> str:
    try:
        return str(json.loads(r.options).get("optimizer", "-")) if r.planner == "hqc" else "-"
    except (ValueError, AttributeError):
        return "-"


def _timing_rows(results: Results) -> list[tuple[str, str, str, str, str, int, int]]:
    groups: dict[tuple[str, str, str], list[RunSeries]] = {}
    for r in results.runs:
        groups.setdefault((r.planner, r.engine or "-", _optimizer(r)), []).append(r)
    rows = []
    for (planner, engine, optimizer), runs in sorted(groups.items()):
        t = np.concatenate([r.plan_time_s[1:] for r in runs]) if runs else np.zeros(0)
        t = t[np.isfinite(t)]
        if t.size == 0:
            continue
        s = stat(1000.0 * t)
        rows.append((planner, engine, optimizer, s.fmt(1).split(" (")[0],
                     f"{1000 * np.median(t):.1f}", int(t.size), len(runs)))
    return rows


def _experiment_table(results: Results, exp: Experiment, suite: SuiteConfig) -> list[str]:
    lines = ["| scene | arm | runs | final coverage [%] | views to 90 % (reached) | "
             f"path to {100 * suite.stop_level:g} % [units] | efficiency [%/unit] |",
             "|---|---|---|---|---|---|---|"]
    for scene in exp.scenes:
        for arm in exp.arms:
            if arm.planner == BOUND_PLANNER:
                rows = [results.bound_row(exp.id, scene, lv) for lv in suite.oracle_levels]
                if results.has_bound(exp.id, scene):
                    txt = ", ".join(
                        f"{100 * lv:g} %: " + ("unknown" if b is None or b.views is None else
                                               f"{b.views} (lower bound {b.lower_bound})")
                        for lv, b in zip(suite.oracle_levels, rows, strict=True))
                    lines.append(f"| {scene} | oracle bound | 1 | | {txt} | | |")
                else:
                    lines.append(f"| {scene} | oracle bound | 0 | no data | | | |")
                continue
            runs = results.select(exp.id, arm.label, scene)
            if not runs:
                lines.append(f"| {scene} | {arm.label} | 0 | no data | | | |")
                continue
            fin = stat(r.final_coverage for r in runs).fmt(1, 100.0).split(" (")[0]
            v90 = stat(r.views_to_censored(0.9) for r in runs).fmt(1).split(" (")[0]
            reached = sum(1 for r in runs if r.views_to(0.9) is not None)
            path = stat(r.path_at_stop(suite.stop_level) for r in runs).fmt(1).split(" (")[0]
            eff = stat(e for r in runs if (e := r.efficiency(suite.stop_level)) is not None
                       ).fmt(2).split(" (")[0]
            lines.append(f"| {scene} | {arm.label} | {len(runs)} | {fin} | {v90} "
                         f"({reached}/{len(runs)}) | {path} | {eff} |")
    return lines


def _mark(p: bool | None) -> str:
    return "n/a" if p is None else ("pass" if p else "fail")


def build_report(out_dir: str | Path, *, suite: SuiteConfig | None = None,
                 tasks: Sequence[TaskSpec] | None = None,
                 figures: Callable[[ReportData], ReportFigures] | None = None) -> ReportSummary:
    """Rebuild ``results.csv``, ``claims.json`` and ``REPORT.md`` from ``runs/``.

    Parameters
    ----------
    out_dir : str or Path
        The sweep directory.
    suite : SuiteConfig, optional
        Default: ``DIR/suite.json``.
    tasks : sequence of TaskSpec, optional
        Default: ``DIR/tasks.json`` (else rebuilt from the suite).
    figures : callable, optional
        Draws the figures into ``DIR`` and returns them, e.g.
        :func:`hqcnbv.plotting.figures.write_report_figures`; ``None``: a report without
        figures.
    """
    out = Path(out_dir)
    suite = suite or load_suite(out)
    if tasks is None:
        tasks = load_tasks(out) or build_tasks(suite)
    records = _load_records(out, tasks)
    csv_path = out / "results.csv"
    write_results_csv(csv_path, tasks, records)
    results = Results.from_csv(csv_path)
    claims = evaluate_claims(results, stop_level=suite.stop_level)
    write_json_atomic(out / "claims.json", {"claims": [c.to_dict() for c in claims],
                                           "rules": list(RULES)})
    data = ReportData(out, suite, tuple(tasks), records, results, tuple(claims))
    drawn = figures(data) if figures is not None else ReportFigures()

    counts = _counts(tasks, records)
    report_path = out / "REPORT.md"
    write_text_atomic(report_path, _render(data, drawn, counts))
    return ReportSummary(report_path, csv_path, tuple(p for _, p in drawn.paths), tuple(claims),
                         len(tasks), counts[0], counts[1], counts[2], drawn.samples_drawing)


def _counts(tasks: Sequence[TaskSpec], records: Mapping[str, Mapping[str, Any]]
            ) -> tuple[int, int, int]:
    ok = sum(1 for t in tasks if records.get(t.id, {}).get("status") == "ok")
    failed = sum(1 for t in tasks if t.id in records and records[t.id].get("status") != "ok")
    return ok, failed, len(tasks) - ok - failed


def _render(data: ReportData, figures: ReportFigures, counts: tuple[int, int, int]) -> str:
    out, suite, tasks, records = data.out_dir, data.suite, data.tasks, data.records
    results, claims = data.results, data.claims
    info = machine_info()
    sessions = load_sessions(out)
    run_wall = sum(float(r.get("wall_time_s") or 0.0) for r in records.values())
    versions = sorted({str(r.get("package_version")) for r in records.values()})
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    L: list[str] = ["# HQC-NBV reproduction report", "",
                    f"Rebuilt from `{out.name}/runs/` at {now} by `hqcnbv report`. Every "
                    "number below is computed from `results.csv` (one row per run and view), "
                    "which is rebuilt from the run records.", "", "## Setup", ""]
    L.append(f"- Machine: {info['platform']}, {info['processor']}, "
             f"{info['cpu_count']} CPUs; Python {info['python']}")
    L.append("- Packages: " + ", ".join(f"{k} {v}" for k, v in info["packages"].items()))
    L.append(f"- Package versions in the run records: {', '.join(versions) or 'none'}"
             + (" (**mixed**: runs from different versions)" if len(versions) > 1 else ""))
    L.append(f"- Seeds: {suite.seeds} per arm and scene, master seed {suite.master_seed}; run "
             f"i uses `SeedSequence(entropy={suite.master_seed}, spawn_key=(i,))` (recorded "
             "in each run's config)")
    L.append(f"- Configuration: {'quick (CI)' if suite.quick else 'full'}; coverage target "
             f"{suite.coverage_target:g} (runs go to the view budget so that curves extend); "
             f"view budget {dict(suite.max_views)}; stall after {suite.stall_views} views "
             f"without new cells; resolution "
             f"{'scene default' if suite.resolution is None else suite.resolution}; "
             f"path/efficiency measured at {100 * suite.stop_level:g} % coverage or the end")
    L.append(f"- Experiments: {', '.join(e.id for e in suite.selected())}")
    L.append(f"- Runs: {len(tasks)} tasks, {counts[0]} finished, {counts[1]} failed, "
             f"{counts[2]} not run")
    total_wall = sum(float(s.get("wall_time_s") or 0.0) for s in sessions)
    L.append(f"- Wall time: {total_wall:.1f} s over {len(sessions)} sweep session(s); "
             f"compute time (sum over recorded runs) {run_wall:.1f} s")
    for s in sessions:
        L.append(f"  - session {s.get('started_utc', '?')}: backend {s.get('backend', '?')}, "
                 f"{float(s.get('wall_time_s') or 0):.1f} s, ran {s.get('ran', '?')}, "
                 f"skipped {s.get('skipped', '?')}, failed {s.get('failed', '?')}"
                 + (", interrupted" if s.get("interrupted") else ""))
    resolved: dict[str, list[str]] = {}
    for t in tasks:
        key = f"{t.planner} {json.dumps(dict(t.config.get('options') or {}), sort_keys=True)}"
        labels = resolved.setdefault(key, [])
        for e, a in t.memberships:
            if f"{e}:{a}" not in labels:
                labels.append(f"{e}:{a}")
    L += ["", "<details><summary>Every option: each arm's resolved planner options (defaults "
          "filled in; part of the run hash)</summary>", ""]
    L += [f"- {', '.join(v)}: `{k}`" for k, v in resolved.items()]
    L += ["", "</details>", "", "<details><summary>The suite (suite.json)</summary>", "",
          "```json", json.dumps(suite.to_dict(), indent=1), "```", "", "</details>", ""]

    L += ["## Claims", "", "| # | paper | claim | ours | verdict |", "|---|---|---|---|---|"]
    for c in claims:
        L.append(f"| {c.number} | {c.figure} | {_md_escape(c.paper)} | {_md_escape(c.ours)} | "
                 f"**{c.verdict}** |")
    L += ["", "### Verdict rules", ""] + [f"- {r}" for r in RULES]
    L += ["", "### Checks", ""]
    for c in claims:
        L.append(f"{c.number}. " + "; ".join(
            f"{_md_escape(ch.description)}: {_mark(ch.passed)}"
            + (f" ({_md_escape(ch.value)})" if ch.value else "") for ch in c.checks))
    L.append("")

    L += ["## Experiments", ""]
    for exp in suite.selected():
        L += [f"### {exp.id}: {exp.title}" + (f" ({exp.figure})" if exp.figure else ""), ""]
        L.append("Arms: " + "; ".join(
            f"{a.label} = `{a.planner}` {json.dumps(dict(a.options), sort_keys=True)}"
            for a in exp.arms) + f". Scenes: {', '.join(exp.scenes)}.")
        L.append("")
        for eid, p in figures.paths:
            if eid == exp.id:
                L += [f"![{exp.id}]({p.name})", ""]
        if exp.kind == "samples":
            L += [f"Drawn with: {figures.samples_drawing}; views "
                  f"{[v for g in suite.sample_views for v in g]} of seed 0.", ""]
        if exp.kind in ("coverage", "timing"):
            L += _experiment_table(results, exp, suite) + [""]

    L += ["## Planning time per view", "",
          "Wall time of `planner.plan` per view (view 1 excluded), all runs of this sweep; "
          "machine shared with other jobs, so times are indicative.", "",
          "| planner | engine | optimizer | mean ± std [ms] | median [ms] | views | runs |",
          "|---|---|---|---|---|---|---|"]
    for row in _timing_rows(results):
        L.append("| " + " | ".join(str(x) for x in row) + " |")
    L.append("")

    L += ["## Failed runs", ""]
    if not results.failed:
        L += ["None.", ""]
    else:
        L += ["A rerun of `hqcnbv reproduce` with the same options retries them.", "",
              "| run | planner | scene | used by | error |", "|---|---|---|---|---|"]
        for f in results.failed:
            L.append(f"| `{f['run_id']}` | {f['planner']} | {f['scene']} | "
                     f"{f['memberships']} | {_md_escape(f['error'])[:200]} |")
        L.append("")
    if counts[2]:
        L += [f"{counts[2]} task(s) have not run yet (interrupted sweep or `--max-tasks`).", ""]
    return "\n".join(L)
