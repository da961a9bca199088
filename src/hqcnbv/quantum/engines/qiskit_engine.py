"""The reference engine: Qiskit's own exact primitives (``StatevectorEstimator``), slow but
independent of our simulator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from qiskit.primitives import StatevectorEstimator
from qiskit.quantum_info import SparsePauliOp, Statevector

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int
from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines.base import (
    check_problem,
    check_shots,
    check_thetas,
    pauli_terms,
    resolve_rng,
    sample_counts,
)
from hqcnbv.quantum.engines.costs import (
    DiagonalBookkeeping,
    objective_of_probabilities,
    resolve_cost,
)
from hqcnbv.quantum.objectives import Objective

__all__ = ["QiskitOptions", "QiskitEngine", "QiskitProblem", "DiagonalQiskitProblem"]


@dataclass(frozen=True)
class QiskitOptions(OptionsMixin):
    """Options of the ``qiskit`` engine.

    Parameters
    ----------
    shots : int, optional
        Diagonal costs only: estimate the objective from this many outcomes per parameter
        set; None (default) is exact.
    seed : int, optional
        Seed of the shot draws (else the ``rng`` given to ``prepare``).
    """

    shots: int | None = None
    seed: int | None = None

    def __post_init__(self) -> None:
        check_shots(self.shots)
        if self.seed is not None:
            check_int(self.seed, "seed", minimum=0)


def _probabilities(ansatz: Ansatz, theta: NDArray[np.float64]) -> NDArray[np.float64]:
    sv = Statevector(ansatz.circuit.assign_parameters(theta))
    return np.asarray(sv.probabilities(), dtype=np.float64)


class _ExactReadout:
    """``probabilities`` from ``Statevector`` and ``sample`` drawn from them."""

    ansatz: Ansatz

    def probabilities(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Exact probabilities from ``Statevector`` (index ``k``: qubit ``i`` = bit ``i``)."""
        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        return _probabilities(self.ansatz, a)

    def sample(self, theta: NDArray[np.float64], shots: int,
               rng: np.random.Generator) -> dict[str, int]:
        """``sample_counts(probabilities(theta), shots, rng)``."""
        return sample_counts(self.probabilities(theta), shots, rng)


class QiskitProblem(_ExactReadout):
    """An ansatz and a Hamiltonian bound to Qiskit's exact primitives."""

    def __init__(self, ansatz: Ansatz, hamiltonian: SparsePauliOp) -> None:
        check_problem(ansatz, hamiltonian)
        pauli_terms(hamiltonian)  # Hermiticity check, as in every engine
        self.ansatz = ansatz
        self.hamiltonian = hamiltonian
        self.n_evaluations = 0
        self._estimator = StatevectorEstimator()

    def energies(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """Energies of a batch ``(B, P) -> (B,)`` from one Estimator PUB."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        res = self._estimator.run([(self.ansatz.circuit, self.hamiltonian, a)]).result()
        self.n_evaluations += a.shape[0]
        return np.asarray(res[0].data.evs, dtype=np.float64).reshape(a.shape[0])


class DiagonalQiskitProblem(_ExactReadout, DiagonalBookkeeping):
    """An ansatz and a diagonal cost on ``Statevector`` (Notes).

    Notes
    -----
    The objective is taken from ``Statevector`` probabilities weighted by ``J``; with the
    ``shots`` option, from ``shots`` outcomes per parameter set drawn from them (one multinomial
    draw from the ``seed`` option or the ``rng`` given to ``prepare``) and looked up in ``J``.
    ``shots`` applies to diagonal costs only (the Pauli path stays the exact reference).
    """

    def __init__(self, ansatz: Ansatz, cost: DiagonalCost, objective: Objective,
                 options: QiskitOptions, rng: np.random.Generator | None) -> None:
        super().__init__(cost, objective)
        self.ansatz = ansatz
        self.options = options
        self._rng = rng
        if options.shots is not None and rng is None:
            raise ConfigError("finite shots need the engine option 'seed' or an rng passed "
                              "to prepare(..., rng=...)", field="shots")

    def with_cost(self, cost: DiagonalCost, *,
                  objective: Objective | None = None) -> DiagonalQiskitProblem:
        """The same ansatz bound to a new cost (counts start at 0)."""
        if not isinstance(cost, DiagonalCost) or cost.n_qubits != self.ansatz.n_qubits:
            raise ConfigError(f"need a DiagonalCost on {self.ansatz.n_qubits} qubits",
                              field="cost")
        return DiagonalQiskitProblem(self.ansatz, cost, objective or self.objective,
                                     self.options, self._rng)

    def probabilities_batch(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """Exact probabilities ``(B, P) -> (B, 2^n)`` (not counted)."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        return np.array([_probabilities(self.ansatz, t) for t in a]).reshape(
            a.shape[0], self.cost.size)

    def energies(self, thetas: NDArray[np.float64], *,
                 alpha: float | None = None) -> NDArray[np.float64]:
        """The objective of a batch ``(B, P) -> (B,)``; counts ``B`` evaluations."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        al = self.resolve_alpha(alpha)
        p = self.probabilities_batch(a)
        if self.options.shots is not None:
            assert self._rng is not None
            p = np.clip(p, 0.0, None)
            p /= p.sum(axis=1, keepdims=True)
            p = self._rng.multinomial(self.options.shots, p) / self.options.shots
        self.n_evaluations += a.shape[0]
        return objective_of_probabilities(p, self.cost, al)

    __call__ = energies


class QiskitEngine:
    """Qiskit ``StatevectorEstimator`` / ``Statevector``: the exact reference.

    Notes
    -----
    Energies come from one ``StatevectorEstimator`` PUB holding the whole batch of parameter
    sets, probabilities from ``qiskit.quantum_info.Statevector``. ``sample`` draws from those
    exact probabilities with :func:`~hqcnbv.quantum.engines.base.sample_counts`, so it gives
    exactly the statevector engine's readout for the same generator state.
    """

    name = "qiskit"
    Options = QiskitOptions

    def __init__(self, options: QiskitOptions | None = None) -> None:
        self.options = options or QiskitOptions()

    def prepare(self, ansatz: Ansatz, hamiltonian: SparsePauliOp | DiagonalCost, *,
                rng: np.random.Generator | None = None, objective: Objective | str | None = None
                ) -> QiskitProblem | DiagonalQiskitProblem:
        """Bind to ``ansatz`` and a cost (``rng`` feeds the ``shots`` draws only)."""
        diag, obj = resolve_cost(ansatz, hamiltonian, objective)
        if diag is not None:
            return DiagonalQiskitProblem(ansatz, diag, obj, self.options,
                                         resolve_rng(self.options.seed, rng))
        return QiskitProblem(ansatz, hamiltonian)
