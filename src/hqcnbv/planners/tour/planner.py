"""The ``tour`` planner: a 2D FUEL hierarchy (Zhou et al., RA-L 2021) on the package's pieces;
the four stages of a view are in :class:`TourPlanner`'s Notes.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.frontier_clusters import find_frontiers, frontier_approaches
from hqcnbv.planners.gain import heading_gains, visible_unknown
from hqcnbv.planners.geometry import dilate8
from hqcnbv.planners.gridgraph import CellGraph, cell_graph
from hqcnbv.planners.paths import DistanceField, reachable_distances, shortest_path
from hqcnbv.planners.tabu import ViewTabu
from hqcnbv.planners.tour.atsp import solve_open_atsp, tour_cost
from hqcnbv.planners.tour.costs import FieldCache, tour_matrix
from hqcnbv.planners.tour.info import FrontierInfo
from hqcnbv.planners.tour.options import TourOptions
from hqcnbv.planners.tour.refine import Candidate, refine
from hqcnbv.planners.tour.viewpoints import Viewpoints
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["TourPlanner"]

_FALLBACK_OWNER = -1  # field-cache owner of the approach goals of step 2's last resort


@dataclass(frozen=True)
class _Targets:
    """Step 2's result: per target cluster its candidates (best first), and which rule
    found them."""

    owners: list[int]
    candidates: list[list[Candidate]]
    stage: str


class TourPlanner:
    """Global coverage tour through the frontier clusters, refined locally (FUEL in 2D).

    Notes
    -----
    Every view:

    1. *Frontier information* (:class:`~hqcnbv.planners.tour.info.FrontierInfo`): the frontier
       clusters and their viewpoint candidates, redone only where the last view changed the map;
       with ``drop_unseen``, the unknown cells the last view should have seen but did not stop
       counting in the gain first (:meth:`_note_unseen`).
    2. *Targets*: per cluster, its reachable candidates (shortest paths from the robot,
       :func:`hqcnbv.planners.paths.reachable_distances`), each at its best heading not on the
       tabu list, with a predicted gain of at least ``gain_threshold`` cells, the best
       ``n_viewpoints`` at distinct positions; clusters shorter than ``min_frontier_size`` do
       not count. If no cluster has one, the candidates of at least ``relative_threshold``
       times the best gain of any (and at least one cell) count; if still none, the reachable
       approach goal of every frontier (as the ``frontier`` planner's) at its best heading with
       a positive gain, every unknown cell counting.
    3. *Global tour*: the open asymmetric TSP from the robot through the best target of every
       cluster, with path plus turn costs (:mod:`~hqcnbv.planners.tour.costs`), the edge from the
       robot lowered by ``start_gain_weight`` per cell of its end's gain (0 by default), solved
       exactly up to ``exact_max`` clusters and by OR-Tools' guided local search beyond
       (:mod:`~hqcnbv.planners.tour.atsp`).
    4. *Local refinement* (:mod:`~hqcnbv.planners.tour.refine`): the viewpoints of the tour's
       first ``refine_depth`` clusters chosen jointly; the robot goes to the first along the
       smoothed shortest path.

    The planner is ``done`` only when step 2 finds nothing: no reachable frontier has a
    viewpoint with positive predicted gain left.
    """

    name = "tour"
    Options = TourOptions

    def __init__(self, options: TourOptions | None = None):
        self.options = options or TourOptions()
        self._context: PlanningContext | None = None
        self._info: FrontierInfo | None = None
        self._cache: FieldCache | None = None
        self._tabu = ViewTabu(enabled=self.options.tabu)
        self._tabu_cells: dict[tuple[int, int], list[int]] = {}  # the tabu list by cell
        self._viewed = False  # whether a view was taken since the last reset
        self._unseen: NDArray[np.bool_] = np.zeros((0, 0), dtype=bool)

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        # the planner draws no random numbers: every choice is a deterministic optimum
        self._context = context
        self._info = FrontierInfo(context, self.options)
        self._cache = FieldCache(context.motion)
        self._tabu.clear()
        self._viewed = False
        self._unseen = np.zeros((0, 0), dtype=bool)

    @property
    def unseen(self) -> NDArray[np.bool_]:
        """Unknown cells that no longer count in the gain (see :meth:`_note_unseen`)."""
        return self._unseen.copy()

    def _note_unseen(self, m: NDArray[np.int8], pose: Pose) -> None:
        """Mark the unknown cells that the gain model, on map ``m``, predicts visible from
        ``pose``, where the last view was just taken (option ``drop_unseen``).

        Notes
        -----
        The view at ``pose`` saw every cell of the ground truth's visible set, and ``m`` holds
        what it saw, so a cell the model still predicts visible there yet left unknown lies
        behind an occluder the map does not know: the model lets unknown cells pass rays,
        and the ray slipped through it, typically between the corners of the known face of a
        wall seen at a grazing angle, into the wall. Cells behind a wall the view did reveal
        are occluded on ``m`` and are not marked. A marked cell would be predicted visible
        again from every pose along the wall, and every view aimed at it wasted.
        """
        ctx = self._context
        if self._unseen.shape != m.shape:
            self._unseen = np.zeros(m.shape, dtype=bool)
        if not self.options.drop_unseen or ctx is None or not self._viewed:
            return
        blocking = m == OCCUPIED
        if self.options.wall_prior:
            blocking = blocking | ((m == UNKNOWN) & dilate8(blocking))
        rows, cols = visible_unknown(m, pose, ctx.camera, ctx.resolution, blocking=blocking)
        self._unseen[rows, cols] = True

    @property
    def tabu(self) -> frozenset[tuple[int, int, int]]:
        """Viewpoints never proposed again: ``(row, col, heading index)``."""
        return self._tabu.listed()

    def plan(self, obs: Observation) -> Proposal:
        if self._info is None or self._cache is None:
            self.reset(obs.context, np.random.default_rng(0))
        assert self._info is not None and self._cache is not None
        m, motion = obs.map, obs.context.motion
        t0, c0 = time.perf_counter(), time.process_time()
        self._note_unseen(m, obs.pose)
        self._viewed = True
        stats = self._info.update(m, self._unseen)
        self._cache.drop_owner({*stats.removed, _FALLBACK_OWNER})
        self._tabu.update(m)
        self._tabu_cells = {}
        for r, c, k in self._tabu.listed():
            self._tabu_cells.setdefault((r, c), []).append(k)
        t1, c1 = time.perf_counter(), time.process_time()
        graph = cell_graph(m, motion)
        field = reachable_distances(m, (obs.pose.x, obs.pose.y), motion, graph=graph)
        targets = self._targets(m, field)
        diag: dict[str, object] = {
            "n_clusters": stats.n_clusters, "n_recomputed": stats.n_recomputed,
            "n_targets": len(targets.candidates), "stage": targets.stage,
            "n_tabu": len(self._tabu), "n_unseen": int(np.count_nonzero(self._unseen)),
            "frontier_time_s": t1 - t0, "frontier_cpu_time_s": c1 - c0,
        }
        if not targets.candidates:
            diag["reason"] = "no reachable frontier has a viewpoint with positive gain"
            diag["tour_time_s"] = time.perf_counter() - t1
            diag["tour_cpu_time_s"] = time.process_time() - c1
            return Proposal(obs.pose, done=True, diagnostics=diag)
        order, tour_diag = self._tour(m, graph, field, obs.pose.theta, targets)
        t2, c2 = time.perf_counter(), time.process_time()
        chosen, refine_cost = self._refine(m, graph, field, obs.pose.theta, targets, order)
        path = shortest_path(m, field, chosen.cell[0], chosen.cell[1], motion)
        t3, c3 = time.perf_counter(), time.process_time()
        self._tabu.proposed((*chosen.cell, chosen.heading))
        res = obs.context.resolution
        x, y = (chosen.cell[1] + 0.5) * res, (chosen.cell[0] + 0.5) * res
        diag.update(tour_diag)
        diag.update({
            "refine_cost": refine_cost, "gain": chosen.gain,
            "path_distance": float(field.distance[chosen.cell]),
            "n_fields": self._cache.n_computed,
            "tour_time_s": t2 - t1, "refine_time_s": t3 - t2,
            "tour_cpu_time_s": c2 - c1, "refine_cpu_time_s": c3 - c2,
        })
        return Proposal(Pose(x, y, chosen.theta), via=tuple(path[1:-1]), diagnostics=diag)

    def _candidates(self, vps: Viewpoints, field: DistanceField, min_gain: int
                    ) -> list[Candidate]:
        """A cluster's reachable candidates with at least ``min_gain``, best first."""
        assert self._info is not None
        if vps.n == 0:
            return []
        gains = vps.gains
        if self._tabu_cells:
            gains = gains.copy()
            for i, cell in enumerate(zip(vps.rows.tolist(), vps.cols.tolist(), strict=True)):
                ks = self._tabu_cells.get(cell)
                if ks:
                    gains[i, ks] = 0
        best_k = np.argmax(gains, axis=1)
        best = gains[np.arange(vps.n), best_k]
        keep = np.flatnonzero(field.reachable[vps.rows, vps.cols] & (best >= min_gain))
        keep = keep[np.argsort(-best[keep], kind="stable")][:self.options.n_viewpoints]
        th = self._info.headings
        return [Candidate((int(vps.rows[i]), int(vps.cols[i])), int(best_k[i]),
                          float(th[best_k[i]]), int(best[i])) for i in keep]

    def _targets(self, m: NDArray[np.int8], field: DistanceField) -> _Targets:
        """Step 2 of :class:`TourPlanner`'s Notes."""
        assert self._info is not None
        o = self.options
        found = [(cid, cluster, self._candidates(vps, field, 1))
                 for cid, cluster, vps in self._info.entries()]
        found = [f for f in found if f[2]]
        if found:
            above = [(cid, [c for c in cands if c.gain >= o.gain_threshold])
                     for cid, cluster, cands in found
                     if cluster.length >= o.min_frontier_size - 1e-9]
            above = [a for a in above if a[1]]
            if above:
                return _Targets([a[0] for a in above], [a[1] for a in above], "threshold")
            top = max(cands[0].gain for _, _, cands in found)
            floor = max(1, math.ceil(o.relative_threshold * top - 1e-9))
            kept = [(cid, [c for c in cands if c.gain >= floor]) for cid, _, cands in found]
            kept = [k for k in kept if k[1]]
            return _Targets([k[0] for k in kept], [k[1] for k in kept], "positive")
        approach = self._approach_targets(m, field)
        return _Targets([_FALLBACK_OWNER] * len(approach), [[c] for c in approach], "approach")

    def _approach_targets(self, m: NDArray[np.int8], field: DistanceField) -> list[Candidate]:
        """The reachable approach goal of every frontier at its best non-tabu heading, where
        that heading's gain is positive."""
        assert self._info is not None
        ctx, o = self._context, self.options
        assert ctx is not None
        res, motion = ctx.resolution, ctx.motion
        snap = (motion.radius + 2.0 * res) if o.snap_distance is None else o.snap_distance
        # every unknown cell counts here, the unseen ones too: the planner is done only when
        # no reachable frontier has a positive gain in the plain model
        blocking, unknown = m == OCCUPIED, m == UNKNOWN
        th = self._info.headings
        out: list[Candidate] = []
        seen: set[tuple[int, int]] = set()
        frontiers = find_frontiers(m, res)
        for a in frontier_approaches(frontiers, field, m, snap_distance=snap):
            if a is None or a.goal in seen:
                continue
            seen.add(a.goal)
            g = heading_gains(m, a.point[0], a.point[1], th, ctx.camera, res,
                              blocking=blocking, unknown=unknown)
            for k in range(g.size):
                if (a.goal[0], a.goal[1], k) in self._tabu:
                    g[k] = 0
            k = int(np.argmax(g))
            if g[k] > 0:
                out.append(Candidate(a.goal, k, float(th[k]), int(g[k])))
        return out

    def _tour(self, m: NDArray[np.int8], graph: CellGraph, field: DistanceField, theta: float,
              targets: _Targets) -> tuple[list[int], dict[str, object]]:
        """Step 3: the order of the target clusters (indices into ``targets``)."""
        assert self._cache is not None
        o = self.options
        reps = [c[0] for c in targets.candidates]
        cells = [r.cell for r in reps]
        self._cache.ensure(m, cells, targets.owners, graph=graph)
        robot = [float(field.distance[c]) for c in cells]
        cost = tour_matrix(robot, theta, cells, [r.theta for r in reps], self._cache,
                           turn_weight=o.turn_weight)
        solved = cost
        if o.start_gain_weight > 0:
            # the first edge from the robot picks the next cluster; every open tour uses exactly
            # one such edge, so the constant shift keeps the costs non-negative and the optimum
            reward = o.start_gain_weight * np.asarray([r.gain for r in reps], dtype=np.float64)
            solved = cost.copy()
            solved[0, 1:] += reward.max() - reward
        sol = solve_open_atsp(solved, exact_max=o.exact_max, solution_limit=o.solution_limit)
        return [k - 1 for k in sol.order], {"tour_solver": sol.solver,
                                            "tour_cost": sol.cost if solved is cost
                                            else tour_cost(cost, sol.order)}

    def _refine(self, m: NDArray[np.int8], graph: CellGraph, field: DistanceField, theta: float,
                targets: _Targets, order: list[int]) -> tuple[Candidate, float]:
        """Step 4: the viewpoint to go to, and the refined path's cost."""
        assert self._cache is not None
        o = self.options
        depth = min(o.refine_depth, len(order))
        layers = [targets.candidates[k] for k in order[:depth]]
        closing = targets.candidates[order[depth]][0] if depth < len(order) else None
        # every edge between two layers needs the field of one end: those of all but the last
        sources = [(c.cell, targets.owners[k]) for k in order[:depth - 1]
                   for c in targets.candidates[k]]
        self._cache.ensure(m, [s[0] for s in sources], [s[1] for s in sources], graph=graph)
        cache = self._cache

        def between(a: Candidate, b: Candidate) -> float:
            d = cache.distance(a.cell, b.cell)  # kept fields: see tour_matrix's fallback
            return d if math.isfinite(d) else float(field.distance[a.cell] + field.distance[b.cell])

        choice, cost = refine(
            layers, closing, from_robot=lambda c: float(field.distance[c.cell]),
            robot_theta=theta, between=between, turn_weight=o.turn_weight,
            gain_weight=o.gain_weight)
        return layers[0][choice[0]], cost
