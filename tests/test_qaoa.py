"""The QAOA ansatz against Qiskit's Statevector, on every engine; its adjoint gradients."""

from __future__ import annotations

import numpy as np
import pytest
from qiskit.quantum_info import SparsePauliOp, Statevector

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.objectives import CVaR, cvar
from hqcnbv.quantum.optimizers.gradient import parameter_shift_gradient
from hqcnbv.quantum.qaoa import build_qaoa, qaoa_initial_parameters


def manual_qaoa(phases: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The QAOA state by dense linear algebra (independent of both implementations)."""
    n = phases.size.bit_length() - 1
    psi = np.full(phases.size, 1 / np.sqrt(phases.size), dtype=complex)
    x = np.array([[0, 1], [1, 0]])
    for g, b in zip(theta[0::2], theta[1::2], strict=True):
        psi = np.exp(-1j * g * phases) * psi
        rx = np.cos(b) * np.eye(2) - 1j * np.sin(b) * x  # exp(-i b X)
        full = np.array([[1.0]])
        for _ in range(n):
            full = np.kron(rx, full)
        psi = full @ psi
    return psi


@pytest.mark.parametrize("normalise", [True, False])
def test_qaoa_statevector_against_qiskit(normalise: bool) -> None:
    rng = np.random.default_rng(0)
    cost = DiagonalCost(rng.normal(size=16))
    ansatz = build_qaoa(cost, 3, normalise=normalise)
    assert ansatz.n_params == 6 and ansatz.n_qubits == 4
    th = rng.normal(size=(3, 6))
    pr = make_engine("statevector").prepare(ansatz, cost)
    states = pr.states(th)
    for t, psi in zip(th, states, strict=True):
        ref = Statevector(ansatz.circuit.assign_parameters(t))
        assert abs(abs(np.vdot(ref.data, psi)) - 1.0) < 1e-10  # equal up to a global phase
        assert np.abs(ref.probabilities() - np.abs(psi) ** 2).max() < 1e-10
        assert np.abs(np.abs(manual_qaoa(ansatz.phases, t)) - np.abs(psi)).max() < 1e-10
    probs = np.abs(states) ** 2
    assert np.abs(pr.energies(th) - probs @ cost.values).max() < 1e-10
    cv = make_engine("statevector").prepare(ansatz, cost, objective=CVaR(alpha=0.2))
    assert np.abs(cv.energies(th) - cvar(probs, cost, 0.2)).max() < 1e-10
    # a Z-only operator is taken as its diagonal
    op = make_engine("statevector").prepare(ansatz, cost.pauli_op())
    assert np.abs(op.energies(th) - probs @ cost.values).max() < 1e-10


@pytest.mark.parametrize("engine", ["qiskit", "aer"])
def test_qaoa_on_circuit_engines(engine: str) -> None:
    rng = np.random.default_rng(1)
    cost = DiagonalCost(rng.normal(size=8))
    ansatz = build_qaoa(cost, 2)
    th = rng.normal(size=(2, 4))
    sv = make_engine("statevector").prepare(ansatz, cost)
    pr = make_engine(engine).prepare(ansatz, cost)
    assert np.abs(pr.energies(th) - sv.energies(th)).max() < 1e-10
    assert np.abs(pr.probabilities(th[0]) - sv.probabilities(th[0])).max() < 1e-10


def test_qaoa_adjoint_gradient() -> None:
    rng = np.random.default_rng(2)
    cost = DiagonalCost(rng.normal(size=32))
    ansatz = build_qaoa(cost, 3)
    th = rng.normal(size=6)
    for obj in (None, CVaR(alpha=0.3)):
        pr = make_engine("statevector").prepare(ansatz, cost, objective=obj)
        value, grad = pr.value_and_gradient(th)
        assert value == pytest.approx(float(pr.energies(th[None])[0]), abs=1e-12)
        eps = 1e-6
        eye = np.eye(6)
        fd = (pr.energies(th + eps * eye) - pr.energies(th - eps * eye)) / (2 * eps)
        np.testing.assert_allclose(grad, fd, atol=1e-6)
    # shared angles: the parameter-shift rule does not hold for QAOA (documented)
    pr = make_engine("statevector").prepare(ansatz, cost)
    assert np.abs(parameter_shift_gradient(pr.energies, th)[1] - pr.gradient(th)).max() > 1e-3


def test_qaoa_options_and_start() -> None:
    cost = DiagonalCost(np.arange(8.0))
    with pytest.raises(ConfigError):
        build_qaoa(cost, 0)
    a = build_qaoa(cost, 4)
    x0 = qaoa_initial_parameters(a, delta=1.0)
    assert x0.tolist() == pytest.approx([0.2, 0.8, 0.4, 0.6, 0.6, 0.4, 0.8, 0.2])
    assert a.phases.std() == pytest.approx(1.0) and abs(a.phases.mean()) < 1e-12
    assert a.with_cost(DiagonalCost(np.ones(8))).phases.tolist() == [0.0] * 8
    with pytest.raises(ConfigError):  # QAOA needs a diagonal cost
        make_engine("statevector").prepare(a, SparsePauliOp("XII"))
