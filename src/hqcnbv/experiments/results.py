"""From run records to the results table (``results.csv``) and back.

``results.csv`` has one row per run and view (episodes), one row per run and coverage level
(oracle bounds, ``kind == "bound"``: ``view`` is the smallest number of views found that reach
the level, ``lower_bound`` the proven lower bound, both empty if unknown) and one row per
failed run (``status == "failed"``, no view). The claims and most figures are computed from
this table only (:meth:`Results.from_csv`), so the report's numbers can be recomputed from it by
anyone.

Columns: ``run_id, status, kind, scene, planner, engine, options, memberships, seed_index,
max_views, n_views, terminated_by, view, level, x, y, theta, coverage, path_length,
step_length, new_cells, fallback, plan_time_s, final_energy, ground_energy, cost_start,
final_gap, iters_to_tol, iterations, evaluations, lower_bound, error``. ``memberships`` lists
the ``experiment:arm`` pairs using the run, separated by spaces.

The convergence columns (``cost_start``, ``final_gap``, ``iters_to_tol``, ``iterations``) are
defined in :mod:`hqcnbv.experiments.stats`.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.experiments import stats
from hqcnbv.experiments.stats import trace_metrics
from hqcnbv.experiments.tasks import TaskSpec
from hqcnbv.foundation.deprecation import moved_names
from hqcnbv.foundation.io import write_text_atomic

__all__ = [
    "CSV_COLUMNS",
    "RunSeries",
    "BoundRow",
    "Results",
    "bound_views",
    "bound_lower",
    "results_rows",
    "write_results_csv",
]

#: Names that moved to :mod:`hqcnbv.experiments.stats` (aliases for one release).
__getattr__ = moved_names(__name__, dict.fromkeys(
    ("GAP_TOL", "SMOOTH_WINDOW", "Stat", "stat", "smooth", "trace_gaps"), stats))

CSV_COLUMNS: tuple[str, ...] = (
    "run_id", "status", "kind", "scene", "planner", "engine", "options", "memberships",
    "seed_index", "max_views", "n_views", "terminated_by", "view", "level", "x", "y", "theta",
    "coverage", "path_length", "step_length", "new_cells", "fallback", "plan_time_s",
    "final_energy", "ground_energy", "cost_start", "final_gap", "iters_to_tol", "iterations",
    "evaluations", "lower_bound", "error",
)


def _level_record(bound: Mapping[str, Any] | None, level: float) -> Mapping[str, Any] | None:
    for item in (bound or {}).get("levels") or ():
        if abs(float(item["level"]) - level) < 1e-9:
            return item  # type: ignore[no-any-return]
    return None


def bound_views(bound: Mapping[str, Any] | None, level: float) -> int | None:
    """Views the oracle bound needs for ``level`` (the smallest cover found; ``None``: none).

    ``bound`` is an :class:`hqcnbv.planners.oracle.OracleBound` record (``to_dict()``).
    """
    n = (_level_record(bound, level) or {}).get("best_views")
    return None if n is None else int(n)


def bound_lower(bound: Mapping[str, Any] | None, level: float) -> int | None:
    """The proven lower bound on the views for ``level`` (``None`` if not recorded)."""
    n = (_level_record(bound, level) or {}).get("lower_bound")
    return None if n is None else int(n)


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def _memberships(members: Iterable[tuple[str, str]]) -> str:
    return " ".join(f"{e}:{a}" for e, a in members)


def results_rows(tasks: Sequence[TaskSpec], records: Mapping[str, Mapping[str, Any]]
                 ) -> list[dict[str, str]]:
    """The rows of ``results.csv`` for the suite's tasks that have a record."""
    rows: list[dict[str, str]] = []
    for t in tasks:
        rec = records.get(t.id)
        if rec is None:
            continue
        cfg = t.config
        options = dict(cfg.get("options") or {})
        base = {
            "run_id": t.id, "status": str(rec.get("status")), "kind": str(cfg.get("kind")),
            "scene": t.scene, "planner": t.planner,
            "engine": str(options.get("engine", "")) if t.planner == "hqc" else "",
            "options": json.dumps(options, sort_keys=True, separators=(",", ":")),
            "memberships": _memberships(t.memberships), "seed_index": str(t.seed_index),
            "max_views": _fmt(cfg.get("max_views")),
        }
        if rec.get("status") != "ok":
            err = rec.get("error") or {}
            msg = f"{err.get('type', 'Error')}: {err.get('message', '')}".splitlines()
            rows.append({**base, "error": msg[0] if msg else ""})
            continue
        if cfg.get("kind") == "bound":
            for level in cfg.get("levels", ()):
                rows.append({**base, "level": _fmt(float(level)),
                             "view": _fmt(bound_views(rec.get("bound"), float(level))),
                             "lower_bound": _fmt(bound_lower(rec.get("bound"), float(level)))})
            continue
        ep = rec["episode"]
        views = ep["views"]
        for i, v in enumerate(views, start=1):
            d = v.get("diagnostics") or {}
            m = trace_metrics(d.get("cost_trace") or [], d.get("final_energy"),
                              d.get("ground_energy")) if "cost_trace" in d else {}
            rows.append({
                **base, "n_views": str(len(views)), "terminated_by": str(ep["terminated_by"]),
                "view": str(i), "x": _fmt(v["x"]), "y": _fmt(v["y"]), "theta": _fmt(v["theta"]),
                "coverage": _fmt(v["coverage"]), "path_length": _fmt(v["path_length"]),
                "step_length": _fmt(v["step_length"]), "new_cells": _fmt(v.get("new_cells")),
                "fallback": _fmt(bool(v["fallback"])), "plan_time_s": _fmt(v["plan_time_s"]),
                "final_energy": _fmt(_float(d.get("final_energy"))),
                "ground_energy": _fmt(_float(d.get("ground_energy"))),
                "cost_start": _fmt(m.get("cost_start")), "final_gap": _fmt(m.get("final_gap")),
                "iters_to_tol": _fmt(m.get("iters_to_tol")),
                "iterations": _fmt(m.get("iterations")),
                "evaluations": _fmt(d.get("evaluations")),
            })
    return rows


