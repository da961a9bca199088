"""From run records to the rows of the results table (``results.csv``, ``results.parquet``), from
which alone the claims and the figures are computed, so that anyone can recompute the report's
numbers from it.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from hqcnbv.experiments.stats import run_gap_curve, trace_metrics
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec
from hqcnbv.foundation.io import write_text_atomic

__all__ = [
    "CSV_COLUMNS",
    "TABLE_COLUMNS",
    "COLUMN_KINDS",
    "OPTIONAL_COLUMNS",
    "bound_views",
    "bound_lower",
    "results_rows",
    "team_rows",
    "write_results_csv",
    "write_rows_csv",
    "sample_episodes",
]

CSV_COLUMNS: tuple[str, ...] = (
    "run_id", "status", "kind", "scene", "planner", "engine", "options", "memberships",
    "seed_index", "max_views", "n_views", "terminated_by", "view", "level", "x", "y", "theta",
    "coverage", "path_length", "step_length", "new_cells", "fallback", "plan_time_s",
    "final_energy", "ground_energy", "cost_start", "final_gap", "iters_to_tol", "iterations",
    "evaluations", "lower_bound", "error", "wall_time_s", "package_version",
    "decision_is_argmin", "device_same_majority", "device_tvd", "frontiers_left",
    "control_p_samples", "control_p_evaluations", "control_p_time", "robots", "makespan",
    "overlap", "cpu_time_s",
)
#: The columns of ``results.parquet`` and :meth:`Results.to_dataframe`.
TABLE_COLUMNS: tuple[str, ...] = (*CSV_COLUMNS, "gap_curve")
#: Columns a table written before they existed may lack (read back as empty).
OPTIONAL_COLUMNS: tuple[str, ...] = ("frontiers_left", "control_p_samples",
                                     "control_p_evaluations", "control_p_time", "robots",
                                     "makespan", "overlap", "cpu_time_s")

_INT = ("seed_index", "max_views", "n_views", "view", "new_cells", "lower_bound",
        "frontiers_left", "robots")
_BOOL = ("fallback", "decision_is_argmin", "device_same_majority")
_FLOAT = ("level", "x", "y", "theta", "coverage", "path_length", "step_length", "plan_time_s",
          "final_energy", "ground_energy", "cost_start", "final_gap", "iters_to_tol",
          "iterations", "evaluations", "wall_time_s", "device_tvd", "control_p_samples",
          "control_p_evaluations", "control_p_time", "makespan", "overlap", "cpu_time_s")
#: The type of every column: ``"str"``, ``"int"``, ``"float"``, ``"bool"`` or ``"floats"``
#: (a list of floats); empty text is a missing value.
COLUMN_KINDS: Mapping[str, str] = {
    c: ("int" if c in _INT else "bool" if c in _BOOL else "float" if c in _FLOAT
        else "floats" if c == "gap_curve" else "str") for c in TABLE_COLUMNS}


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
                 ) -> list[dict[str, Any]]:
    """The rows of the results table for the suite's tasks that have a record.

    Every value is the text ``results.csv`` holds (``""`` for none), except ``gap_curve``
    (a list of floats, on the first view of a run with optimiser traces only).

    Notes
    -----
    The table has one row per run and view (episodes), one row per run and coverage level
    (oracle bounds, ``kind == "bound"``: ``view`` is the smallest number of views found that reach
    the level, ``lower_bound`` the proven lower bound, both empty if unknown) and one row per
    failed run (``status == "failed"``, no view). The claims and the figures are computed from
    this table only (:class:`hqcnbv.experiments.results.Results`), so the report's numbers can be
    recomputed from it by anyone.

    Columns (:data:`CSV_COLUMNS`): ``run_id, status, kind, scene, planner, engine, options,
    memberships, seed_index, max_views, n_views, terminated_by, view, level, x, y, theta,
    coverage, path_length, step_length, new_cells, fallback, plan_time_s, final_energy,
    ground_energy, cost_start, final_gap, iters_to_tol, iterations, evaluations, lower_bound,
    error, wall_time_s, package_version, decision_is_argmin, device_same_majority, device_tvd,
    frontiers_left, control_p_samples, control_p_evaluations, control_p_time, robots, makespan,
    overlap``; a team run (its configuration has ``robots``) has one row per round instead
    (:func:`team_rows`).
    ``decision_is_argmin`` says whether a step's decision is the noiseless classical minimum of
    its cost (``hqc`` steps); ``control_p_*`` is the probability that the best of uniformly
    random used codes is a minimum of the same step's ``J`` at the three budgets of the
    objective formulation's in-step controls (equal samples, equal evaluations, equal time);
    ``device_same_majority`` and ``device_tvd`` are a device step's faithful re-run (the
    ``ibm`` engine's ``faithful_check``: the same majority vote, and the total-variation
    distance of the fast and faithful distributions). ``memberships`` lists the
    ``experiment:arm`` pairs using the run, separated by spaces; ``wall_time_s`` [s] and
    ``package_version`` are the run's (repeated on each of its rows). ``results.parquet`` adds
    ``gap_curve`` (:data:`TABLE_COLUMNS`): on a run's first view, the per-run mean of the
    smoothed normalised gap against iteration (:func:`hqcnbv.experiments.stats.run_gap_curve`),
    which Fig. 4 (left) draws.

    The convergence columns (``cost_start``, ``final_gap``, ``iters_to_tol``, ``iterations``) are
    defined in :mod:`hqcnbv.experiments.stats`.
    """
    rows: list[dict[str, Any]] = []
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
            "wall_time_s": _fmt(_float(rec.get("wall_time_s"))),
            "cpu_time_s": _fmt(_float(rec.get("cpu_time_s"))),
            "package_version": str(rec.get("package_version") or ""),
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
        if "robots" in cfg:
            rows.extend(team_rows(base, ep, int(cfg["robots"])))
            continue
        views = ep["views"]
        curve = run_gap_curve(views)
        for i, v in enumerate(views, start=1):
            d = v.get("diagnostics") or {}
            m = trace_metrics(d.get("cost_trace") or [], d.get("final_energy"),
                              d.get("ground_energy")) if "cost_trace" in d else {}
            rows.append({
                **base, "n_views": str(len(views)), "terminated_by": str(ep["terminated_by"]),
                "frontiers_left": _fmt(ep.get("frontiers_left")),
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
                **_decision_columns(d),
            })
            if i == 1 and curve is not None:
                rows[-1]["gap_curve"] = curve
    return rows


def team_rows(base: Mapping[str, str], episode: Mapping[str, Any], robots: int
              ) -> list[dict[str, Any]]:
    """The rows of a team episode: one per round, the start round first (``view`` 1).

    Notes
    -----
    A row's ``coverage`` is the team's after the round, ``path_length`` the executed path over
    all robots so far [units], ``step_length`` the round's time (its longest move at unit
    speed) and ``makespan`` the sum of the round times so far; ``overlap`` is the overlap rate
    ``sum_i c_i - c`` after the round (:func:`hqcnbv.loop.teamrecord.team_metrics`),
    ``new_cells`` the round's new cells over its views, ``plan_time_s`` the team planner's
    time for the round [s]. ``n_views`` counts rounds; the pose columns are empty.
    """
    views = episode["views"]
    rounds = (episode.get("team") or {}).get("rounds") or ()
    head = {**dict.fromkeys(CSV_COLUMNS, ""), **base, "robots": str(robots),
            "n_views": str(len(rounds)), "terminated_by": str(episode["terminated_by"]),
            "frontiers_left": _fmt(episode.get("frontiers_left"))}
    rows: list[dict[str, Any]] = []
    path = 0.0
    for i, r in enumerate(rounds, start=1):
        taken = [views[j] for j in r["views"] if j >= 0]
        if taken:
            path = max(path, max(float(v["path_length"]) for v in taken))
        rows.append({**head, "view": str(i), "coverage": _fmt(float(r["coverage"])),
                     "path_length": _fmt(path), "step_length": _fmt(float(r["time"])),
                     "makespan": _fmt(float(r["makespan"])),
                     "overlap": _fmt(float(sum(r["robot_coverage"])) - float(r["coverage"])),
                     "new_cells": str(sum(int(v.get("new_cells") or 0) for v in taken)),
                     "fallback": _fmt(any(bool(v["fallback"]) for v in taken)),
                     "plan_time_s": _fmt(float(r.get("plan_time_s") or 0.0))})
    return rows


def _decision_columns(d: Mapping[str, Any]) -> dict[str, str]:
    """Whether the decision is the noiseless argmin, the random controls' probability of it
    at three budgets, and a device step's faithful re-run."""
    check = (d.get("engine_info") or {}).get("faithful_check") or {}
    argmin = d.get("decision_is_argmin")
    same = check.get("same_majority")
    controls = d.get("controls") or {}
    return {"decision_is_argmin": _fmt(None if argmin is None else bool(argmin)),
            "device_same_majority": _fmt(None if same is None else bool(same)),
            "device_tvd": _fmt(_float(check.get("tvd"))),
            **{f"control_p_{b}": _fmt(_float((controls.get(b) or {}).get("p_hit")))
               for b in ("samples", "evaluations", "time")}}


