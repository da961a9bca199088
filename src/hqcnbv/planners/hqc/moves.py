"""The candidate moves of the ``hqc`` planner: where each decodable move of the decode tables
ends under the loop's motion rules (:func:`reachable_point`), and its best view gain for the
map-ranked decoding and the ``"candidates"`` features (:func:`candidate_moves`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.hqc.decode_tables import DIRECTION_ANGLES, DecodeTables
from hqcnbv.planners.hqc.views import best_view
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["Candidate", "reachable_point", "candidate_moves"]

Candidate = tuple[float, float, float, float]
"""A candidate move: ``(x [units], y [units], best view gain [weighted cells], its heading
[rad])``."""


def reachable_point(m: NDArray[np.int8], pose: Pose, goal: tuple[float, float],
                    motion: Any, *, margin: float = 0.0) -> tuple[float, float]:
    """Where a straight move from ``pose`` towards ``goal`` ends under the loop's motion rules
    (:meth:`MotionModel.execute`: the furthest valid point, or staying if that is less than
    the stay threshold), backed off by ``margin`` [units] along the move when it was cut
    short, so that the robot does not stop flush against unexplored space."""
    ex = motion.execute(m, pose, Pose(goal[0], goal[1], pose.theta))
    end = (ex.pose.x, ex.pose.y)
    if not ex.fallback or margin <= 0.0:
        return end
    moved = math.hypot(end[0] - pose.x, end[1] - pose.y)
    keep = max(moved - margin, 0.0)
    if keep < motion.stay_threshold:
        return (pose.x, pose.y)
    f = keep / moved
    return (pose.x + f * (end[0] - pose.x), pose.y + f * (end[1] - pose.y))


def candidate_moves(m: NDArray[np.int8], pose: Pose, context: PlanningContext, *,
                    layout: QubitLayout, tables: DecodeTables, margin: float,
                    weights: NDArray[np.float64],
                    here: tuple[NDArray[np.intp], NDArray[np.intp]] | None = None,
                    ) -> tuple[Candidate, ...]:
    """Every decodable move, ordered by (direction, adjustment value, distance value): the
    position the robot would reach and the best weighted view gain over the table headings
    there (:func:`hqcnbv.planners.hqc.views.best_view`), with that heading.

    Parameters
    ----------
    m : ndarray of int8
        The robot's map ``M``.
    pose : Pose
        The robot's pose.
    context : PlanningContext
        Resolution, camera and motion rules.
    layout, tables
        The qubit layout and the decode tables (steps, offsets, headings).
    margin : float
        Back-off [units] of a move that the motion rules cut short.
    weights : ndarray of float
        Per-cell weights of the unknown cells' gains.
    here : (rows, cols), optional
        The visible unknown cells of the 360-degree view from the pose itself, when traced.

    Notes
    -----
    Positions reached by several moves are evaluated once. The reach of each bearing is
    exact (:meth:`MotionModel.ray_reach`: a prefix of a valid move is valid, so the longest
    valid move towards the longest step answers every step on that bearing).
    :func:`reachable_point` uses the fallback's bisection instead, which stops up to
    ``resolution / 8`` short of the boundary; a cut-short candidate therefore lies up to that
    much further along its bearing than :func:`reachable_point` would put it, and a step that
    ends within that distance of the boundary counts as valid here.
    """
    res = context.resolution
    motion = context.motion
    blocking, unknown = m == OCCUPIED, m == UNKNOWN
    headings = tables.heading_table(layout)
    steps = [float(v) for v in tables.step_table(layout)]
    angles = [base + off for base in DIRECTION_ANGLES for off in tables.offset_table(layout)]
    reaches = motion.ray_reach(m, (pose.x, pose.y), angles, max(steps)).tolist()
    stay, x0, y0 = motion.stay_threshold, pose.x, pose.y
    cache: dict[tuple[float, float], tuple[float, float]] = {}
    out: list[Candidate] = []
    for ang, reach in zip(angles, reaches, strict=True):
        ux, uy = math.cos(ang), math.sin(ang)
        # cut short: back off by the margin, or stay when too little is left
        short = reach - margin if margin > 0.0 else reach
        if reach < stay or short < stay:
            short = 0.0
        for step in steps:
            dist = step if step <= reach + 1e-12 else short
            px, py = x0 + dist * ux, y0 + dist * uy
            key = (round(px, 9), round(py, 9))
            hit = cache.get(key)
            if hit is None:
                seen = here if here is not None and px == x0 and py == y0 else None
                hit = cache[key] = best_view(m, Pose(px, py, pose.theta), context.camera, res,
                                             headings, weights, blocking=blocking,
                                             unknown=unknown, seen=seen)
            out.append((float(px), float(py), hit[0], hit[1]))
    return tuple(out)
