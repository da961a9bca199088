"""``hqcnbv report``: rebuild a reproduction's report from its runs or from results.parquet,
or print the README's summary table of a report."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.readme import readme_table_from
from hqcnbv.experiments.report import ReportSummary, build_report, build_report_from_results
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec
from hqcnbv.foundation.io import check_output_dir
from hqcnbv.plotting.figures import write_report_figures

__all__ = ["register", "run", "rebuild", "rebuild_from_results", "warn_unreadable"]


def rebuild(out_dir: str | Path, *, suite: SuiteConfig | None = None,
            tasks: Sequence[TaskSpec] | None = None) -> ReportSummary:
    """results.csv, results.parquet, claims.json, the figures and REPORT.md of ``out_dir``,
    rebuilt from its runs."""
    return build_report(out_dir, suite=suite, tasks=tasks, figures=write_report_figures)


def rebuild_from_results(results_file: str | Path, out_dir: str | Path | None = None
                         ) -> ReportSummary:
    """claims.json, the figures and REPORT.md rebuilt from ``results.parquet`` alone."""
    return build_report_from_results(results_file, out_dir, figures=write_report_figures)


def register(subparsers: Any) -> None:
    """Add the ``report`` subcommand."""
    p = subparsers.add_parser(
        "report", help="rebuild the report of a reproduce sweep (or print its summary table)",
        description="Rebuild DIR/results.csv, DIR/results.parquet, DIR/claims.json, the PNG "
                    "figures and DIR/REPORT.md from the run records in DIR/runs/ (nothing is "
                    "rerun). With --results FILE, rebuild claims.json, the figures and "
                    "REPORT.md from a results.parquet alone (into DIR, default the file's "
                    "folder). With --readme-table, print the summary table of the report in "
                    "DIR (its claims.json) as Markdown, as the README holds it.",
        epilog="examples: hqcnbv report results/ | "
               "hqcnbv report --results docs/reproduction/results.parquet /tmp/rebuilt | "
               "hqcnbv report --readme-table docs/reproduction/")
    p.add_argument("dir", metavar="DIR", nargs="?", default=None,
                   help="directory written by `hqcnbv reproduce --out` (with --results: where "
                        "to write, default the file's folder)")
    p.add_argument("--results", metavar="FILE", default=None,
                   help="rebuild from this results.parquet instead of DIR/runs/")
    p.add_argument("--readme-table", action="store_true",
                   help="print the summary table of the report in DIR (Markdown) and exit")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Rebuild the report (or print its summary table); exit 0."""
    if args.readme_table:
        if args.results is not None:
            raise ConfigError("--readme-table reads DIR/claims.json; it takes no --results",
                              source="--readme-table")
        if args.dir is None:
            raise ConfigError("name the report's directory, e.g. docs/reproduction/",
                              source="--readme-table")
        sys.stdout.write(readme_table_from(args.dir))
        return 0
    if args.results is not None:
        if args.dir is not None:
            check_output_dir(args.dir, flag="DIR")
        rep = rebuild_from_results(args.results, args.dir)
    elif args.dir is None:
        raise ConfigError("name the sweep directory DIR, or give --results FILE", source="report")
    else:
        rep = rebuild(args.dir)
    verdicts = ", ".join(f"{c.number}: {c.verdict}" for c in rep.claims)
    unreadable = (f", {len(rep.unreadable)} of them with an unreadable record"
                  if rep.unreadable else "")
    sys.stdout.write(f"report: {rep.report} ({len(rep.figures)} figures; {rep.n_ok} runs, "
                     f"{rep.n_failed} failed, {rep.n_missing} not run{unreadable}); claims "
                     f"{verdicts}\n")
    warn_unreadable(rep.unreadable)
    return 0


def warn_unreadable(problems: Sequence[str], *, most: int = 10) -> None:
    """One stderr line per unusable run record (at most ``most``, then a count)."""
    for p in problems[:most]:
        sys.stderr.write(f"hqcnbv: warning: {p}\n")
    if len(problems) > most:
        sys.stderr.write(f"hqcnbv: warning: ... and {len(problems) - most} more unreadable "
                         "run records (all listed in REPORT.md)\n")
