"""What an engine is asked to minimise: a Pauli Hamiltonian or a diagonal cost, and the objective
over it (which combinations every engine's ``prepare`` accepts: :func:`resolve_cost`'s Notes).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.diagonal import DiagonalCost, diagonal_of
from hqcnbv.quantum.objectives import (
    CVaR,
    Expectation,
    Objective,
    cvar,
    cvar_of_outcomes,
    make_objective,
)

__all__ = ["Cost", "resolve_cost", "objective_of_probabilities", "objective_of_outcomes",
           "DiagonalBookkeeping"]

Cost = SparsePauliOp | DiagonalCost
"""What ``prepare`` accepts."""


def resolve_cost(ansatz: Ansatz, cost: Any, objective: Any, *, force_diagonal: bool = False
                 ) -> tuple[DiagonalCost | None, Expectation | CVaR]:
    """``(diagonal, objective)``: the diagonal cost to use (None: the Pauli path) and the
    objective instance; ConfigError on a mismatch of qubits or a non-diagonal CVaR.
    ``force_diagonal``: a Z-only operator is always converted (an engine path that has no
    Pauli form).

    Notes
    -----
    Every engine's ``prepare(ansatz, cost, *, rng=None, objective=None)`` accepts

    - a ``SparsePauliOp`` with the expectation objective (``objective=None`` or
      ``"expectation"``): the engine's Pauli path, unchanged;
    - a :class:`~hqcnbv.quantum.diagonal.DiagonalCost`, with either objective: the diagonal path
      (exact probabilities weighted by ``J``, or sampled bitstrings looked up in ``J``);
    - a Z-only ``SparsePauliOp`` with CVaR: converted to its diagonal (CVaR is defined for a
      diagonal observable only; an operator with X or Y terms is a ConfigError).
    """
    obj = make_objective(objective)
    n = getattr(ansatz, "n_qubits", None)
    if isinstance(cost, DiagonalCost):
        diag: DiagonalCost | None = cost
    elif isinstance(cost, SparsePauliOp):
        if isinstance(obj, Expectation) and not force_diagonal:
            return None, obj
        try:
            diag = DiagonalCost(diagonal_of(cost))
        except ConfigError:
            what = "CVaR" if isinstance(obj, CVaR) else "this ansatz"
            raise ConfigError(f"{what} needs a diagonal cost (the Hamiltonian has X or Y "
                              "terms)", field="objective") from None
    else:
        raise ConfigError(f"expected a SparsePauliOp or a DiagonalCost, got "
                          f"{type(cost).__name__}", field="hamiltonian")
    assert diag is not None
    if diag.n_qubits != n:
        raise ConfigError(f"cost on {diag.n_qubits} qubits, ansatz on {n}", field="hamiltonian")
    return diag, obj


def objective_of_probabilities(probabilities: NDArray[np.float64], cost: DiagonalCost,
                               alpha: float) -> NDArray[np.float64]:
    """The objective of a batch of distributions ``(B, 2^n) -> (B,)`` (alpha 1: ``<J>``)."""
    p = np.atleast_2d(probabilities)
    if alpha >= 1.0:
        return np.asarray(p @ cost.values, dtype=np.float64)
    return np.asarray(cvar(p, cost, alpha), dtype=np.float64).reshape(p.shape[0])


def objective_of_outcomes(outcomes: NDArray[np.int64], cost: DiagonalCost,
                          alpha: float) -> NDArray[np.float64]:
    """The objective estimated from sampled outcome indices ``(B, shots) -> (B,)``."""
    o = np.atleast_2d(outcomes)
    if alpha >= 1.0:
        return np.asarray(cost.values[o].mean(axis=-1), dtype=np.float64)
    return np.asarray(cvar_of_outcomes(o, cost, alpha), dtype=np.float64).reshape(o.shape[0])


class DiagonalBookkeeping:
    """What every diagonal problem shares: the cost, the objective and its alpha, the counts.

    Attributes
    ----------
    cost : DiagonalCost
    objective : Expectation or CVaR
    n_evaluations : int
        Parameter sets whose objective was evaluated (by ``energies`` or a gradient call).
    n_gradients : int
        Gradient calls (each also counts one evaluation: it returns the objective's value).
    """

    def __init__(self, cost: DiagonalCost, objective: Objective) -> None:
        self.cost = cost
        self.objective = objective
        self.n_evaluations = 0
        self.n_gradients = 0

    @property
    def alpha(self) -> float:
        """The tail fraction the next batch uses (1 for the expectation)."""
        return float(self.objective.alpha_at(self.n_evaluations))

    def resolve_alpha(self, alpha: float | None) -> float:
        """``alpha`` if given (checked), else the schedule's current value."""
        if alpha is None:
            return self.alpha
        CVaR(alpha=alpha)  # validates
        return float(alpha)
