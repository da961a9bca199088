"""The QAOA ansatz for a diagonal cost (Farhi, Goldstone and Gutmann, arXiv:1411.4028), the
standard alternative to a hardware-efficient ansatz for ``H_J = sum_x J(x)|x><x|``; the
circuit and how each engine runs it are in :class:`QAOAAnsatz`'s Notes.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.circuit import ParameterVector, QuantumCircuit
from qiskit.circuit.library import PauliEvolutionGate

from hqcnbv.foundation.validation import check_int, check_real
from hqcnbv.quantum.ansatz import Block
from hqcnbv.quantum.diagonal import DiagonalCost, walsh_pauli_op

__all__ = ["QAOAAnsatz", "build_qaoa", "qaoa_initial_parameters"]


@dataclass(frozen=True, eq=False)
class QAOAAnsatz:
    r"""A built QAOA ansatz (duck-compatible with :class:`~hqcnbv.quantum.ansatz.Ansatz` for
    the engines: ``n_qubits``, ``n_params``, ``circuit``, ``parameters``, ``blocks``).

    Attributes
    ----------
    cost : DiagonalCost
        The cost whose Hamiltonian the cost layers evolve under.
    layers : int
        ``p``.
    phases : ndarray of float, shape (2**n,)
        The cost layer's diagonal ``tilde J`` (Notes).
    blocks : tuple of Block
        ``h``, then per layer a ``cost`` block (parameter ``2(l-1)``) and an ``rx`` block of
        scale 2 (parameter ``2l - 1`` on every qubit).
    normalise : bool
    circuit : QuantumCircuit
        Built on first use (the statevector engine never needs it; its synthesis has up to
        ``2^n - 1`` Z strings per layer).
    parameters : ParameterVector
        ``theta`` of length ``2p``, the circuit's parameters in order.

    Notes
    -----
    .. math:: |\gamma, \beta\rangle = \prod_{l=1}^{p} e^{-i \beta_l \sum_q X_q}\,
              e^{-i \gamma_l \tilde H_J}\; H^{\otimes n} |0\rangle,

    with parameters ``theta = (gamma_1, beta_1, ..., gamma_p, beta_p)`` (``P = 2p``). The cost
    layer uses ``tilde H_J = (H_J - mean J) / std J`` when ``normalise`` (default), so that the
    angles mean the same for every cost scale (the mean only adds a global phase); the objective
    is still measured on ``J`` itself.

    How each engine runs it:

    - ``statevector``: the gate tape of :mod:`hqcnbv.quantum.engines._adjoint` applies the cost
      layer as one elementwise phase ``exp(-i gamma tilde J)`` on the state vector (never as
      Pauli rotations) and the mixer as ``R_x(2 beta)`` on every qubit; adjoint gradients work;
    - ``qiskit``/``aer``: :attr:`circuit`, whose cost layer is a ``PauliEvolutionGate`` of the
      exact Walsh expansion of ``tilde J`` (commuting Z strings, so the evolution is exact).

    A QAOA ansatz belongs to one cost: for a new ``J`` build a new one (:meth:`with_cost`,
    cheap).
    """

    cost: DiagonalCost
    layers: int
    phases: NDArray[np.float64]
    blocks: tuple[Block, ...]
    normalise: bool = True

    variant = "QAOA"

    @property
    def n_qubits(self) -> int:
        """``n``."""
        return self.cost.n_qubits

    @property
    def n_params(self) -> int:
        """``P = 2p``."""
        return 2 * self.layers

    @cached_property
    def parameters(self) -> ParameterVector:
        """``theta = (gamma_1, beta_1, ..., gamma_p, beta_p)``."""
        return ParameterVector("θ", 2 * self.layers)

    @cached_property
    def circuit(self) -> QuantumCircuit:
        """The parameterised circuit (no measurements)."""
        n = self.n_qubits
        theta = self.parameters
        qc = QuantumCircuit(n, name=f"QAOA-p{self.layers}")
        qc.h(range(n))
        # the identity term is a global phase: left out of the circuit
        op = walsh_pauli_op(self.phases)
        op = op[1:] if op.size > 1 else None
        for layer in range(1, self.layers + 1):
            g, b = 2 * (layer - 1), 2 * layer - 1
            if op is not None:
                qc.append(PauliEvolutionGate(op, time=theta[g]), range(n))
            for q in range(n):
                qc.rx(2 * theta[b], q)
        # Aer has no PauliEvolution instruction: its exact synthesis (a CNOT ladder and one
        # R_z per Z string; the strings commute, so there is no Trotter error)
        return qc.decompose(gates_to_decompose=["PauliEvolution"])

    def with_cost(self, cost: DiagonalCost) -> QAOAAnsatz:
        """The same depth and normalisation on another cost."""
        return build_qaoa(cost, self.layers, normalise=self.normalise)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable description (not the circuit or the cost)."""
        return {"variant": "QAOA", "layers": self.layers, "n_qubits": self.n_qubits,
                "n_params": self.n_params, "normalise": self.normalise}


def build_qaoa(cost: DiagonalCost, layers: int = 2, *, normalise: bool = True) -> QAOAAnsatz:
    """Build the QAOA ansatz of ``cost`` with ``p = layers``.

    Parameters
    ----------
    cost : DiagonalCost
    layers : int
        ``p``, at least 1.
    normalise : bool
        Evolve under ``(J - mean J) / std J`` (default) instead of ``J`` (a constant ``J``
        is left as it is).

    Returns
    -------
    QAOAAnsatz
    """
    check_int(layers, "layers", minimum=1)
    j = np.asarray(cost.values, dtype=np.float64)
    phases = j.copy()
    if normalise:
        std = float(j.std())
        phases = (j - j.mean()) / std if std > 0 else j - j.mean()
    phases.setflags(write=False)
    blocks: list[Block] = [Block("h")]
    for layer in range(1, layers + 1):
        blocks.append(Block("cost", params=(2 * (layer - 1),), layer=layer))
        blocks.append(Block("rx", params=(2 * layer - 1,) * cost.n_qubits, layer=layer,
                            scale=2.0))
    return QAOAAnsatz(cost=cost, layers=layers, phases=phases, blocks=tuple(blocks),
                      normalise=normalise)


def qaoa_initial_parameters(ansatz: QAOAAnsatz, *, delta: float = 0.6) -> NDArray[np.float64]:
    """The linear-ramp start ``gamma_l = delta l / (p+1)``, ``beta_l = delta (1 - l/(p+1))``
    (a discretised annealing path from the mixer to the cost; for the normalised cost).

    Parameters
    ----------
    ansatz : QAOAAnsatz
    delta : float
        Ramp height [rad], positive.
    """
    check_real(delta, "delta", low=0.0, low_open=True)
    p = ansatz.layers
    frac = np.arange(1, p + 1) / (p + 1)
    out = np.empty(2 * p)
    out[0::2] = delta * frac
    out[1::2] = delta * (1.0 - frac)
    return out
