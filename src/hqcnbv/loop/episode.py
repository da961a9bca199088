"""The episode record: what one exploration run did, the same for every planner, written as
``episode.json`` and deterministic for a given seed apart from the timing fields
(``plan_time_s``, ``wall_time_s``).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from hqcnbv.foundation.io import jsonable, write_json_atomic
from hqcnbv.loop.teamrecord import TeamRecord, team_metrics

__all__ = ["View", "Episode", "COVERAGE_MILESTONES"]

COVERAGE_MILESTONES: tuple[float, ...] = (0.5, 0.7, 0.9, 0.95)


@dataclass(frozen=True)
class View:
    """One view of an episode (view 1 is the start observation).

    Attributes
    ----------
    x, y : float
        Viewpoint position [units].
    theta : float
        Camera heading [rad].
    coverage : float
        Coverage after this view (observed free / all free ground-truth cells).
    path_length : float
        Cumulative executed path length up to this view [units].
    step_length : float
        Executed path length from the previous view [units].
    fallback : bool
        Whether the planned motion was invalid and the classical fallback was applied.
    plan_time_s : float
        Wall time the planner took for this view [s] (0 for view 1).
    new_cells : int
        Cells first observed by this view.
    path : tuple of (x, y)
        The executed polyline from the previous viewpoint [units].
    planned : tuple of float, optional
        The viewpoint the planner proposed ``(x, y, theta)``, before validation.
    diagnostics : Mapping
        The planner's diagnostics for this step.
    """

    x: float
    y: float
    theta: float
    coverage: float
    path_length: float
    step_length: float
    fallback: bool
    plan_time_s: float
    new_cells: int = 0
    path: tuple[tuple[float, float], ...] = ()
    planned: tuple[float, float, float] | None = None
    diagnostics: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["diagnostics"] = jsonable(self.diagnostics)
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> View:
        d = dict(d)
        d["path"] = tuple(tuple(p) for p in d.get("path", ()))
        if d.get("planned") is not None:
            d["planned"] = tuple(d["planned"])
        return cls(**d)


@dataclass(frozen=True)
class Episode:
    """One exploration run.

    Attributes
    ----------
    scene : Mapping
        ``{"name": ..., "hash": ...}`` of the scene's geometry.
    planner : Mapping
        ``{"name": ..., "options": {...}}``: the planner and all of its options.
    seed : int or None
        The seed the run was given.
    coverage_target : float
        The loop's coverage target.
    max_views : int
        The loop's view budget.
    views : tuple of View
        Every view, the start observation first.
    terminated_by : str
        ``"coverage"``, ``"max_views"``, ``"stalled"``, ``"planner_done"`` (no reachable
        frontier left) or ``"gave_up"`` (the planner proposed ``done`` with one left).
    settings : Mapping
        Camera, motion and loop settings.
    package_version : str
        hqcnbv's version.
    wall_time_s : float
        Total wall time of the run [s].
    frontiers_left : int or None
        Reachable frontiers on the robot's map when the run ended
        (:func:`hqcnbv.planners.frontier_clusters.reachable_frontiers`); ``None`` if not recorded.
    team : TeamRecord, optional
        A team episode's tracks and rounds (:mod:`hqcnbv.loop.teamrecord`); ``None`` for one
        robot, whose record has no ``team`` block.
    """

    scene: Mapping[str, Any]
    planner: Mapping[str, Any]
    seed: int | None
    coverage_target: float
    max_views: int
    views: tuple[View, ...]
    terminated_by: str
    settings: Mapping[str, Any]
    package_version: str
    wall_time_s: float = 0.0
    frontiers_left: int | None = None
    team: TeamRecord | None = None

    @property
    def final_coverage(self) -> float:
        return self.views[-1].coverage if self.views else 0.0

    @property
    def total_path_length(self) -> float:
        return self.views[-1].path_length if self.views else 0.0

    @property
    def efficiency(self) -> float | None:
        """Final coverage in percent per unit of path [%/unit]; ``None`` for no movement."""
        length = self.total_path_length
        return 100.0 * self.final_coverage / length if length > 0 else None

    def views_to(self, level: float) -> int | None:
        """Number of views needed to reach coverage ``level``, ``None`` if never."""
        for i, v in enumerate(self.views):
            if v.coverage >= level - 1e-12:
                return i + 1
        return None

    def coverage_after(self, n_views: int) -> float:
        """Coverage after ``n_views`` views (the final coverage if the run stopped before)."""
        if not self.views:
            return 0.0
        return self.views[min(n_views, len(self.views)) - 1].coverage

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = jsonable({
            "scene": dict(self.scene),
            "planner": dict(self.planner),
            "seed": self.seed,
            "coverage_target": self.coverage_target,
            "max_views": self.max_views,
            "settings": dict(self.settings),
            "views": [v.to_dict() for v in self.views],
            "final_coverage": self.final_coverage,
            "total_path_length": self.total_path_length,
            "efficiency": self.efficiency,
            "views_to": {f"{m:g}": self.views_to(m) for m in COVERAGE_MILESTONES},
            "n_views": len(self.views),
            "terminated_by": self.terminated_by,
            "package_version": self.package_version,
            "wall_time_s": self.wall_time_s,
            "frontiers_left": self.frontiers_left,
        })
        if self.team is not None:
            d["team"] = jsonable({**self.team.to_dict(), "metrics": team_metrics(
                self.team, [v.step_length for v in self.views])})
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Episode:
        return cls(
            scene=d["scene"], planner=d["planner"], seed=d["seed"],
            coverage_target=d["coverage_target"], max_views=d["max_views"],
            views=tuple(View.from_dict(v) for v in d["views"]),
            terminated_by=d["terminated_by"], settings=d.get("settings", {}),
            package_version=d["package_version"], wall_time_s=d.get("wall_time_s", 0.0),
            frontiers_left=d.get("frontiers_left"),
            team=TeamRecord.from_dict(d["team"]) if d.get("team") is not None else None,
        )

    def save(self, path: str | Path) -> None:
        """Write ``episode.json`` atomically."""
        write_json_atomic(path, self.to_dict())

    @classmethod
    def load(cls, path: str | Path) -> Episode:
        return cls.from_dict(json.loads(Path(path).read_text(encoding="utf-8")))
