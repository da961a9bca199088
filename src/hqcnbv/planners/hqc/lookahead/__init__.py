"""The ``lookahead`` formulation of the ``hqc`` planner: two views chosen jointly on two
registers, the pair cost coupling them, only the first executed (beyond the paper, opt-in; its
step is :class:`~hqcnbv.planners.hqc.lookahead.step.LookaheadStep`)."""

from __future__ import annotations

from hqcnbv.planners.hqc.lookahead.options import HORIZONS, MAX_QUBITS, LookaheadOptions
from hqcnbv.planners.hqc.lookahead.pair import (
    PairCost,
    build_pair_cost,
    conditional_gains,
    pair_distances,
    view_matrix,
)

__all__ = ["LookaheadOptions", "HORIZONS", "MAX_QUBITS", "PairCost", "build_pair_cost",
           "conditional_gains", "pair_distances", "view_matrix"]
