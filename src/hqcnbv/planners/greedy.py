"""The ``greedy`` planner: the classical next-best view on the robot's map."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_positive
from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.frontier_clusters import find_frontiers, frontier_approaches
from hqcnbv.planners.gain import even_headings, heading_gains
from hqcnbv.planners.geometry import cell_index
from hqcnbv.planners.paths import DistanceField, reachable_distances, shortest_path
from hqcnbv.planners.tabu import ViewTabu
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["GreedyPlanner", "GreedyOptions", "GreedyViews"]

_UTILITIES = ("difference", "exponential")


@dataclass(frozen=True)
class GreedyOptions(OptionsMixin):
    """Options of the ``greedy`` planner.

    Parameters
    ----------
    n_candidates : int
        Random reachable positions sampled per view (besides the frontier goals and the
        current position).
    n_headings : int
        Headings tried at every position, evenly spaced from 0.
    frontier_candidates : bool
        Also try the reachable goal of every frontier.
    distance_weight : float
        ``lambda``: [units^2 of gain per unit of path] for ``difference``, [1/units] for
        ``exponential``.
    utility : str
        ``"difference"`` or ``"exponential"`` (see :class:`GreedyPlanner`).
    max_distance : float, optional
        Ignore positions further than this along the path [units]; ``None``: no limit.
    min_frontier_size : float
        Frontiers shorter than this [units] give no candidate (as the ``frontier`` planner).
    snap_distance : float, optional
        Largest distance from a frontier cell to its goal [units]; ``None``: the motion
        radius plus two cells.
    tabu : bool
        Never propose again a viewpoint (cell of the position, heading) whose view left the
        map unchanged. The gain model is optimistic (unknown cells do not occlude), so a
        viewpoint can keep a positive predicted gain that no view realises; without this the
        planner would propose it forever.
    """

    n_candidates: int = 48
    n_headings: int = 16
    frontier_candidates: bool = True
    distance_weight: float = 0.5
    utility: str = "difference"
    max_distance: float | None = None
    min_frontier_size: float = 0.75
    snap_distance: float | None = None
    tabu: bool = True

    def __post_init__(self) -> None:
        check_count(self.n_candidates, "n_candidates", minimum=0)
        check_count(self.n_headings, "n_headings", minimum=1)
        check_positive(self.distance_weight, "distance_weight", allow_zero=True)
        check_positive(self.min_frontier_size, "min_frontier_size", allow_zero=True)
        if self.max_distance is not None:
            check_positive(self.max_distance, "max_distance")
        if self.snap_distance is not None:
            check_positive(self.snap_distance, "snap_distance", allow_zero=True)
        check_choice(self.utility, "utility", _UTILITIES)


_Candidate = tuple[float, float, float, "tuple[int, int] | None", str]
"""A candidate position: ``(x [units], y [units], path distance [units], goal cell or None
for "stay", kind)``."""


@dataclass
class GreedyViews:
    """The candidate viewpoints of one greedy view (:meth:`GreedyPlanner.candidates`).

    Attributes
    ----------
    obs : Observation
    distances : DistanceField
        Shortest-path distances from the robot through known free space.
    positions : list of tuple
        ``(x [units], y [units], path distance [units], goal cell or None, kind)``.
    headings : ndarray of float
        The headings tried at every position [rad].
    blocking, unknown : ndarray of bool
        ``map == OCCUPIED`` and ``map == UNKNOWN``.
    n_frontier, n_reachable : int
        Frontier positions among ``positions``; reachable cells.
    gains : dict of int to ndarray
        Per scored position, the gain of every heading [cells].
    """

    obs: Observation
    distances: DistanceField
    positions: list[_Candidate]
    headings: NDArray[np.float64]
    blocking: NDArray[np.bool_]
    unknown: NDArray[np.bool_]
    n_frontier: int
    n_reachable: int
    gains: dict[int, NDArray[np.int64]] = field(default_factory=dict)


class GreedyPlanner:
    """Classical next-best view: the best sampled viewpoint by gain against path distance.

    Notes
    -----
    Every view, candidate viewpoints are sampled in reachable known free space: ``n_candidates``
    random reachable traversable cells (drawn with the planner's generator), the reachable goal
    of every frontier (as the ``frontier`` planner computes it) and the current position, each
    with ``n_headings`` evenly spaced headings. Each candidate is scored by its gain (the number
    of unknown cells its camera would see, :func:`hqcnbv.planners.gain.view_gain`, counted as an
    area ``cells * resolution**2`` [units^2]) against the shortest-path distance ``d`` [units]
    through known free space:

    - ``utility="difference"`` (default): ``gain - distance_weight * d``;
    - ``utility="exponential"``: ``gain * exp(-distance_weight * d)`` (Gonzalez-Banos and
      Latombe 2002; the form RH-NBV uses).

    The robot goes to the best candidate along the smoothed shortest path. The planner finishes
    (``done``) when no candidate has a positive gain. A viewpoint whose view left the map
    unchanged is never proposed again (option ``tabu``; see :class:`GreedyOptions`).

    The gains of all headings at one position come from one visibility computation
    (:func:`hqcnbv.planners.gain.heading_gains`, equal to
    :func:`~hqcnbv.planners.gain.view_gain` for each heading).
    """

    name = "greedy"
    Options = GreedyOptions

    def __init__(self, options: GreedyOptions | None = None):
        self.options = options or GreedyOptions()
        self._rng = np.random.default_rng(0)
        self._context: PlanningContext | None = None
        self._tabu = ViewTabu(enabled=self.options.tabu)

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self._context = context
        self._rng = np.random.default_rng(rng)
        self._tabu.clear()

    @property
    def tabu(self) -> frozenset[tuple[int, int, int]]:
        """Viewpoints never proposed again: ``(row, col, heading index)``."""
        return self._tabu.listed()

    def plan(self, obs: Observation) -> Proposal:
        views = self.candidates(obs)
        self.score(views)
        return self.propose(views, self.best(views))

    def candidates(self, obs: Observation) -> GreedyViews:
        """Step 1: this view's candidate positions (draws the random ones from the
        planner's generator) and their shortest-path distances."""
        o, ctx = self.options, obs.context
        m, res, motion = obs.map, ctx.resolution, ctx.motion
        here = (obs.pose.x, obs.pose.y)
        self._tabu.update(m)
        dist = reachable_distances(m, here, motion)
        reach = dist.reachable
        if o.max_distance is not None:
            reach = reach & (dist.distance <= o.max_distance + 1e-9)
        n_cols = m.shape[1]
        flat = np.flatnonzero(reach.ravel())
        cands: list[_Candidate] = [(here[0], here[1], 0.0, None, "current")]
        n_frontier = 0
        if o.frontier_candidates:
            snap = (motion.radius + 2.0 * res) if o.snap_distance is None else o.snap_distance
            frontiers = find_frontiers(m, res, min_size=o.min_frontier_size)
            for a in frontier_approaches(frontiers, dist, m, snap_distance=snap):
                if a is None or not reach[a.goal]:
                    continue
                cands.append((a.point[0], a.point[1], a.distance, a.goal, "frontier"))
                n_frontier += 1
        n_random = min(o.n_candidates, int(flat.size))
        if n_random:
            pick = self._rng.choice(flat.size, size=n_random, replace=False)
            for f in np.sort(flat[pick]):
                r, c = divmod(int(f), n_cols)
                cx, cy = dist.centre(r, c)
                cands.append((cx, cy, float(dist.distance[r, c]), (r, c), "random"))
        return GreedyViews(obs, dist, cands, even_headings(o.n_headings),
                           m == OCCUPIED, m == UNKNOWN, n_frontier, int(flat.size))

    def score(self, views: GreedyViews, *, unknown: NDArray[np.bool_] | None = None,
              positions: Sequence[int] | None = None) -> None:
        """Step 2: the gains of every heading at ``positions`` (default all) of ``views``,
        counting the cells of ``unknown`` (default the map's unknown cells); tabu
        viewpoints gain nothing."""
        ctx, m = views.obs.context, views.obs.map
        res = ctx.resolution
        mask = views.unknown if unknown is None else unknown
        for i in range(len(views.positions)) if positions is None else positions:
            x, y = views.positions[i][0], views.positions[i][1]
            gains = heading_gains(m, x, y, views.headings, ctx.camera, res,
                                  blocking=views.blocking, unknown=mask)
            if self._tabu:
                r, c = cell_index(x, y, res, m.shape)
                for k in range(gains.size):
                    if (r, c, k) in self._tabu:
                        gains[k] = 0
            views.gains[i] = gains

    def best(self, views: GreedyViews) -> tuple[float, int, int, int] | None:
        """Step 3: ``(utility, position, heading index, gain)`` of the best scored viewpoint
        with a positive gain, or ``None``."""
        o, res = self.options, views.obs.context.resolution
        best: tuple[float, int, int, int] | None = None
        for i, (_, _, d, _, _) in enumerate(views.positions):
            gains = views.gains[i]
            area = gains.astype(np.float64) * res * res
            if o.utility == "difference":
                util = area - o.distance_weight * d
            else:
                util = area * math.exp(-o.distance_weight * d)
            util = np.where(gains > 0, util, -np.inf)
            k = int(np.argmax(util))
            if gains[k] > 0 and (best is None or util[k] > best[0]):
                best = (float(util[k]), i, k, int(gains[k]))
        return best

    def propose(self, views: GreedyViews, best: tuple[float, int, int, int] | None
                ) -> Proposal:
        """Step 4: the proposal of ``best`` (listed as proposed for the tabu rule), with
        its path; ``done`` when ``best`` is ``None``."""
        obs, m = views.obs, views.obs.map
        res, motion = obs.context.resolution, obs.context.motion
        diag: dict[str, object] = {
            "n_candidates": sum(g.size for g in views.gains.values()),
            "n_tabu": len(self._tabu),
            "n_positions": len(views.positions),
            "n_frontier_positions": views.n_frontier,
            "n_reachable_cells": views.n_reachable,
        }
        if best is None:
            diag["reason"] = "no candidate has positive gain"
            return Proposal(obs.pose, done=True, diagnostics=diag)
        best_util, i, k, gain = best
        x, y, d, goal, kind = views.positions[i]
        theta = float(views.headings[k])
        self._tabu.proposed((*cell_index(x, y, res, m.shape), k))
        via: tuple[tuple[float, float], ...] = ()
        if goal is not None:
            path = shortest_path(m, views.distances, goal[0], goal[1], motion)
            via = tuple(path[1:-1])
        diag.update({"gain": gain, "utility": best_util, "path_distance": d, "kind": kind})
        return Proposal(Pose(x, y, theta), via=via, diagnostics=diag)
