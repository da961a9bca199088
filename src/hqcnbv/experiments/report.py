"""Building a report: ``results.csv``, ``results.parquet``, ``claims.json`` and ``REPORT.md``, by
one path from ``DIR/runs/`` (:func:`build_report`) or from a ``results.parquet`` alone
(:func:`build_report_from_results`), both evaluating the claims and the comparison tables on
the same :class:`~hqcnbv.experiments.results.Results`, so that they write the same report.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hqcnbv.experiments.claims import RULES, ClaimResult, evaluate_claims
from hqcnbv.experiments.compare import Comparison, compare
from hqcnbv.experiments.directory import load_sessions, load_suite, load_tasks
from hqcnbv.experiments.extend import load_base, merge_rows
from hqcnbv.experiments.records import read_record
from hqcnbv.experiments.render import render_report
from hqcnbv.experiments.reportdata import ReportData, ReportFigures
from hqcnbv.experiments.results import Results
from hqcnbv.experiments.rows import results_rows, sample_episodes, write_rows_csv
from hqcnbv.experiments.runner import run_path
from hqcnbv.experiments.store import Stored, read_parquet, rows_to_table, write_parquet
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec, build_tasks
from hqcnbv.foundation.io import write_json_atomic, write_text_atomic

__all__ = [
    "RESULTS_PARQUET",
    "ReportData",
    "ReportFigures",
    "ReportSummary",
    "build_report",
    "build_report_from_results",
    "comparisons",
]

#: File name of the stored results table.
RESULTS_PARQUET = "results.parquet"


@dataclass(frozen=True)
class ReportSummary:
    """What a report build produced."""

    report: Path
    results_csv: Path | None
    figures: tuple[Path, ...]
    claims: tuple[ClaimResult, ...]
    n_tasks: int
    n_ok: int
    n_failed: int
    n_missing: int
    samples_drawing: str
    results_parquet: Path | None = None
    unreadable: tuple[str, ...] = ()


def _load_records(out_dir: Path, tasks: Sequence[TaskSpec]
                  ) -> tuple[dict[str, dict[str, Any]], tuple[str, ...]]:
    """The usable records by task id, and why the others are unusable (``file: field:
    why``; those tasks count as not run)."""
    out = {}
    problems = []
    for t in tasks:
        got = read_record(run_path(out_dir, t.id))
        if got.record is not None:
            out[t.id] = got.record
        elif got.problem is not None:
            problems.append(got.problem.one_line())
    return out, tuple(problems)


def unreadable_section(problems: Sequence[str], out_dir: Path) -> str:
    """The report's list of unusable run records (empty text if there are none)."""
    if not problems:
        return ""
    lines = ["", "## Unreadable run records", "",
             f"{len(problems)} run record(s) in `{out_dir.name}/runs/` could not be used and "
             "count as not run (`hqcnbv reproduce` with the same options reruns them):", ""]
    lines += [f"- `{p}`" for p in problems]
    return "\n".join(lines) + "\n"


def comparisons(results: Results, suite: SuiteConfig) -> dict[str, Comparison]:
    """The comparison table of every selected coverage experiment."""
    return {e.id: compare(results, e, stop_level=suite.stop_level)
            for e in suite.selected() if e.kind == "coverage"}


