"""The ``frontier`` planner: frontier-based exploration after Yamauchi (1997) and explore_lite."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_positive
from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.frontier_clusters import Approach, find_frontiers, frontier_approaches
from hqcnbv.planners.gain import even_headings, heading_gains
from hqcnbv.planners.paths import reachable_distances, shortest_path
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.grid import UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["FrontierPlanner", "FrontierOptions", "unknown_heading"]

_DISTANCES = ("path", "euclidean")
_HEADINGS = ("gain", "unknown")
_SIZES = ("cells", "length")


@dataclass(frozen=True)
class FrontierOptions(OptionsMixin):
    """Options of the ``frontier`` planner (defaults: explore_lite's launch file).

    Parameters
    ----------
    potential_scale : float
        Weight of the distance to a frontier [1].
    gain_scale : float
        Weight of a frontier's size [1].
    size : str
        ``"cells"`` (explore_lite's ``Frontier::size``) or ``"length"`` (``size *
        resolution`` [units]): the size term of the cost.
    min_frontier_size : float
        Smallest frontier length kept [units].
    distance : str
        ``"path"`` (shortest path through known free space, Yamauchi) or ``"euclidean"``
        (explore_lite's straight-line ``min_distance``).
    heading : str
        ``"gain"`` or ``"unknown"``: how to face the unknown side at the goal.
    n_headings : int
        Headings tried by ``heading="gain"``.
    snap_distance : float, optional
        Largest distance from a frontier cell to its goal [units]; ``None``: the motion
        radius plus two cells.
    progress_views : int
        Views without progress towards the same goal before it is blacklisted
        (explore_lite's ``progress_timeout``, 30 s, counted in views).
    blacklist_tolerance : int
        Half-width of the blacklist box around a blacklisted centroid [cells] (explore_lite:
        5).
    same_goal_tolerance : float
        Two centroids closer than this are the same goal [units] (explore_lite: 0.01 m).

    Notes
    -----
    Units: explore_lite computes ``potential_scale * min_distance * res - gain_scale * size *
    res`` with ``min_distance`` already in metres and ``size`` a number of cells; the common
    factor ``res`` does not change the ranking, so its cost ranks frontiers by ``potential_scale
    * d [m] - gain_scale * size [cells]``, which is what ``size="cells"`` (default) reproduces on
    the grid. The balance therefore depends on the grid: on a typical 0.05 m costmap a metre of
    frontier is 20 cells, on the default 0.25-unit grid 4 cells. ``size="length"`` uses a
    resolution-independent length instead (then ``potential_scale = 3 * 0.05 = 0.15`` gives the
    metric balance of explore_lite on a 0.05 m costmap). explore_lite's ``orientation_scale`` is
    read but never used in its cost, so it is not an option here. ``min_frontier_size`` 0.75 m
    (explore_lite's launch default, compared with ``size * res``) is 0.75 units here, taking one
    unit as one metre (3 cells at 0.25 units/cell).
    """

    potential_scale: float = 3.0
    gain_scale: float = 1.0
    size: str = "cells"
    min_frontier_size: float = 0.75
    distance: str = "path"
    heading: str = "gain"
    n_headings: int = 16
    snap_distance: float | None = None
    progress_views: int = 1
    blacklist_tolerance: int = 5
    same_goal_tolerance: float = 0.01

    def __post_init__(self) -> None:
        check_positive(self.potential_scale, "potential_scale", allow_zero=True)
        check_positive(self.gain_scale, "gain_scale", allow_zero=True)
        check_positive(self.min_frontier_size, "min_frontier_size", allow_zero=True)
        check_positive(self.same_goal_tolerance, "same_goal_tolerance", allow_zero=True)
        check_count(self.n_headings, "n_headings", minimum=1)
        check_count(self.progress_views, "progress_views", minimum=1, limit="max_views")
        check_count(self.blacklist_tolerance, "blacklist_tolerance", minimum=0)
        if self.snap_distance is not None:
            check_positive(self.snap_distance, "snap_distance", allow_zero=True)
        check_choice(self.distance, "distance", _DISTANCES)
        check_choice(self.size, "size", _SIZES)
        check_choice(self.heading, "heading", _HEADINGS)


def unknown_heading(m: NDArray[np.int8], x: float, y: float, camera: Camera,
                    resolution: float) -> float | None:
    """Heading [rad] from ``(x, y)`` to the centroid of the unknown cells within camera range.

    ``None`` if there is no unknown cell in range or the centroid is at ``(x, y)``.
    """
    r = camera.range
    n_rows, n_cols = m.shape
    c0 = max(0, int(math.floor((x - r) / resolution)))
    c1 = min(n_cols, int(math.floor((x + r) / resolution)) + 1)
    r0 = max(0, int(math.floor((y - r) / resolution)))
    r1 = min(n_rows, int(math.floor((y + r) / resolution)) + 1)
    rows, cols = np.nonzero(m[r0:r1, c0:c1] == UNKNOWN)
    if rows.size == 0:
        return None
    dx = (cols + c0 + 0.5) * resolution - x
    dy = (rows + r0 + 0.5) * resolution - y
    near = dx * dx + dy * dy <= r * r
    if not near.any():
        return None
    mx, my = float(dx[near].mean()), float(dy[near].mean())
    if math.hypot(mx, my) < 1e-12:
        return None
    return math.atan2(my, mx)


class FrontierPlanner:
    """Frontier exploration: go to the cheapest reachable frontier, blacklist hopeless ones.

    Notes
    -----
    Every view:

    1. Frontiers of the robot's map
       (:func:`hqcnbv.planners.frontier_clusters.find_frontiers`), kept if at least
       ``min_frontier_size`` long [units].
    2. Shortest-path distances from the robot through known free space under the loop's
       clearance rule (:func:`hqcnbv.planners.paths.reachable_distances`).
    3. Each frontier's goal: of its cells, the one nearest its centroid that has a reachable
       traversable cell within ``snap_distance``; the goal is that traversable cell (frontier
       cells themselves border unknown space, so they are usually too close to it to stand on).
       Frontiers without such a goal are skipped this view (not blacklisted).
    4. Cost as explore_lite's ``frontierCost``: ``potential_scale * d - gain_scale * s`` with
       ``d`` the path distance to the goal [units] (``distance="euclidean"``: explore_lite's
       ``min_distance``, the straight-line distance from the robot to the frontier's nearest
       cell) and ``s`` the frontier's size in cells (``size="length"``: its length
       ``size * resolution`` [units]).
    5. The cheapest frontier not on the blacklist is the target. Blacklisting follows
       explore_lite with views in place of seconds: its centroid is blacklisted (a frontier is on
       the blacklist if its centroid is within ``blacklist_tolerance`` cells, per axis, of a
       blacklisted centroid) when it was the target for ``progress_views`` consecutive views
       without progress (same goal: centroid within ``same_goal_tolerance``; progress: the
       distance to it decreased), or when the robot did not reach the goal last sent (the
       analogue of move_base aborting). After blacklisting the choice is made again.
    6. The robot moves along the smoothed shortest path (``Proposal.via``) and at the goal faces
       the unknown side: ``heading="gain"`` picks the heading, of ``n_headings``, with the
       largest visible-unknown gain at the goal (the limited-FOV stand-in for the 360-degree
       sensing of the originals); ``heading="unknown"`` faces the centroid of the unknown cells
       within camera range of the goal.

    The planner finishes (``done``) when no reachable frontier is left off the blacklist; the
    diagnostics say why.
    """

    name = "frontier"
    Options = FrontierOptions

    def __init__(self, options: FrontierOptions | None = None):
        self.options = options or FrontierOptions()
        self._context: PlanningContext | None = None
        self._blacklist: list[tuple[float, float]] = []
        self._prev_goal: tuple[float, float] | None = None
        self._prev_distance = 0.0
        self._no_progress = 0
        self._sent: tuple[float, float] | None = None
        self._sent_centroid: tuple[float, float] | None = None

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self._context = context
        self._blacklist = []
        self._prev_goal = None
        self._prev_distance = 0.0
        self._no_progress = 0
        self._sent = None
        self._sent_centroid = None

    @property
    def blacklist(self) -> tuple[tuple[float, float], ...]:
        """Blacklisted frontier centroids ``(x, y)`` [units]."""
        return tuple(self._blacklist)

    def _on_blacklist(self, c: tuple[float, float], resolution: float) -> bool:
        tol = self.options.blacklist_tolerance * resolution
        return any(abs(c[0] - b[0]) < tol and abs(c[1] - b[1]) < tol for b in self._blacklist)

    def plan(self, obs: Observation) -> Proposal:
        o, ctx = self.options, obs.context
        m, res, motion = obs.map, ctx.resolution, ctx.motion
        here = (obs.pose.x, obs.pose.y)
        diag: dict[str, object] = {}
        # the goal sent last time was not reached (the loop's fallback): blacklist it
        if self._sent is not None and self._sent_centroid is not None:
            if math.hypot(here[0] - self._sent[0], here[1] - self._sent[1]) > 1e-6:
                self._blacklist.append(self._sent_centroid)
                diag["blacklisted_unreached"] = list(self._sent_centroid)
        self._sent = None
        self._sent_centroid = None

        field = reachable_distances(m, here, motion)
        frontiers = find_frontiers(m, res, min_size=o.min_frontier_size)
        snap = (motion.radius + 2.0 * res) if o.snap_distance is None else o.snap_distance
        approaches = frontier_approaches(frontiers, field, m, snap_distance=snap)
        scored: list[tuple[float, int, Approach, float]] = []
        for i, a in enumerate(approaches):
            if a is None:
                continue
            if o.distance == "path":
                d = a.distance
            else:
                f = a.frontier
                cx = (f.cols + 0.5) * res - here[0]
                cy = (f.rows + 0.5) * res - here[1]
                d = float(np.sqrt((cx * cx + cy * cy).min()))
            size = a.frontier.size if o.size == "cells" else a.frontier.length
            cost = o.potential_scale * d - o.gain_scale * size
            scored.append((cost, i, a, d))
        scored.sort(key=lambda t: (t[0], t[1]))
        diag.update({
            "n_frontiers": len(frontiers),
            "n_reachable_frontiers": len(scored),
            "n_reachable_cells": int(np.count_nonzero(field.reachable)),
        })
        chosen: tuple[float, Approach, float] | None = None
        newly: list[list[float]] = []
        n_skipped = 0
        for cost, _, a, d in scored:
            c = a.frontier.centroid
            if self._on_blacklist(c, res):
                n_skipped += 1
                continue
            same = (self._prev_goal is not None
                    and math.hypot(c[0] - self._prev_goal[0], c[1] - self._prev_goal[1])
                    < o.same_goal_tolerance)
            self._prev_goal = c
            if not same or self._prev_distance > d:
                self._no_progress = 0
                self._prev_distance = d
            else:
                self._no_progress += 1
            if self._no_progress >= o.progress_views:
                self._blacklist.append(c)
                newly.append(list(c))
                self._no_progress = 0
                continue
            chosen = (cost, a, d)
            break
        diag["n_blacklisted"] = len(self._blacklist)
        diag["n_skipped_blacklisted"] = n_skipped
        if newly:
            diag["blacklisted_no_progress"] = newly
        if chosen is None:
            diag["reason"] = ("no frontier left" if not frontiers else
                              "no reachable frontier left" if not scored else
                              "every reachable frontier is blacklisted")
            return Proposal(obs.pose, done=True, diagnostics=diag)
        cost, a, d = chosen
        gx, gy = a.point
        theta: float | None = None
        if o.heading == "gain":
            headings = even_headings(o.n_headings)
            gains = heading_gains(m, gx, gy, headings, ctx.camera, res)
            if gains.max() > 0:
                theta = float(headings[int(np.argmax(gains))])
        if theta is None:
            theta = unknown_heading(m, gx, gy, ctx.camera, res)
        if theta is None:
            fx, fy = a.frontier.centroid
            theta = (math.atan2(fy - gy, fx - gx) if math.hypot(fx - gx, fy - gy) > 1e-12
                     else obs.pose.theta)
        path = shortest_path(m, field, a.goal[0], a.goal[1], motion)
        self._sent = (gx, gy)
        self._sent_centroid = a.frontier.centroid
        diag.update({
            "centroid": list(a.frontier.centroid),
            "frontier_size": a.frontier.size,
            "cost": cost,
            "distance": d,
            "path_distance": a.distance,
            "goal_cell": list(a.goal),
            "snap": a.snap,
        })
        return Proposal(Pose(gx, gy, theta), via=tuple(path[1:-1]), diagnostics=diag)
