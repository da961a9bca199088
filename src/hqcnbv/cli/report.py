"""``hqcnbv report DIR``: rebuild results.csv, the figures and REPORT.md from DIR/runs/."""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["register", "run"]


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
    from hqcnbv.experiments.report import build_report

    rep = build_report(args.dir)
    verdicts = ", ".join(f"{c.number}: {c.verdict}" for c in rep.claims)
    sys.stdout.write(f"report: {rep.report} ({len(rep.figures)} figures; {rep.n_ok} runs, "
                     f"{rep.n_failed} failed, {rep.n_missing} not run); claims {verdicts}\n")
    return 0