def _float(v: Any) -> float | None:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def write_results_csv(path: str | Path, tasks: Sequence[TaskSpec],
                      records: Mapping[str, Mapping[str, Any]]) -> int:
    """Write ``results.csv`` (atomically); returns the number of rows."""
    rows = results_rows(tasks, records)
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, restval="")
    w.writeheader()
    w.writerows(rows)
    write_text_atomic(path, buf.getvalue())
    return len(rows)


def _num(s: str) -> float:
    return float(s) if s not in ("", None) else math.nan


@dataclass(frozen=True)
class RunSeries:
    """One episode as read back from ``results.csv`` (arrays indexed by view - 1)."""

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
    """One oracle-bound row of ``results.csv``."""

    run_id: str
    scene: str
    memberships: tuple[tuple[str, str], ...]
    level: float
    views: int | None
    lower_bound: int | None = None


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
        ``run_id, scene, planner, memberships, error`` of every failed run.
    """

    def __init__(self, runs: list[RunSeries], bounds: list[BoundRow],
                 failed: list[dict[str, str]]):
        self.runs = runs
        self.bounds = bounds
        self.failed = failed

    @classmethod
    def from_rows(cls, rows: Iterable[Mapping[str, str]]) -> Results:
        """Group ``results.csv`` rows by run."""
        per_run: dict[str, list[Mapping[str, str]]] = {}
        bounds: list[BoundRow] = []
        failed: list[dict[str, str]] = []
        for r in rows:
            if r["status"] != "ok":
                failed.append({k: r[k] for k in ("run_id", "scene", "planner", "memberships",
                                                  "error")})
            elif r["kind"] == "bound":
                bounds.append(BoundRow(r["run_id"], r["scene"], _parse_members(r["memberships"]),
                                       float(r["level"]),
                                       int(r["view"]) if r["view"] else None,
                                       int(r["lower_bound"]) if r["lower_bound"] else None))
            else:
                per_run.setdefault(r["run_id"], []).append(r)
        runs = []
        for rid, rs in per_run.items():
            rs = sorted(rs, key=lambda r: int(r["view"]))
            first = rs[0]

            def col(name: str, rs: list[Mapping[str, str]] = rs) -> NDArray[np.float64]:
                return np.asarray([_num(r[name]) for r in rs], dtype=float)

            runs.append(RunSeries(
                rid, first["scene"], first["planner"], first["engine"], first["options"],
                int(first["seed_index"]), int(first["max_views"]), first["terminated_by"],
                _parse_members(first["memberships"]), col("coverage"), col("path_length"),
                col("plan_time_s"), col("final_gap"), col("iters_to_tol"), col("iterations")))
        return cls(runs, bounds, failed)

    @classmethod
    def from_csv(cls, path: str | Path) -> Results:
        """Read ``results.csv``."""
        with open(path, encoding="utf-8", newline="") as fh:
            return cls.from_rows(list(csv.DictReader(fh)))

    def select(self, experiment: str, arm: str, scene: str) -> list[RunSeries]:
        """Finished runs of ``arm`` of ``experiment`` on ``scene``, by seed index."""
        out = [r for r in self.runs if r.scene == scene and (experiment, arm) in r.memberships]
        return sorted(out, key=lambda r: r.seed_index)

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
