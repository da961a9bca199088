"""The ``lookahead`` formulation of the ``hqc`` planner: two views chosen jointly.

Two registers, one per view, each a (position, heading) code over the objective formulation's
best candidates; the diagonal pair cost ``J(x1, x2) = -E(x1) - gamma E(x2 | x1) +
lambda_m (M(x1) + M(x1 -> x2)) + lambda_s (S(x1) + S(x2))`` whose overlap term couples the
registers; the register ansatz (:mod:`hqcnbv.quantum.registers`) with or without entanglers
between them. Only ``x1`` is executed. Beyond the paper (opt-in, see docs/paper-mapping.md).

==================  ==========================================================================
module              what it holds
==================  ==========================================================================
``options``         :class:`LookaheadOptions` (horizon, register code sizes, gamma, entanglers)
``pair``            the views' cell matrix, paths between candidates, :class:`PairCost`
``step``            one planning step (:class:`LookaheadStep`) with its diagnostics
==================  ==========================================================================
"""

from __future__ import annotations

from hqcnbv.planners.hqc.lookahead.options import HORIZONS, MAX_QUBITS, LookaheadOptions
from hqcnbv.planners.hqc.lookahead.pair import (
    PairCost,
    build_pair_cost,
    conditional_gains,
    pair_distances,
    view_matrix,
)
from hqcnbv.planners.hqc.lookahead.step import LookaheadStep

__all__ = ["LookaheadOptions", "HORIZONS", "MAX_QUBITS", "PairCost", "build_pair_cost",
           "conditional_gains", "pair_distances", "view_matrix",
           "LookaheadStep"]