def build_report(out_dir: str | Path, *, suite: SuiteConfig | None = None,
                 tasks: Sequence[TaskSpec] | None = None,
                 figures: Callable[[ReportData], ReportFigures] | None = None) -> ReportSummary:
    """Rebuild ``results.csv``, ``results.parquet``, ``claims.json`` and ``REPORT.md`` from
    ``runs/``.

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

    Notes
    -----
    Writes the results table (``results.csv`` and ``results.parquet``,
    :mod:`hqcnbv.experiments.store`) and then builds the report from the table read back. The
    figures are drawn by the plotting layer: the builders take the drawing function
    (:func:`hqcnbv.plotting.figures.write_report_figures`, which ``hqcnbv report`` and ``hqcnbv
    reproduce`` pass) and embed the figures it returns. The Markdown is written by
    :mod:`hqcnbv.experiments.render`. A folder that extends an earlier sweep
    (:mod:`hqcnbv.experiments.extend`) takes that sweep's rows, sessions and sample episodes
    for the tasks it did not run itself.
    """
    out = Path(out_dir)
    suite = suite or load_suite(out)
    if tasks is None:
        tasks = load_tasks(out) or build_tasks(suite)
    records, problems = _load_records(out, tasks)
    base = load_base(out)
    own: dict[str, list[dict[str, Any]]] = {}
    for r in results_rows(tasks, records):
        own.setdefault(r["run_id"], []).append(r)
    rows = merge_rows(tasks, base, own)
    csv_path = out / "results.csv"
    write_rows_csv(csv_path, rows)
    stored = Stored(suite, tuple(tasks), (*base.sessions, *load_sessions(out)),
                    {**base.episodes, **sample_episodes(suite, tasks, records)})
    parquet = write_parquet(out / RESULTS_PARQUET, rows_to_table(rows), stored)
    # the report reads the table back, exactly as build_report_from_results does
    table_, stored = read_parquet(parquet)
    results = Results.from_table(table_, episodes=stored.episodes)
    summary = _finish(out, stored, results, records, figures, problems)
    return _with_files(summary, csv_path, parquet)


def build_report_from_results(results_file: str | Path, out_dir: str | Path | None = None, *,
                              figures: Callable[[ReportData], ReportFigures] | None = None
                              ) -> ReportSummary:
    """Rebuild ``claims.json``, the figures and ``REPORT.md`` from ``results.parquet`` alone.

    Parameters
    ----------
    results_file : str or Path
        A ``results.parquet`` written by :func:`build_report`.
    out_dir : str or Path, optional
        Where to write (default: the file's folder). ``results.csv`` is not written.
    figures : callable, optional
        As in :func:`build_report`.
    """
    path = Path(results_file)
    out = Path(out_dir) if out_dir is not None else path.parent
    table_, stored = read_parquet(path)
    results = Results.from_table(table_, episodes=stored.episodes, source=str(path))
    out.mkdir(parents=True, exist_ok=True)  # only once the table is known to be usable
    return _with_files(_finish(out, stored, results, {}, figures), None, path)


def _with_files(s: ReportSummary, csv_path: Path | None, parquet: Path) -> ReportSummary:
    return ReportSummary(s.report, csv_path, s.figures, s.claims, s.n_tasks, s.n_ok, s.n_failed,
                         s.n_missing, s.samples_drawing, parquet, s.unreadable)


def _finish(out: Path, stored: Stored, results: Results,
            records: Mapping[str, Mapping[str, Any]],
            figures: Callable[[ReportData], ReportFigures] | None,
            problems: Sequence[str] = ()) -> ReportSummary:
    suite, tasks = stored.suite, stored.tasks
    claims = evaluate_claims(results, stop_level=suite.stop_level)
    comps = comparisons(results, suite)
    write_json_atomic(out / "claims.json", {
        "claims": [c.to_dict() for c in claims], "rules": list(RULES),
        "comparisons": {k: v.to_dict() for k, v in comps.items()}})
    data = ReportData(out, suite, tasks, records, results, tuple(claims), comps, stored.sessions)
    drawn = figures(data) if figures is not None else ReportFigures()
    counts = task_counts(tasks, results)
    report_path = out / "REPORT.md"
    write_text_atomic(report_path, render_report(data, drawn, counts)
                      + unreadable_section(problems, out))
    return ReportSummary(report_path, None, tuple(p for _, p in drawn.paths), tuple(claims),
                         len(tasks), counts[0], counts[1], counts[2], drawn.samples_drawing,
                         unreadable=tuple(problems))


def task_counts(tasks: Sequence[TaskSpec], results: Results) -> tuple[int, int, int]:
    """Tasks finished, failed and not run (by the results table)."""
    done = results.run_ids()
    failed = {f["run_id"] for f in results.failed}
    ok = sum(1 for t in tasks if t.id in done)
    bad = sum(1 for t in tasks if t.id in failed and t.id not in done)
    return ok, bad, len(tasks) - ok - bad
