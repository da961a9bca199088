"""One planning step of the ``lookahead`` formulation.

Per step: the objective formulation's candidates (:meth:`ObjectiveStep.candidates`, the best
``2**position_bits`` positions at ``2**heading_bits`` headings, tabu and visibility cache
included) -> the views' cell matrix and the paths between the positions -> the pair cost
(:mod:`.pair`) -> the solver (the register circuit, or a control, on ``J(x1, x2)``) -> ``x1``
as a :class:`Proposal` (``x2`` is not executed: the next step plans again).

Notes
-----
The objective formulation's rules across steps hold here too, by the same code
(:meth:`ObjectiveStep.begin`): the tabu viewpoints, and the *shadow* (unknown cells the
executed view was predicted to see and missed stop counting from that direction, see
:mod:`hqcnbv.planners.hqc.objective.step`), both in the candidates' gains and in the views'
cell matrix, so that ``E(x1)`` and ``E(x2 | x1)`` count the same cells as the candidates'
gains. The decision is recorded against the exact argmin of the pair cost
(``decision_is_argmin``: no pair code has a lower ``J``; ties count as the argmin), and
``first_is_argmin`` whether the executed first view is that of a pair argmin.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from hqcnbv.planners.base import Observation, Proposal
from hqcnbv.planners.hqc.lookahead.pair import (
    PairCost,
    build_pair_cost,
    pair_distances,
    view_matrix,
)
from hqcnbv.planners.hqc.objective.candidates import CandidateSet
from hqcnbv.planners.hqc.objective.step import (
    TIMING_KEYS,
    ObjectiveStep,
    VariationalSolver,
    solve_diagnostics,
)
from hqcnbv.planners.hqc.objective.visibility import unshadowed
from hqcnbv.world.grid import OCCUPIED, UNKNOWN

if TYPE_CHECKING:
    from hqcnbv.planners.hqc.options import HQCOptions

__all__ = ["LookaheadStep"]


class LookaheadStep(ObjectiveStep):
    """The lookahead formulation's planning step (state as :class:`ObjectiveStep`)."""

    def __init__(self, options: HQCOptions, circuit: VariationalSolver | None = None):
        super().__init__(options, circuit)
        self.last_pair: PairCost | None = None

    def reset(self) -> None:
        super().reset()
        self.last_pair = None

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
        shadow = self.shadow()
        cells = [unshadowed(*self.cache.visible(m, p.x, p.y, ctx.camera, ctx.resolution,
                                                blocking=blocking, unknown=unknown),
                            p.x, p.y, ctx.resolution, shadow)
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
        t0 = time.perf_counter()
        self.begin(obs)
        cands = self.candidates(obs)
        t1 = time.perf_counter()
        la = self.options.lookahead
        diag: dict[str, Any] = {**self.header(cands), "horizon": la.horizon,
                                "entanglers": la.entanglers}
        if not cands.positions:
            return self.done(obs, diag, t1 - t0)
        t2 = time.perf_counter()
        cost = self.last_pair = self.pair_cost(obs, cands)
        t3 = time.perf_counter()
        sol, t_opt, t_read = self._solve(cost, rng)  # type: ignore[arg-type]
        code, best = sol.code, cost.argmin()
        t4 = time.perf_counter()
        c1, _ = cost.split(code)
        target, via, kind, length = self.target(
            obs, cands, int(cost.position[c1]) if cost.used(c1) else None,
            int(cost.heading[c1]))
        t5 = time.perf_counter()
        rank = cost.rank(code)
        diag.update(
            decision={**cost.terms(code), "kind": kind, "path_length": length},
            argmin=cost.terms(best), rank=rank, decision_is_argmin=rank == 0,
            first_is_argmin=bool(cost.matrix[c1].min() <= cost.j[best]),
            J=float(cost.j[code]), J_argmin=float(cost.j[best]),
            p_argmin=float(sol.p_argmin), n_qubits=cost.n_qubits,
            gain_scale=cost.gain_scale, path_scale=cost.path_scale, **solve_diagnostics(sol),
            cache={"hits": self.cache.hits, "updates": self.cache.updates,
                   "misses": self.cache.misses},
            timings=dict(zip(TIMING_KEYS, (t1 - t0, t5 - t4 + t2 - t1, t3 - t2, t_opt, t_read),
                             strict=True)),
        )
        return Proposal(target, via=via, diagnostics=diag)
