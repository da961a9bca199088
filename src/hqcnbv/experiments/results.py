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

Convergence metrics of one optimisation (one planning step of ``hqc``), comparable across
Hamiltonians whose raw energies are not: the *normalised gap* of iteration ``i`` is
``g_i = (c_i - E0) / (c_0 - E0)``, the fraction of the initial gap to the Hamiltonian's own
exact ground energy ``E0`` that remains (1 at the start, 0 at the ground state).
``final_gap`` is that of the step's final energy; ``iters_to_tol`` is the first iteration
(1-based) at which the trailing moving average (window :data:`SMOOTH_WINDOW`) of ``g`` falls
to :data:`GAP_TOL` or below, empty if it never does; ``iterations`` is the trace's length
(comparisons count a step that never converges at ``iterations``).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.experiments.tasks import TaskSpec

__all__ = [
    "CSV_COLUMNS",
    "GAP_TOL",
    "SMOOTH_WINDOW",
    "Stat",
    "RunSeries",
    "BoundRow",
    "Results",
    "stat",
    "smooth",
    "trace_gaps",
    "trace_metrics",
    "bound_views",
    "bound_lower",
    "results_rows",
    "write_results_csv",
]

#: Remaining fraction of the initial gap that counts as converged.
GAP_TOL = 0.10
#: Trailing moving-average window of the smoothed cost [iterations].
SMOOTH_WINDOW = 10

CSV_COLUMNS: tuple[str, ...] = (
    "run_id", "status", "kind", "scene", "planner", "engine", "options", "memberships",
    "seed_index", "max_views", "n_views", "terminated_by", "view", "level", "x", "y", "theta",
    "coverage", "path_length", "step_length", "new_cells", "fallback", "plan_time_s",
    "final_energy", "ground_energy", "cost_start", "final_gap", "iters_to_tol", "iterations",
    "evaluations", "lower_bound", "error",
)


@dataclass(frozen=True)
class Stat:
    """Mean, sample standard deviation (ddof 1; 0 for one value) and count."""

    mean: float
    std: float
    n: int

    def fmt(self, digits: int = 1, scale: float = 1.0, unit: str = "") -> str:
        """``"mean ± std (n=N)"``; ``"n/a"`` without data."""
        if self.n == 0 or not math.isfinite(self.mean):
            return "n/a"
        return (f"{self.mean * scale:.{digits}f} ± {self.std * scale:.{digits}f}{unit} "
                f"(n={self.n})")

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean, "std": self.std, "n": self.n}


def stat(values: Iterable[float]) -> Stat:
    """:class:`Stat` of the finite values in ``values``."""
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if arr.size == 0:
        return Stat(math.nan, math.nan, 0)
    std = float(np.std(arr, ddof=1)) if arr.size > 1 else 0.0
    return Stat(float(np.mean(arr)), std, int(arr.size))


def smooth(values: Sequence[float] | NDArray[np.float64], window: int = SMOOTH_WINDOW
           ) -> NDArray[np.float64]:
    """Trailing moving average with a growing window at the start."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return x
    c = np.cumsum(np.insert(x, 0, 0.0))
    idx = np.arange(1, x.size + 1)
    lo = np.maximum(0, idx - window)
    return (c[idx] - c[lo]) / (idx - lo)


def trace_gaps(cost_trace: Sequence[float], ground_energy: float) -> NDArray[np.float64] | None:
    """Normalised gaps ``(c_i - E0) / (c_0 - E0)``; ``None`` if the start is at the ground."""
    c = np.asarray([math.nan if v is None else v for v in cost_trace], dtype=float)
    if c.size == 0 or not math.isfinite(c[0]) or not math.isfinite(ground_energy):
        return None
    scale = c[0] - ground_energy
    if scale <= 1e-9 * max(1.0, abs(ground_energy)):
        return None
    return np.asarray((c - ground_energy) / scale, dtype=float)


def trace_metrics(cost_trace: Sequence[float], final_energy: float | None,
                  ground_energy: float | None, *, tol: float = GAP_TOL,
                  window: int = SMOOTH_WINDOW) -> dict[str, float | None]:
    """``cost_start``, ``final_gap`` and ``iters_to_tol`` of one optimisation (see module)."""
    out: dict[str, float | None] = {"cost_start": None, "final_gap": None, "iters_to_tol": None,
                                    "iterations": float(len(cost_trace)) if cost_trace else None}
    if ground_energy is None or not cost_trace:
        return out
    out["cost_start"] = float(cost_trace[0]) if cost_trace[0] is not None else None
    gaps = trace_gaps(cost_trace, float(ground_energy))
    if gaps is None:
        return out
    scale = float(cost_trace[0]) - float(ground_energy)
    final = final_energy if final_energy is not None else cost_trace[-1]
    out["final_gap"] = (float(final) - float(ground_energy)) / scale
    sm = smooth(gaps, window)
    hit = np.flatnonzero(sm <= tol)
    out["iters_to_tol"] = float(hit[0] + 1) if hit.size else None
    return out


def bound_views(bound: Mapping[str, Any] | None, level: float) -> int | None:
    """Views the oracle bound needs for ``level``, read from its ``to_dict()`` record.

    Reads :class:`hqcnbv.planners.oracle.OracleBound` records (``levels[i].best_views``, the
    smallest cover found) and also accepts ``{"views_to": {"0.9": n}}``, ``{"views": {"0.9": n}}``,
    ``{"levels": [...], "views": [...]}`` and ``{"bounds": [{"level", "views"}]}``.
    """
    if not bound:
        return None

    def from_map(m: Mapping[str, Any]) -> int | None:
        for k, v in m.items():
            try:
                if abs(float(k) - level) < 1e-9:
                    return None if v is None else int(v)
            except (TypeError, ValueError):
                continue
        return None

    levels = bound.get("levels")
    if isinstance(levels, list) and levels and isinstance(levels[0], Mapping):
        for item in levels:  # hqcnbv.planners.oracle.OracleBound.to_dict()
            if abs(float(item.get("level", -1)) - level) < 1e-9:
                n = item.get(key_best) if (key_best := "best_views") in item else item.get("views")
                return None if n is None else int(n)
        return None
    for key in ("views_to", "views_needed", "views"):
        v = bound.get(key)
        if isinstance(v, Mapping):
            return from_map(v)
        if isinstance(v, list) and isinstance(bound.get("levels"), list):
            for lv, n in zip(bound["levels"], v, strict=False):
                if abs(float(lv) - level) < 1e-9:
                    return None if n is None else int(n)
            return None
    for key in ("bounds", "results"):
        v = bound.get(key)
        if isinstance(v, list):
            for item in v:
                if isinstance(item, Mapping) and abs(float(item.get("level", -1)) - level) < 1e-9:
                    n = item.get("views", item.get("n_views"))
                    return None if n is None else int(n)
    return None


def bound_lower(bound: Mapping[str, Any] | None, level: float) -> int | None:
    """The proven lower bound on the views for ``level`` (``None`` if not recorded)."""
    levels = (bound or {}).get("levels")
    if isinstance(levels, list):
        for item in levels:
            if isinstance(item, Mapping) and abs(float(item.get("level", -1)) - level) < 1e-9:
                n = item.get("lower_bound")
                return None if n is None else int(n)
    return None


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
    import os
    import tempfile

    path = Path(path)
    rows = results_rows(tasks, records)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=CSV_COLUMNS, restval="")
            w.writeheader()
            w.writerows(rows)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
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
