"""One planning step of the ``lookahead`` formulation.

Per step: the objective formulation's candidates (:meth:`ObjectiveStep.candidates`, the best
``2**position_bits`` positions at ``2**heading_bits`` headings, tabu and visibility cache
included) -> the views' cell matrix and the paths between the positions -> the pair cost
(:mod:`.pair`) -> the solver (the register circuit, or a control, on ``J(x1, x2)``) -> ``x1``
as a :class:`Proposal` (``x2`` is not executed: the next step plans again).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from hqcnbv.motion.model import polyline_length
from hqcnbv.planners.base import Observation, Proposal
from hqcnbv.planners.hqc.lookahead.pair import (
    PairCost,
    build_pair_cost,
    pair_distances,
    view_matrix,
)
from hqcnbv.planners.hqc.objective.candidates import CandidateSet, plan_path
from hqcnbv.planners.hqc.objective.step import TIMING_KEYS, ObjectiveStep, VariationalSolver
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

if TYPE_CHECKING:
    from hqcnbv.planners.hqc.options import HQCOptions

__all__ = ["LookaheadStep"]


class LookaheadStep(ObjectiveStep):
    """The lookahead formulation's planning step (state as :class:`ObjectiveStep`)."""

    def __init__(self, options: HQCOptions, circuit: VariationalSolver | None = None):
        super().__init__(options, circuit)

    @property
    def position_bits(self) -> int:
        return self.options.lookahead.position_bits

    @property
    def heading_bits(self) -> int:
        return self.options.lookahead.heading_bits

    def pair_cost(self, obs: Observation, cands: CandidateSet) -> PairCost:
        """``J(x1, x2)`` on every pair code of these candidates."""
        m = np.asarray(obs.map)
        ctx = obs.context
        blocking, unknown = m == OCCUPIED, m == UNKNOWN
        cells = [self.cache.visible(m, p.x, p.y, ctx.camera, ctx.resolution,
                                    blocking=blocking, unknown=unknown)
                 for p in cands.positions]
        views = view_matrix(cells, cands.positions, cands.headings, ctx.camera, ctx.resolution,
                            n_positions=1 << self.position_bits)
        between = pair_distances(m, cands.positions, ctx.motion)
        return build_pair_cost(cands.positions, views, between, self.weights(obs),
                               gamma=self.options.lookahead.gamma,
                               position_bits=self.position_bits,
                               heading_bits=self.heading_bits, camera=ctx.camera,
                               resolution=ctx.resolution)

    def plan(self, obs: Observation, rng: np.random.Generator) -> Proposal:
        """Propose ``x1`` of the decided pair."""
        m = np.asarray(obs.map)
        self._update_tabu(m)
        t0 = time.perf_counter()
        cands = self.candidates(obs)
        t1 = time.perf_counter()
        la = self.options.lookahead
        diag: dict[str, Any] = {
            "formulation": "lookahead", "solver": self.options.objective.solver,
            "horizon": la.horizon, "entanglers": la.entanglers,
            "n_found": dict(cands.n_found), "n_scored": cands.n_scored,
            "n_frontiers": cands.n_frontiers, "n_tabu": len(self._tabu),
            "n_positions": len(cands.positions),
        }
        if not cands.positions:
            diag["reason"] = "no candidate has a positive gain"
            diag["timings"] = {"features_time_s": t1 - t0}
            return Proposal(obs.pose, done=True, diagnostics=diag)
        t2 = time.perf_counter()
        cost = self.pair_cost(obs, cands)
        t3 = time.perf_counter()
        sol, t_opt, t_read = self._solve(cost, rng)  # type: ignore[arg-type]
        code, best = sol.code, cost.argmin()
        t4 = time.perf_counter()
        c1, _ = cost.split(code)
        h = int(cost.heading[c1])
        heading = float(cands.headings[h])
        via: tuple[tuple[float, float], ...] = ()
        if not cost.used(c1):  # an unused code: turn in place (the loop records the view)
            target, kind, length = Pose(obs.pose.x, obs.pose.y, heading), "unused", 0.0
        else:
            p = cands.positions[int(cost.position[c1])]
            path = plan_path(m, p, cands.field, obs.context.motion)
            target, via, kind = Pose(p.x, p.y, heading), tuple(path[1:-1]), p.kind
            length = polyline_length(path) if len(path) > 1 else 0.0
            self._last = (p.cell[0], p.cell[1], h)
        t5 = time.perf_counter()
        rank = cost.rank(code)
        diag.update(
            decision={**cost.terms(code), "kind": kind, "path_length": length},
            argmin=cost.terms(best), rank=rank, decision_is_argmin=rank == 0,
            J=float(cost.j[code]), J_argmin=float(cost.j[best]),
            p_argmin=float(sol.p_argmin), n_qubits=cost.n_qubits,
            gain_scale=cost.gain_scale, path_scale=cost.path_scale, solve=sol.diagnostics,
            cache={"hits": self.cache.hits, "misses": self.cache.misses},
            timings=dict(zip(TIMING_KEYS, (t1 - t0, t5 - t4 + t2 - t1, t3 - t2, t_opt, t_read),
                             strict=True)),
        )
        return Proposal(target, via=via, diagnostics=diag)
