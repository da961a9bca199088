"""``hqcnbv report DIR``: rebuild results.csv, the figures and REPORT.md from DIR/runs/."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hqcnbv.experiments.report import ReportSummary, build_report
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec
from hqcnbv.plotting.figures import write_report_figures

__all__ = ["register", "run", "rebuild"]


def rebuild(out_dir: str | Path, *, suite: SuiteConfig | None = None,
            tasks: Sequence[TaskSpec] | None = None) -> ReportSummary:
    """results.csv, claims.json, the figures and REPORT.md of ``out_dir``, rebuilt."""
    return build_report(out_dir, suite=suite, tasks=tasks, figures=write_report_figures)


def register(subparsers: Any) -> None:
    """Add the ``report`` subcommand."""
    p = subparsers.add_parser(
        "report", help="rebuild results.csv, the figures and REPORT.md of a reproduce sweep",
        description="Rebuild DIR/results.csv, DIR/claims.json, the PNG figures and "
                    "DIR/REPORT.md from the run records in DIR/runs/ (nothing is rerun).")
    p.add_argument("dir", metavar="DIR", help="directory written by `hqcnbv reproduce --out`")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Rebuild the report; exit 0."""
    rep = rebuild(args.dir)
    verdicts = ", ".join(f"{c.number}: {c.verdict}" for c in rep.claims)
    sys.stdout.write(f"report: {rep.report} ({len(rep.figures)} figures; {rep.n_ok} runs, "
                     f"{rep.n_failed} failed, {rep.n_missing} not run); claims {verdicts}\n")
    return 0
