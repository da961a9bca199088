"""The data a report is rendered and its figures are drawn from."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hqcnbv.experiments.claims import ClaimResult
from hqcnbv.experiments.compare import Comparison
from hqcnbv.experiments.results import Results
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec

__all__ = ["ReportData", "ReportFigures"]


@dataclass(frozen=True)
class ReportData:
    """What a report is built from; the figures are drawn from it too.

    Attributes
    ----------
    out_dir : Path
        Where the report and its figures are written.
    suite : SuiteConfig
        The suite.
    tasks : tuple of TaskSpec
        The suite's tasks.
    records : Mapping
        Run records by task id; empty when the report is rebuilt from ``results.parquet``
        (nothing in the report reads them: the results table holds what it needs).
    results : Results
        The results table.
    claims : tuple of ClaimResult
        The claims evaluated on ``results``.
    comparisons : Mapping of str to Comparison
        The comparison table of every coverage experiment, by experiment id.
    sessions : tuple of dict
        The sweep sessions (machine, revision, wall time).
    """

    out_dir: Path
    suite: SuiteConfig
    tasks: tuple[TaskSpec, ...]
    records: Mapping[str, Mapping[str, Any]]
    results: Results
    claims: tuple[ClaimResult, ...]
    comparisons: Mapping[str, Comparison] = field(default_factory=dict)
    sessions: tuple[dict[str, Any], ...] = ()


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
