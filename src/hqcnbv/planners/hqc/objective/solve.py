"""The controls of ``min_x J(x)``: the exact argmin and the best of random shots."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.readout import lowest_index

__all__ = ["Solution", "solve_exact", "solve_random_shots"]


@dataclass(frozen=True, eq=False)
class Solution:
    """A solver's decision.

    Attributes
    ----------
    code : int
        The decided basis-state index.
    p_argmin : float
        Probability of the argmin of ``J`` in the solver's final distribution (1 for
        ``exact``, one over the used codes for ``random-shots``'s uniform draw).
    theta : ndarray, optional
        The optimal parameters (variational solvers).
    diagnostics : dict
        JSON-serialisable facts of the solve.
    """

    code: int
    p_argmin: float
    theta: NDArray[np.float64] | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)


def solve_exact(cost: DiagonalCost) -> Solution:
    """The argmin of ``J`` (ties: the lowest index)."""
    return Solution(cost.argmin, 1.0, None, {"n_evaluations": 0})


def solve_random_shots(cost: DiagonalCost, shots: int, rng: np.random.Generator, *,
                       codes: NDArray[np.intp] | None = None) -> Solution:
    """The lowest ``J`` among ``shots`` codes drawn uniformly from ``codes`` (the used codes;
    ``None``: every code), one ``rng.integers`` draw."""
    pool = np.arange(cost.size) if codes is None or len(codes) == 0 else np.asarray(codes)
    drawn = pool[rng.integers(0, pool.size, size=int(shots))]
    code = lowest_index(drawn, cost)
    return Solution(code, 1.0 / pool.size, None, {"n_evaluations": 0, "n_pool": int(pool.size),
                                                  "n_distinct": int(np.unique(drawn).size)})