def _float(v: Any) -> float | None:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def write_results_csv(path: str | Path, tasks: Sequence[TaskSpec],
                      records: Mapping[str, Mapping[str, Any]]) -> int:
    """Write ``results.csv`` (atomically); returns the number of rows."""
    return write_rows_csv(path, results_rows(tasks, records))


def write_rows_csv(path: str | Path, rows: Sequence[Mapping[str, Any]]) -> int:
    """Write rows of :func:`results_rows` as ``results.csv`` (atomically); the row count."""
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, restval="", extrasaction="ignore")
    w.writeheader()
    w.writerows(rows)
    write_text_atomic(path, buf.getvalue())
    return len(rows)


def sample_episodes(suite: SuiteConfig, tasks: Sequence[TaskSpec],
                    records: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """The episodes the sample panels draw (E6, Fig. 5), without diagnostics, by run id.

    For every ``"samples"`` experiment, scene and arm: the finished run of the lowest seed
    index. These few episodes are stored with ``results.parquet`` so that the figures can be
    drawn without ``runs/``.
    """
    out: dict[str, dict[str, Any]] = {}
    for exp in suite.selected():
        if exp.kind != "samples":
            continue
        for scene in exp.scenes:
            for arm in exp.arms:
                ok = [t for t in tasks if (exp.id, arm.label) in t.memberships
                      and t.scene == scene and (records.get(t.id) or {}).get("status") == "ok"]
                if not ok:
                    continue
                t = min(ok, key=lambda t: t.seed_index)
                ep = dict(records[t.id]["episode"])
                ep["views"] = [{k: v for k, v in view.items() if k != "diagnostics"}
                               for view in ep["views"]]
                out[t.id] = ep
    return out
