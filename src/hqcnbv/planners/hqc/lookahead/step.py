"""The ``lookahead`` formulation's planning step: the objective formulation's skeleton on
the pair cost of two registers."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import Point
from hqcnbv.planners.base import Observation
from hqcnbv.planners.hqc.circuit import Circuit
from hqcnbv.planners.hqc.lookahead.pair import (
    PairCost,
    build_pair_cost,
    pair_distances,
    view_matrix,
)
from hqcnbv.planners.hqc.objective.candidates import CandidateSet
from hqcnbv.planners.hqc.objective.solve import Solution
from hqcnbv.planners.hqc.objective.step import ObjectiveStep
from hqcnbv.planners.hqc.objective.visibility import unshadowed
from hqcnbv.planners.hqc.options import HQCOptions, record_of
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["LookaheadStep"]


class LookaheadStep(ObjectiveStep):
    """The lookahead formulation's planning step (state as :class:`ObjectiveStep`).

    Notes
    -----
    Per step: the objective formulation's candidates (tabu and visibility cache included) ->
    a register's codes (``codes="ranked"``: the best views by the one-view ``J``, at the
    objective formulation's candidate and heading counts; ``"grid"``: the best
    ``2**position_bits`` positions at ``2**heading_bits`` headings) -> the views' cell matrix
    and the paths between the codes' positions -> the pair cost (:mod:`.pair`) -> the solver
    on ``J(x1, x2)`` -> ``x1`` as a :class:`Proposal` (``x2`` is not executed: the next step
    plans again). The tabu and the *shadow* rules hold by the same code
    (:meth:`ObjectiveStep.begin`), in the candidates' gains and in the views' cell matrix, so
    ``E(x1)`` and ``E(x2 | x1)`` count the same cells as the gains. ``decision_is_argmin``:
    no pair code has a lower ``J`` (ties count); ``first_is_argmin``: the executed first view
    is that of a pair argmin.
    """

    name = "lookahead"

    def __init__(self, options: HQCOptions, circuit: Circuit | None = None):
        self.lookahead = record_of(options.lookahead, "lookahead")
        super().__init__(options, circuit)
        self.source: NDArray[np.intp] = np.zeros(0, dtype=np.intp)

    @property
    def ranked(self) -> bool:
        return self.lookahead.codes == "ranked"

    @property
    def position_bits(self) -> int:
        """Bits of the candidate positions (the objective formulation's when ranked)."""
        return super().position_bits if self.ranked else self.lookahead.position_bits

    @property
    def heading_bits(self) -> int:
        """Bits of the candidate headings (the objective formulation's when ranked)."""
        return super().heading_bits if self.ranked else self.lookahead.heading_bits

    def pair_cost(self, obs: Observation, cands: CandidateSet) -> PairCost:
        """``J(x1, x2)`` on every pair code of these candidates (``source`` maps its
        positions back to the candidates')."""
        la = self.lookahead
        ctx = obs.context
        if self.ranked:  # the best views by the one-view J, code 0 the best
            table = self.one_view_cost(obs, cands)
            order = np.argsort(table.j, kind="stable")[:1 << la.register_bits]
            order = order[table.used[order]]
            source, local = np.unique(table.position[order], return_inverse=True)
            size = 1 << la.register_bits
            pos = np.full(size, source.size, dtype=np.intp)
            head = np.zeros(size, dtype=np.intp)
            pos[:order.size], head[:order.size] = local, table.heading[order]
            codes: tuple[NDArray[np.intp], NDArray[np.intp]] | None = (pos, head)
            positions = tuple(cands.positions[int(i)] for i in source)
            rows = source.size + 1
        else:
            source = np.arange(len(cands.positions), dtype=np.intp)
            codes, positions, rows = None, cands.positions, 1 << la.position_bits
        m = np.asarray(obs.map)
        blocking, unknown = m == OCCUPIED, m == UNKNOWN
        shadow = self.shadow()
        cells = [unshadowed(*self.cache.visible(m, p.x, p.y, ctx.camera, ctx.resolution,
                                                blocking=blocking, unknown=unknown),
                            p.x, p.y, ctx.resolution, shadow)
                 for p in positions]
        views = view_matrix(cells, positions, cands.headings, ctx.camera, ctx.resolution,
                            n_positions=rows)
        between = pair_distances(m, positions, ctx.motion)
        self.source = source
        return build_pair_cost(positions, views, between, self.weights(obs), gamma=la.gamma,
                               position_bits=la.position_bits, heading_bits=la.heading_bits,
                               camera=ctx.camera, resolution=ctx.resolution, codes=codes,
                               n_headings=cands.headings.size)

    def header(self, cands: CandidateSet) -> dict[str, Any]:
        la = self.lookahead
        return {**super().header(cands), "horizon": la.horizon, "entanglers": la.entanglers}

    def build_cost(self, obs: Observation, cands: CandidateSet) -> PairCost:
        return self.pair_cost(obs, cands)

    def decide(self, obs: Observation, cands: CandidateSet, cost: PairCost, sol: Solution
               ) -> tuple[Pose, tuple[Point, ...], dict[str, Any]]:
        """``x1`` of the decided pair."""
        code, best = sol.code, cost.diagonal.argmin
        c1, _ = cost.split(code)
        target, via, kind, length = self.target(
            obs, cands, int(self.source[cost.position[c1]]) if cost.used(c1) else None,
            int(cost.heading[c1]))
        rank = cost.diagonal.rank(code)
        return target, via, {
            "decision": {**cost.terms(code), "kind": kind, "path_length": length},
            "argmin": cost.terms(best), "rank": rank, "decision_is_argmin": rank == 0,
            "first_is_argmin": bool(cost.matrix[c1].min() <= cost.j[best]),
            "J": float(cost.j[code]), "J_argmin": float(cost.j[best]),
            "p_argmin": float(sol.p_argmin), "n_qubits": cost.diagonal.n_qubits}
