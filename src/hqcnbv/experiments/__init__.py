"""The paper's section-6 experiments and those beyond it: experiment table, tasks, sweep runner,
results (``results.csv``, ``results.parquet``), paired comparisons, claims, report (the report's
figures are drawn by :mod:`hqcnbv.plotting.figures`).
"""

from __future__ import annotations

from hqcnbv.experiments.bootstrap import Interval, paired_difference
from hqcnbv.experiments.claims import (
    CLAIMS,
    Check,
    ClaimResult,
    ClaimSpec,
    evaluate_claims,
    verdict,
)
from hqcnbv.experiments.compare import Comparison, compare
from hqcnbv.experiments.directory import load_suite, save_suite
from hqcnbv.experiments.experiment_table import EXPERIMENTS, Arm, Experiment, default_experiments
from hqcnbv.experiments.report import (
    ReportData,
    ReportFigures,
    ReportSummary,
    build_report,
    build_report_from_results,
)
from hqcnbv.experiments.results import Results, RunSeries
from hqcnbv.experiments.rows import write_results_csv
from hqcnbv.experiments.runner import (
    SweepSummary,
    execute_task,
    open_executor,
    run_sweep,
    strip_timing,
)
from hqcnbv.experiments.scenes import resolve_scene
from hqcnbv.experiments.tasks import (
    SuiteConfig,
    TaskSpec,
    build_tasks,
    config_hash,
    default_suite,
    quick_suite,
    seed_sequence,
)

__all__ = [
    "Arm",
    "CLAIMS",
    "Check",
    "ClaimResult",
    "ClaimSpec",
    "Comparison",
    "EXPERIMENTS",
    "Experiment",
    "Interval",
    "ReportData",
    "ReportFigures",
    "ReportSummary",
    "Results",
    "RunSeries",
    "SuiteConfig",
    "SweepSummary",
    "TaskSpec",
    "build_report",
    "build_report_from_results",
    "compare",
    "build_tasks",
    "config_hash",
    "default_experiments",
    "default_suite",
    "evaluate_claims",
    "execute_task",
    "load_suite",
    "open_executor",
    "paired_difference",
    "quick_suite",
    "resolve_scene",
    "run_sweep",
    "save_suite",
    "seed_sequence",
    "strip_timing",
    "verdict",
    "write_results_csv",
]
