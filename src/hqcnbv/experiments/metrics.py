"""Per-run metrics that compare arms on equal work, read at levels that *every* run of a
comparison (a set of arms on one scene) reached: path to a common coverage level, and the area
under coverage against path (runs of different planners stop at different coverages, so a
path read "where each run first reaches 95 %, or at its end" would compare different work).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from hqcnbv.experiments.results import RunSeries

__all__ = [
    "LEVEL_STEP",
    "common_level",
    "common_path",
    "path_to",
    "efficiency_at",
    "coverage_auc",
]

#: Resolution of the common coverage level (0.1 percentage points).
LEVEL_STEP = 0.001


def common_level(runs: Iterable[RunSeries], cap: float = 1.0) -> float | None:
    """The highest level (multiple of :data:`LEVEL_STEP`, at most ``cap``) every run reached.

    ``None`` without runs.

    Notes
    -----
    The lowest final coverage over the runs, floored to :data:`LEVEL_STEP` and capped at the
    suite's stop level.
    """
    finals = [r.final_coverage for r in runs if r.n_views]
    if not finals:
        return None
    low = math.floor(min(finals) / LEVEL_STEP + 1e-9) * LEVEL_STEP
    return round(min(cap, low), 6)


def common_path(runs: Iterable[RunSeries]) -> float | None:
    """The shortest total path length over ``runs`` [units]; ``None`` without runs."""
    totals = [float(r.path_length[-1]) for r in runs if r.n_views]
    return min(totals) if totals else None


def path_to(run: RunSeries, level: float) -> float | None:
    """Path length up to the first view reaching ``level`` [units]; ``None`` if never."""
    v = run.views_to(level)
    return None if v is None else float(run.path_length[v - 1])


def efficiency_at(run: RunSeries, level: float) -> float | None:
    """Coverage [%] per unit of path [%/unit] at the first view reaching ``level``.

    ``None`` if the run never reaches ``level`` or has not moved by then.
    """
    v = run.views_to(level)
    if v is None:
        return None
    length = float(run.path_length[v - 1])
    return 100.0 * float(run.coverage[v - 1]) / length if length > 0 else None


def coverage_auc(run: RunSeries, horizon: float) -> float | None:
    """Mean coverage [0, 1] over the first ``horizon`` units of path.

    ``None`` if ``horizon`` is not positive or the run's path is shorter than ``horizon``.

    Notes
    -----
    The area under coverage against path over ``[0, P]`` divided by ``P`` (``P`` the
    :func:`common_path`, the shortest total path over the runs): the mean coverage [0, 1] over the
    first ``P`` units of path. Coverage is a step function of path: a view's coverage holds from
    its path length until the next view's.
    """
    if not run.n_views or not (horizon > 0) or float(run.path_length[-1]) < horizon - 1e-9:
        return None
    p = np.minimum(np.asarray(run.path_length, dtype=float), horizon)
    ends = np.append(p[1:], horizon)
    # before the first view (path 0 unless the record says otherwise) nothing is seen
    area = float(np.sum(np.asarray(run.coverage, dtype=float) * np.maximum(ends - p, 0.0)))
    return area / horizon
