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
        ``exact``, ``2**-n`` for ``random-shots``'s uniform draw).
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


def solve_random_shots(cost: DiagonalCost, shots: int, rng: np.random.Generator) -> Solution:
    """The lowest ``J`` among ``shots`` uniformly drawn codes (one ``rng.integers`` draw)."""
    n = cost.size
    codes = rng.integers(0, n, size=int(shots))
    code = lowest_index(codes, cost)
    return Solution(code, 1.0 / n, None, {"n_evaluations": 0, "n_distinct":
                                          int(np.unique(codes).size)})
