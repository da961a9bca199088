"""The reference engine: Qiskit's own exact primitives (``StatevectorEstimator``).

Slow but independent of our simulator: energies come from one
``StatevectorEstimator`` PUB holding the whole batch of parameter sets, probabilities from
``qiskit.quantum_info.Statevector``. ``sample`` draws from those exact probabilities with
:func:`~hqcnbv.quantum.engines.base.sample_counts`, so it gives exactly the statevector
engine's readout for the same generator state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from qiskit.primitives import StatevectorEstimator
from qiskit.quantum_info import SparsePauliOp, Statevector

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.engines.base import (
    check_problem,
    check_thetas,
    pauli_terms,
    sample_counts,
)

__all__ = ["QiskitOptions", "QiskitEngine", "QiskitProblem"]


@dataclass(frozen=True)
class QiskitOptions(OptionsMixin):
    """Options of the ``qiskit`` engine (none: it is the exact reference)."""


class QiskitProblem:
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

    def probabilities(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Exact probabilities from ``Statevector`` (index ``k``: qubit ``i`` = bit ``i``)."""
        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        sv = Statevector(self.ansatz.circuit.assign_parameters(a))
        return np.asarray(sv.probabilities(), dtype=np.float64)

    def sample(self, theta: NDArray[np.float64], shots: int,
               rng: np.random.Generator) -> dict[str, int]:
        """``sample_counts(probabilities(theta), shots, rng)``."""
        return sample_counts(self.probabilities(theta), shots, rng)


class QiskitEngine:
    """Qiskit ``StatevectorEstimator`` / ``Statevector``: the exact reference."""

    name = "qiskit"
    Options = QiskitOptions

    def __init__(self, options: QiskitOptions | None = None) -> None:
        self.options = options or QiskitOptions()

    def prepare(self, ansatz: Ansatz, hamiltonian: SparsePauliOp, *,
                rng: np.random.Generator | None = None) -> QiskitProblem:
        """Bind to ``ansatz`` and ``hamiltonian`` (``rng`` unused: the engine is exact)."""
        return QiskitProblem(ansatz, hamiltonian)
