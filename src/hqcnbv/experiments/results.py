"""The results table read back, grouped by run (:class:`Results`, :class:`RunSeries`), from
``results.parquet`` or ``results.csv``; its rows and columns are defined in
:mod:`hqcnbv.experiments.rows`, and the claims, comparisons and figures only read it.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError

__all__ = [
    "RunSeries",
    "BoundRow",
    "Results",
    "check_row",
]


def _num(s: str) -> float:
    return float(s) if s not in ("", None) else math.nan


@dataclass(frozen=True)
class RunSeries:
    """One episode as read back from the results table (arrays indexed by view - 1).

    ``gap_curve`` is the run's mean smoothed normalised gap against iteration
    (:func:`~hqcnbv.experiments.stats.run_gap_curve`; ``None`` without optimiser traces or
    when read from ``results.csv``), ``wall_time_s`` the run's wall time [s] and
    ``cpu_time_s`` its CPU time [s]. A team run (:func:`~hqcnbv.experiments.rows.team_rows`)
    is indexed by round and has ``robots``, ``makespan`` and ``overlap``.
    """

    run_id: str
    scene: str
    planner: str
    engine: str
    options: str
    seed_index: int
    max_views: int
    terminated_by: str
    memberships: tuple[tuple[str, str], ...]
    coverage: NDArray[np.float64]
    path_length: NDArray[np.float64]
    plan_time_s: NDArray[np.float64]
    final_gap: NDArray[np.float64]
    iters_to_tol: NDArray[np.float64]
    iterations: NDArray[np.float64]
    gap_curve: NDArray[np.float64] | None = None
    wall_time_s: float = math.nan
    package_version: str = ""
    frontiers_left: int | None = None
    robots: int = 1
    makespan: NDArray[np.float64] | None = None
    overlap: NDArray[np.float64] | None = None
    cpu_time_s: float = math.nan

    def makespan_to(self, level: float) -> float | None:
        """A team run's makespan at the first round reaching ``level`` (``None`` if it never
        does, or for a single-robot run) [units of path at unit speed]."""
        hit = np.flatnonzero(self.coverage >= level - 1e-12)
        if self.makespan is None or not hit.size:
            return None
        return float(self.makespan[hit[0]])

    @property
    def n_views(self) -> int:
        return int(self.coverage.size)

    @property
    def final_coverage(self) -> float:
        return float(self.coverage[-1]) if self.coverage.size else 0.0

    def coverage_at(self, n_views: int) -> float:
        """Coverage after ``n_views`` views (the final coverage if the run stopped before)."""
        return float(self.coverage[min(n_views, self.n_views) - 1])

    def curve(self, n_views: int) -> NDArray[np.float64]:
        """Coverage after views ``1..n_views``, padded with the final coverage."""
        return np.asarray([self.coverage_at(k) for k in range(1, n_views + 1)], dtype=float)

    def coverage_area(self) -> float:
        """Mean coverage [0, 1] over views ``1..max_views`` (the area under coverage against
        views over the budget, divided by it).

        Notes
        -----
        A run that ends before its budget (done, stalled, gave up) holds its final coverage to
        the budget, as :meth:`coverage_at` does. Unlike views to a level it has no censored
        value: every run contributes the whole of its curve, whether it reaches the level or
        not, and a run that is faster early scores higher at equal final coverage.
        """
        budget = max(int(self.max_views), 1)
        if not self.n_views:
            return 0.0
        cov = np.asarray(self.coverage[:budget], dtype=float)
        held = float(cov[-1]) * (budget - cov.size)
        return (float(cov.sum()) + held) / budget

    def views_to(self, level: float) -> int | None:
        """Views needed to reach ``level``; ``None`` if the run never does."""
        hit = np.flatnonzero(self.coverage >= level - 1e-12)
        return int(hit[0] + 1) if hit.size else None

    def views_to_censored(self, level: float) -> int:
        """:meth:`views_to`, with runs that never reach ``level`` counted at the budget."""
        v = self.views_to(level)
        return v if v is not None else self.max_views

    def stop_view(self, level: float) -> int:
        """The first view reaching ``level``, or the last view."""
        v = self.views_to(level)
        return v if v is not None else self.n_views

    def path_at_stop(self, level: float) -> float:
        """Executed path length up to :meth:`stop_view` [units]."""
        return float(self.path_length[self.stop_view(level) - 1])

    def efficiency(self, level: float) -> float | None:
        """Coverage in percent per unit of path at :meth:`stop_view` [%/unit]."""
        k = self.stop_view(level)
        length = float(self.path_length[k - 1])
        return 100.0 * float(self.coverage[k - 1]) / length if length > 0 else None

    def mean_final_gap(self) -> float:
        """Mean normalised final gap over the planning steps that have one."""
        arr = self.final_gap[np.isfinite(self.final_gap)]
        return float(np.mean(arr)) if arr.size else math.nan

    def mean_iters_to_tol(self) -> float:
        """Mean iterations to converge over the steps with a gap (never: the trace length)."""
        ok = np.isfinite(self.final_gap) & np.isfinite(self.iterations)
        if not ok.any():
            return math.nan
        its = np.where(np.isfinite(self.iters_to_tol), self.iters_to_tol, self.iterations)
        return float(np.mean(its[ok]))


@dataclass(frozen=True)
class BoundRow:
    """One oracle-bound row of the results table."""

    run_id: str
    scene: str
    memberships: tuple[tuple[str, str], ...]
    level: float
    views: int | None
    lower_bound: int | None = None
    wall_time_s: float = math.nan
    package_version: str = ""
    cpu_time_s: float = math.nan


def _series(rid: str, rs: list[Mapping[str, Any]]) -> RunSeries:
    rs = sorted(rs, key=lambda r: int(r["view"]))
    first = rs[0]

    def col(name: str) -> NDArray[np.float64]:
        return np.asarray([_num(r[name]) for r in rs], dtype=float)

    curve = first.get("gap_curve")
    team = first.get("robots") not in (None, "")
    return RunSeries(
        rid, first["scene"], first["planner"], first["engine"], first["options"],
        int(first["seed_index"]), int(first["max_views"]), first["terminated_by"],
        _parse_members(first["memberships"]), col("coverage"), col("path_length"),
        col("plan_time_s"), col("final_gap"), col("iters_to_tol"), col("iterations"),
        None if curve is None or curve == "" else np.asarray(curve, dtype=float),
        _num(first.get("wall_time_s", "")), str(first.get("package_version", "")),
        _count(first.get("frontiers_left")), _count(first.get("robots")) or 1,
        makespan=col("makespan") if team else None, overlap=col("overlap") if team else None,
        cpu_time_s=_num(first.get("cpu_time_s", "")))


def _count(value: Any) -> int | None:
    """An optional count column: ``None`` when empty or missing."""
    if value is None or value == "":
        return None
    return int(float(value))


_STATUSES = ("ok", "failed")
_KINDS = ("episode", "bound")


def _bad_value(source: str, i: int, col: str, want: str, got: Any) -> ConfigError:
    shown = repr(got) if len(repr(got)) <= 40 else repr(got)[:37] + "..."
    return ConfigError(f"expected {want}, got {shown}", source=source, field=f"row {i}: {col}")


def _as_number(r: Mapping[str, Any], col: str, i: int, source: str, *, integer: bool,
               low: float = -math.inf, high: float = math.inf) -> None:
    text = r.get(col, "")
    want = "an integer" if integer else "a finite number"
    want += "" if (low, high) == (-math.inf, math.inf) else f" in [{low:g}, {high:g}]"
    try:
        v = int(text) if integer else float(text)
    except (TypeError, ValueError):
        raise _bad_value(source, i, col, want, text) from None
    if not (math.isfinite(v) and low <= v <= high):
        raise _bad_value(source, i, col, want, text)


def check_row(r: Mapping[str, Any], i: int, source: str) -> None:
    """Raise :class:`ConfigError` naming ``source``, row ``i`` and the column unless the row
    (as text) has what a report reads: a status, a kind, parseable memberships, and for a
    finished episode its view, coverage in [0, 1], seed index and budget; for a bound its
    level."""
    status = r.get("status", "")
    if status not in _STATUSES:
        raise _bad_value(source, i, "status", "'ok' or 'failed'", status or None)
    members = r.get("memberships", "")
    if not isinstance(members, str) or any(
            not e or not a for e, _, a in (m.partition(":") for m in members.split())):
        raise _bad_value(source, i, "memberships", "'experiment:arm' items", members)
    if status != "ok":
        return
    kind = r.get("kind", "")
    if kind not in _KINDS:
        raise _bad_value(source, i, "kind", "'episode' or 'bound'", kind or None)
    if kind == "bound":
        _as_number(r, "level", i, source, integer=False, low=0.0, high=1.0)
        return
    _as_number(r, "view", i, source, integer=True, low=1)
    _as_number(r, "coverage", i, source, integer=False, low=0.0, high=1.0)
    _as_number(r, "seed_index", i, source, integer=True, low=0)
    _as_number(r, "max_views", i, source, integer=True, low=1)


def _parse_members(text: str) -> tuple[tuple[str, str], ...]:
    out = []
    for item in text.split():
        e, _, a = item.partition(":")
        out.append((e, a))
    return tuple(out)


class Results:
    """The results table, grouped by run.

    Parameters
    ----------
    runs : list of RunSeries
        Finished episodes.
    bounds : list of BoundRow
        Oracle-bound rows.
    failed : list of dict
        ``run_id, scene, planner, memberships, error, wall_time_s, package_version`` of every
        failed run.
    table : pyarrow.Table, optional
        The table itself (:meth:`to_dataframe`), when read from a file.
    episodes : Mapping of str to dict, optional
        Episode records by run id (those of the sample panels).
    """

    def __init__(self, runs: list[RunSeries], bounds: list[BoundRow],
                 failed: list[dict[str, str]], *, table: Any = None,
                 episodes: Mapping[str, Mapping[str, Any]] | None = None):
        self.runs = runs
        self.bounds = bounds
        self.failed = failed
        self.table = table
        self.episodes = dict(episodes or {})
        self._index: dict[tuple[str, str, str], list[RunSeries]] | None = None

    @classmethod
    def from_rows(cls, rows: Iterable[Mapping[str, Any]], *, table: Any = None,
                  episodes: Mapping[str, Mapping[str, Any]] | None = None,
                  source: str = "results") -> Results:
        """Group rows of the results table (as text, :mod:`~hqcnbv.experiments.rows`) by run.

        Raises
        ------
        ConfigError
            Naming ``source``, the row and the column of a value a report cannot use
            (:func:`check_row`).
        """
        per_run: dict[str, list[Mapping[str, Any]]] = {}
        bounds: list[BoundRow] = []
        failed: list[dict[str, str]] = []
        for i, r in enumerate(rows):
            check_row(r, i, source)
            wall, version = _num(r.get("wall_time_s", "")), str(r.get("package_version", ""))
            if r["status"] != "ok":
                failed.append({k: r.get(k, "") for k in ("run_id", "scene", "planner",
                                                         "memberships", "error",
                                                         "wall_time_s", "package_version")})
            elif r["kind"] == "bound":
                bounds.append(BoundRow(r["run_id"], r["scene"], _parse_members(r["memberships"]),
                                       float(r["level"]),
                                       int(r["view"]) if r["view"] else None,
                                       int(r["lower_bound"]) if r["lower_bound"] else None,
                                       wall, version, _num(r.get("cpu_time_s", ""))))
            else:
                per_run.setdefault(r["run_id"], []).append(r)
        runs = [_series(rid, rs) for rid, rs in per_run.items()]
        return cls(runs, bounds, failed, table=table, episodes=episodes)

    @classmethod
    def from_table(cls, table: Any, *, episodes: Mapping[str, Mapping[str, Any]] | None = None,
                   source: str = "results") -> Results:
        """Group a pyarrow table of :data:`~hqcnbv.experiments.rows.TABLE_COLUMNS` by run."""
        from hqcnbv.experiments.store import table_to_rows

        return cls.from_rows(table_to_rows(table), table=table, episodes=episodes,
                             source=source)

    @classmethod
    def from_csv(cls, path: str | Path) -> Results:
        """Read ``results.csv`` (no gap curves: the CSV does not hold them)."""
        from hqcnbv.experiments.store import rows_to_table

        with open(path, encoding="utf-8", newline="") as fh:
            rows = list(csv.DictReader(fh))
        return cls.from_rows(rows, table=rows_to_table(rows), source=str(path))

    @classmethod
    def from_parquet(cls, path: str | Path) -> Results:
        """Read ``results.parquet`` (:mod:`hqcnbv.experiments.store`)."""
        from hqcnbv.experiments.store import read_parquet

        table, stored = read_parquet(path)
        return cls.from_table(table, episodes=stored.episodes, source=str(path))

    def to_dataframe(self) -> Any:
        """The results table as a :class:`pandas.DataFrame` (the columns of
        ``results.parquet``; strings are categoricals). pandas is imported here only.

        Raises
        ------
        ConfigError
            pandas is not installed, or these results were not read from a table.
        """
        try:
            import pandas  # noqa: F401 - only to give a clear error
        except ImportError:
            raise ConfigError("to_dataframe needs pandas (`pip install pandas`)",
                              source="Results.to_dataframe") from None
        if self.table is None:
            raise ConfigError("these results were not read from a table (use "
                              "Results.from_parquet or Results.from_csv)",
                              source="Results.to_dataframe")
        return self.table.to_pandas()

    def select(self, experiment: str, arm: str, scene: str) -> list[RunSeries]:
        """Finished runs of ``arm`` of ``experiment`` on ``scene``, by seed index."""
        if self._index is None:
            index: dict[tuple[str, str, str], list[RunSeries]] = {}
            for r in self.runs:
                for e, a in r.memberships:
                    index.setdefault((e, a, r.scene), []).append(r)
            self._index = {k: sorted(v, key=lambda r: r.seed_index) for k, v in index.items()}
        return list(self._index.get((experiment, arm, scene), ()))

    def run_ids(self) -> set[str]:
        """Ids of the finished runs and bounds."""
        return {r.run_id for r in self.runs} | {b.run_id for b in self.bounds}

    def bound_views(self, experiment: str, scene: str, level: float) -> int | None:
        """Views the oracle bound of ``experiment`` needs on ``scene`` for ``level``."""
        for b in self.bounds:
            if b.scene == scene and abs(b.level - level) < 1e-9 and any(
                    e == experiment for e, _ in b.memberships):
                return b.views
        return None

    def bound_row(self, experiment: str, scene: str, level: float) -> BoundRow | None:
        """The oracle-bound row of ``experiment`` on ``scene`` at ``level``."""
        for b in self.bounds:
            if b.scene == scene and abs(b.level - level) < 1e-9 and any(
                    e == experiment for e, _ in b.memberships):
                return b
        return None

    def has_bound(self, experiment: str, scene: str) -> bool:
        return any(b.scene == scene and any(e == experiment for e, _ in b.memberships)
                   for b in self.bounds)
