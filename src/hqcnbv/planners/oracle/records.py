"""Result records of the oracle bound: one per coverage level, one per scene."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

__all__ = ["GROUND_TRUTH_NOTE", "LevelBound", "OracleBound"]

GROUND_TRUTH_NOTE = ("oracle bound: reads the ground truth (scene.occupancy); a lower bound on "
                     "the views any planner needs on this lattice of viewpoints, ignoring "
                     "connectivity and path length; the start view is included as view 1")

Viewpoint = tuple[float, float, float]


@dataclass(frozen=True, kw_only=True)
class LevelBound:
    """The bound at one coverage level. View counts include the start view.

    Attributes
    ----------
    level : float
        Coverage level (observed free / all free cells).
    need_cells : int
        Free cells that must be observed, ``ceil(level * n_free)``.
    best_views : int or None
        Size of the best cover found (``None``: the level is out of reach of the candidates).
    lower_bound : int or None
        Proven lower bound, the start view included: the largest of HiGHS's MIP dual bound, the
        Lagrangian bound and the counting bound, each rounded up.
    optimal : bool
        ``best_views == lower_bound``.
    greedy_views : int or None
        Size of the greedy cover (an upper bound).
    viewpoints : tuple of (x, y, theta)
        The best cover, the start pose first [units, units, rad].
    covered_cells : int
        Free cells the best cover observes.
    status : str
        ``optimal``, ``limit`` (time or node limit hit), ``infeasible``, ``trivial`` (the start
        view suffices), ``skipped`` (MILP not solved) or ``error``.
    source : str
        Where ``best_views`` comes from: ``milp``, ``greedy``, ``start`` or ``none``.
    solver_message : str
        HiGHS's message.
    solve_time_s : float
        Wall time of the MILP [s].
    nodes : int or None
        Branch-and-bound nodes HiGHS explored.
    lower_bound_source : str
        Which bound gave ``lower_bound``: ``milp`` (HiGHS's dual bound, or its optimum),
        ``lagrangian`` (:func:`lagrangian_bound`) or ``counting`` (:func:`counting_bound`).
    lower_bounds : Mapping
        Every lower bound computed, each including the start view.
    """

    level: float
    need_cells: int
    best_views: int | None
    lower_bound: int | None
    optimal: bool
    greedy_views: int | None
    viewpoints: tuple[Viewpoint, ...]
    covered_cells: int
    status: str
    source: str
    solver_message: str = ""
    solve_time_s: float = 0.0
    nodes: int | None = None
    lower_bound_source: str = "milp"
    lower_bounds: Mapping[str, int] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The record as JSON-ready types."""
        return {"level": self.level, "need_cells": self.need_cells,
                "best_views": self.best_views, "lower_bound": self.lower_bound,
                "optimal": self.optimal, "greedy_views": self.greedy_views,
                "viewpoints": [list(v) for v in self.viewpoints],
                "covered_cells": self.covered_cells, "status": self.status,
                "source": self.source, "solver_message": self.solver_message,
                "solve_time_s": self.solve_time_s, "nodes": self.nodes,
                "lower_bound_source": self.lower_bound_source,
                "lower_bounds": dict(self.lower_bounds)}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> LevelBound:
        """The record from :meth:`to_dict`'s output (or its JSON)."""
        kw = dict(d)
        kw["viewpoints"] = tuple((float(v[0]), float(v[1]), float(v[2]))
                                 for v in kw.get("viewpoints", ()))
        kw["lower_bounds"] = dict(kw.get("lower_bounds", {}))
        return cls(**kw)


@dataclass(frozen=True, kw_only=True)
class OracleBound:
    """The oracle bound of a scene (computed from the ground truth).

    Attributes
    ----------
    scene, scene_hash : str
        Scene name and geometry hash.
    levels : tuple of LevelBound
        One result per coverage level.
    settings : Mapping
        The options without the levels (:meth:`OracleOptions.settings`): ``spacing`` [units],
        ``headings``, ``camera``, ``clearance`` [units], ``time_limit`` [s, HiGHS's limit per
        level], ``node_limit``, ``prune``, ``merge``, ``lagrange_iterations``, ``exact``.
    stats : Mapping
        ``n_free``, ``start_cells``, ``positions``, ``candidates``, ``candidates_nonempty``
        (seeing a cell the start view does not), ``candidates_after_pruning`` (after dominance
        pruning), ``cells_residual``, ``elements`` (after merging), ``build_time_s``,
        ``reduce_time_s``.
    uses_ground_truth : bool
        Always ``True``: this bound reads ``scene.occupancy``.
    note : str
        What the bound means.
    """

    scene: str
    scene_hash: str
    levels: tuple[LevelBound, ...]
    settings: Mapping[str, Any] = field(default_factory=dict)
    stats: Mapping[str, Any] = field(default_factory=dict)
    uses_ground_truth: bool = True
    note: str = GROUND_TRUTH_NOTE

    def level(self, level: float) -> LevelBound:
        """The result at ``level``; ``KeyError`` if it was not computed."""
        for lb in self.levels:
            if abs(lb.level - level) < 1e-12:
                return lb
        raise KeyError(level)

    def to_dict(self) -> dict[str, Any]:
        """The record as JSON-ready types."""
        return {"scene": self.scene, "scene_hash": self.scene_hash,
                "uses_ground_truth": self.uses_ground_truth, "note": self.note,
                "settings": dict(self.settings), "stats": dict(self.stats),
                "levels": [lb.to_dict() for lb in self.levels]}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> OracleBound:
        """The record from :meth:`to_dict`'s output (or its JSON)."""
        return cls(scene=d["scene"], scene_hash=d["scene_hash"],
                   levels=tuple(LevelBound.from_dict(x) for x in d["levels"]),
                   settings=dict(d.get("settings", {})), stats=dict(d.get("stats", {})),
                   uses_ground_truth=bool(d.get("uses_ground_truth", True)),
                   note=str(d.get("note", GROUND_TRUTH_NOTE)))
