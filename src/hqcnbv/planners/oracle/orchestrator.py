"""The oracle bound of a scene: candidates, reductions, solvers and bounds, level by level
(**reads the ground truth**, ``scene.occupancy``).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from typing import Any

import numpy as np

from hqcnbv.planners.oracle.bounds import counting_bound, lagrangian_bound
from hqcnbv.planners.oracle.candidates import CandidateViews, candidate_views
from hqcnbv.planners.oracle.options import OracleOptions
from hqcnbv.planners.oracle.records import LevelBound, OracleBound, Viewpoint
from hqcnbv.planners.oracle.reduction import ReducedCover, reduce_cover
from hqcnbv.planners.oracle.solvers import MilpResult, greedy_cover, solve_cover_milp
from hqcnbv.world.scene import Scene

__all__ = ["oracle_bound"]

log = logging.getLogger(__name__)


def _options(options: OracleOptions | None, overrides: dict[str, Any]) -> OracleOptions:
    """``options`` (default: the defaults) with ``overrides`` replaced, checked."""
    if "camera" in overrides and overrides["camera"] is None:
        del overrides["camera"]  # ``camera=None`` always meant the loop's camera
    return dataclasses.replace(options or OracleOptions(), **overrides)


def _lower_bounds(red: ReducedCover, need: int, mr: MilpResult, lagrange_iterations: int,
                  greedy: list[int] | None) -> dict[str, int]:
    """Every lower bound on the views reaching ``need`` residual cells, start view included."""
    bounds = {"counting": 1 + counting_bound(red.mat, red.weights, need)}
    if lagrange_iterations > 0:
        # the greedy cover was just found: the bound aims at its size without a second run
        upper = int(red.mat.shape[0]) if greedy is None else len(greedy)
        lag = lagrangian_bound(red.mat, red.weights, need, iterations=lagrange_iterations,
                               upper=upper)
        bounds["lagrangian"] = 1 + int(math.ceil(lag - 1e-6))
    if mr.dual_bound is not None and math.isfinite(mr.dual_bound):
        bounds["milp"] = 1 + int(math.ceil(mr.dual_bound - 1e-6))
    if mr.status == "optimal" and mr.chosen is not None:
        bounds["milp"] = 1 + len(mr.chosen)
    return bounds


def _level_bound(level: float, cands: CandidateViews, red: ReducedCover, start: Viewpoint,
                 opts: OracleOptions) -> LevelBound:
    """The bound at one coverage level."""
    n_start = int(cands.start_cells.size)
    need_total = int(math.ceil(level * cands.n_free - 1e-9))
    need = need_total - n_start
    if need <= 0:
        return LevelBound(level=level, need_cells=need_total, best_views=1, lower_bound=1,
                          optimal=True, greedy_views=1, viewpoints=(start,),
                          covered_cells=n_start, status="trivial", source="start")
    coverable = int(red.weights.sum())
    if coverable < need:
        return LevelBound(level=level, need_cells=need_total, best_views=None, lower_bound=None,
                          optimal=False, greedy_views=None, viewpoints=(), covered_cells=0,
                          status="infeasible", source="none",
                          solver_message=f"candidates cover at most {n_start + coverable} cells")
    greedy = greedy_cover(red.mat, red.weights, need)
    ts = time.perf_counter()
    if opts.exact:
        mr = solve_cover_milp(red.mat, red.weights, need, time_limit=opts.time_limit,
                              node_limit=opts.node_limit)
    else:
        mr = MilpResult(chosen=None, dual_bound=None, status="skipped",
                        message="MILP skipped (exact=False)", nodes=0)
    solve_time = time.perf_counter() - ts
    best, source = mr.chosen, "milp"
    if greedy is not None and (best is None or len(greedy) < len(best)):
        best, source = greedy, "greedy"
    bounds = _lower_bounds(red, need, mr, opts.lagrange_iterations, greedy)
    lower_source = max(bounds, key=lambda name: (bounds[name], name == "milp"))
    lower = bounds[lower_source]
    best_views = None if best is None else 1 + len(best)
    covered = n_start
    viewpoints: tuple[Viewpoint, ...] = ()
    if best is not None:
        covered += int(red.weights[np.unique(red.mat[best].indices)].sum())
        chosen = [cands.poses[int(red.kept[j])] for j in best]
        viewpoints = (start, *((p.x, p.y, p.theta) for p in chosen))
    return LevelBound(level=level, need_cells=need_total, best_views=best_views,
                      lower_bound=lower, optimal=best_views is not None and best_views <= lower,
                      greedy_views=None if greedy is None else 1 + len(greedy),
                      viewpoints=viewpoints, covered_cells=covered, status=mr.status,
                      source=source, solver_message=mr.message, solve_time_s=solve_time,
                      nodes=mr.nodes, lower_bound_source=lower_source, lower_bounds=bounds)


def oracle_bound(scene: Scene, *, options: OracleOptions | None = None,
                 **overrides: Any) -> OracleBound:
    """The fewest views reaching each coverage level (reads the ground truth).

    The result is a lower bound on the number of views any planner needs *on this
    discretisation* (lattice positions and headings; connectivity and path length ignored). A
    planner free to use any pose could in principle need fewer. When HiGHS stops at its time or
    node limit, the best cover found and the proven lower bound are both reported, and which
    bound it is.

    Parameters
    ----------
    scene : Scene
        The scene; its ground truth ``scene.occupancy`` is read.
    options : OracleOptions, optional
        How to compute the bound (default: ``OracleOptions()``).
    **overrides
        Fields of :class:`OracleOptions` to replace in ``options``: ``levels``, ``spacing``
        [units], ``headings``, ``camera`` (``None``: the loop's camera), ``clearance`` [units],
        ``time_limit`` [s], ``node_limit``, ``prune``, ``merge``, ``lagrange_iterations``,
        ``exact``.

    Returns
    -------
    OracleBound
        Per level: best cover size, proven lower bound, optimality, greedy size, viewpoints.

    Raises
    ------
    ConfigError
        If an option is out of range.

    Notes
    -----
    The start view is free: the loop always observes at the start pose, so its cells count as
    covered and it counts as one view. Each level needs ``ceil(level * n_free)`` observed free
    cells; the rest of the start view's is a partial set cover over the candidates
    (:mod:`hqcnbv.planners.oracle.candidates`), reduced exactly
    (:mod:`~hqcnbv.planners.oracle.reduction`), solved greedily and, with ``exact``, as a MILP
    (:mod:`~hqcnbv.planners.oracle.solvers`), and bounded from below
    (:mod:`~hqcnbv.planners.oracle.bounds`).
    """
    opts = _options(options, overrides)
    t0 = time.perf_counter()
    cands = candidate_views(scene, spacing=opts.spacing, headings=opts.headings,
                            camera=opts.camera, clearance=opts.clearance)
    t1 = time.perf_counter()
    red = reduce_cover(cands.cover, cands.start_cells, prune=opts.prune, merge=opts.merge)
    t2 = time.perf_counter()
    start = (float(scene.start.x), float(scene.start.y), float(scene.start.theta))
    levels = []
    for level in opts.levels:
        lb = _level_bound(level, cands, red, start, opts)
        log.info("oracle %s level %.3f: best %s, lower bound %s, greedy %s (%s)", scene.name,
                 level, lb.best_views, lb.lower_bound, lb.greedy_views, lb.status)
        levels.append(lb)
    stats = {"n_free": cands.n_free, "start_cells": int(cands.start_cells.size),
             "positions": cands.n_positions, "candidates": len(cands.poses),
             "candidates_nonempty": red.n_nonempty,
             "candidates_after_pruning": int(red.kept.size),
             "cells_residual": int(red.weights.sum()), "elements": int(red.mat.shape[1]),
             "build_time_s": t1 - t0, "reduce_time_s": t2 - t1}
    return OracleBound(scene=scene.name, scene_hash=scene.geometry_hash, levels=tuple(levels),
                       settings=opts.settings(), stats=stats)
