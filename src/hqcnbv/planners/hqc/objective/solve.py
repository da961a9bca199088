"""Solvers of ``min_x J(x)``: the controls and the readout of a circuit's shots.

- :func:`solve_exact`: the argmin of ``J`` by enumeration (ties: the lowest index), a
  classical planner on the same candidates;
- :func:`solve_random_shots`: ``shots`` uniformly random codes from the planner's generator,
  the lowest ``J`` among them kept (what sampling alone finds without a circuit);
- :func:`read_out`: a circuit's decision from its shots: the paper's majority vote, the
  lowest-``J`` code among the shots, or the signs of ``<Z_i>``.

The variational solver itself (ansatz or QAOA on the planner's engine and optimizer) is
:mod:`hqcnbv.planners.hqc.objective.vqe`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.planners.hqc.objective.cost import CostTable
from hqcnbv.quantum.readout import majority_vote, sign_readout

__all__ = ["READOUTS", "Solution", "solve_exact", "solve_random_shots", "read_out",
           "lowest_in"]

READOUTS: tuple[str, ...] = ("majority", "lowest", "sign")
"""Readouts of the objective formulation (``lowest``: the lowest-``J`` code among the shots)."""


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


def solve_exact(cost: CostTable) -> Solution:
    """The argmin of ``J`` (ties: the lowest index)."""
    return Solution(cost.argmin(), 1.0, None, {"n_evaluations": 0})


def lowest_in(codes: NDArray[np.intp], cost: CostTable) -> int:
    """The code of lowest ``J`` among ``codes`` (ties: the lowest index)."""
    c = np.unique(np.asarray(codes, dtype=np.intp))
    return int(c[int(np.argmin(cost.j[c]))])


def solve_random_shots(cost: CostTable, shots: int, rng: np.random.Generator) -> Solution:
    """The lowest ``J`` among ``shots`` uniformly drawn codes (one ``rng.integers`` draw)."""
    n = cost.j.size
    codes = rng.integers(0, n, size=int(shots))
    code = lowest_in(codes, cost)
    return Solution(code, 1.0 / n, None, {"n_evaluations": 0, "n_distinct":
                                          int(np.unique(codes).size)})


def read_out(counts: Mapping[str, int], cost: CostTable, readout: str) -> tuple[int, int]:
    """The decided code from shot counts, and how many shots gave it.

    Parameters
    ----------
    counts : mapping
        Qiskit bitstring -> count.
    cost : CostTable
    readout : {"majority", "lowest", "sign"}
    """
    if not counts:
        raise ConfigError("no shots to read out", field="counts")
    if readout == "majority":
        bs, count = majority_vote(counts)
        return int(bs, 2), int(count)
    if readout == "lowest":
        codes = np.array([int(b, 2) for b in counts], dtype=np.intp)
        code = lowest_in(codes, cost)
        return code, int(counts[cost.bitstring(code)])
    if readout == "sign":
        bs = sign_readout(counts, cost.n_qubits)
        return int(bs, 2), int(counts.get(bs, 0))
    raise ConfigError(f"must be one of {', '.join(map(repr, READOUTS))}, got {readout!r}",
                      field="readout")
