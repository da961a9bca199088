"""The ``aer`` engine on a diagonal cost: sampled bitstrings (or Aer's exact outcome
probabilities) looked up in ``J``; no Pauli term is estimated, so the ``2^n``-term Walsh
expansion of ``J`` never reaches Aer.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines.base import check_shots, check_thetas
from hqcnbv.quantum.engines.costs import (
    DiagonalBookkeeping,
    objective_of_outcomes,
    objective_of_probabilities,
)
from hqcnbv.quantum.objectives import Objective

__all__ = ["DiagonalAerProblem", "outcome_indices"]


def outcome_indices(bitarray: Any) -> NDArray[np.int64]:
    """Outcome indices ``(..., shots)`` of a Qiskit ``BitArray`` (qubit ``i`` = bit ``i``)."""
    raw = np.asarray(bitarray.array, dtype=np.int64)  # (..., shots, n_bytes), big-endian
    out = np.zeros(raw.shape[:-1], dtype=np.int64)
    for j in range(raw.shape[-1]):
        out = (out << 8) | raw[..., j]
    return out


class DiagonalAerProblem(DiagonalBookkeeping):
    """An ansatz and a diagonal cost bound to Aer (Notes).

    Parameters
    ----------
    base : AerProblem
        The engine's Pauli-path problem on the same ansatz, whose backend options, measured
        circuit, ``probabilities`` and ``sample`` are shared.
    cost : DiagonalCost
    objective : Objective

    Notes
    -----
    What ``AerEngine.prepare(ansatz, cost)`` returns for a
    :class:`~hqcnbv.quantum.diagonal.DiagonalCost` (or for CVaR on a Z-only operator):

    - ``shots = N``: ``SamplerV2`` runs the measured ansatz for ``N`` shots per parameter set
      (one PUB holding the whole batch; gate and readout noise included) and the objective is that
      of the empirical distribution (the mean of ``J`` over the shots, or its CVaR);
    - ``shots = None``: Aer's exact outcome probabilities (``save_probabilities``; gate noise
      included, readout noise not, as in :meth:`AerProblem.probabilities`) weighted by ``J``, one
      simulator run per batch (the circuit transpiled once, the batch bound by Aer); with
      ``precision > 0`` a Gaussian ``N(0, precision^2)`` drawn from the engine's generator is
      added to each value (as Aer's Estimator does).
    """

    def __init__(self, base: Any, cost: DiagonalCost, objective: Objective) -> None:
        super().__init__(cost, objective)
        self._base = base
        self.ansatz: Ansatz = base.ansatz
        self.options = base.options
        self._probability_circuit: Any = None  # transpiled on first use

    def with_cost(self, cost: DiagonalCost, *,
                  objective: Objective | None = None) -> DiagonalAerProblem:
        """The same bound circuits with a new cost (counts start at 0)."""
        if not isinstance(cost, DiagonalCost) or cost.n_qubits != self.ansatz.n_qubits:
            raise ConfigError(f"need a DiagonalCost on {self.ansatz.n_qubits} qubits",
                              field="cost")
        new = DiagonalAerProblem(self._base, cost, objective or self.objective)
        new._probability_circuit = self._probability_circuit
        return new

    def probabilities_batch(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """Outcome probabilities ``(B, P) -> (B, 2^n)`` in one simulator run (not counted):
        one transpiled circuit, the batch as Aer parameter bindings."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        if self._probability_circuit is None:
            from qiskit import transpile

            qc = self.ansatz.circuit.copy()
            qc.save_probabilities()
            self._probability_circuit = transpile(qc, self._base._simulator)
        binds = [{p: a[:, i].tolist() for i, p in enumerate(self.ansatz.parameters)}]
        seed = self._base._seed()
        kw = {} if seed is None else {"seed_simulator": seed}
        res = self._base._simulator.run([self._probability_circuit], parameter_binds=binds,
                                        **kw).result()
        return np.array([np.asarray(res.data(i)["probabilities"], dtype=np.float64)
                         for i in range(a.shape[0])]).reshape(a.shape[0], self.cost.size)

    def probabilities(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`AerProblem.probabilities` (gate noise included, readout not)."""
        return self._base.probabilities(theta)  # type: ignore[no-any-return]

    def sample(self, theta: NDArray[np.float64], shots: int,
               rng: np.random.Generator) -> dict[str, int]:
        """:meth:`AerProblem.sample`: ``shots`` outcomes from ``SamplerV2``."""
        return self._base.sample(theta, shots, rng)  # type: ignore[no-any-return]

    def outcomes(self, thetas: NDArray[np.float64], shots: int) -> NDArray[np.int64]:
        """Sampled outcome indices ``(B, shots)`` of a batch, one ``SamplerV2`` PUB."""
        from qiskit_aer.primitives import SamplerV2

        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        check_shots(shots)
        sampler = SamplerV2(seed=self._base._seed(),
                            options={"backend_options": dict(self._base._backend_options)})
        res = sampler.run([(self._base._meas_circuit, a)], shots=shots).result()
        return outcome_indices(res[0].data.meas).reshape(a.shape[0], shots)

    def energies(self, thetas: NDArray[np.float64], *,
                 alpha: float | None = None) -> NDArray[np.float64]:
        """The objective of a batch ``(B, P) -> (B,)``; counts ``B`` evaluations
        (``alpha`` as in the statevector engine)."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        al = self.resolve_alpha(alpha)
        shots = self.options.shots
        if shots is not None:
            out = objective_of_outcomes(self.outcomes(a, shots), self.cost, al)
        else:
            out = objective_of_probabilities(self.probabilities_batch(a), self.cost, al)
            if self.options.precision > 0:
                out = out + self._base._rng.normal(0.0, self.options.precision, out.shape)
        self.n_evaluations += a.shape[0]
        return out

    __call__ = energies
