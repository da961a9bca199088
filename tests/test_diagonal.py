"""Diagonal costs: the Walsh–Hadamard expansion and the engines' diagonal paths against Qiskit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from qiskit.quantum_info import Operator, SparsePauliOp, Statevector

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.ansatz import build_ansatz
from hqcnbv.quantum.diagonal import (
    DiagonalCost,
    as_diagonal,
    diagonal_of,
    walsh_coefficients,
    walsh_pauli_op,
)
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.objectives import CVaR, cvar
from hqcnbv.quantum.readout import lowest_cost, read_out


@st.composite
def cost_vectors(draw: st.DrawFn, max_qubits: int = 5) -> np.ndarray:
    n = draw(st.integers(1, max_qubits))
    vals = draw(st.lists(st.floats(-100, 100, allow_nan=False), min_size=1 << n,
                         max_size=1 << n))
    return np.array(vals)


@given(cost_vectors())
def test_walsh_operator_diagonal_is_j(j: np.ndarray) -> None:
    op = walsh_pauli_op(j)
    mat = Operator(op).data
    assert np.allclose(np.diag(mat).real, j, atol=1e-9)
    assert np.allclose(mat - np.diag(np.diag(mat)), 0.0)  # only Z strings
    assert not np.asarray(op.paulis.x).any()
    assert np.allclose(diagonal_of(op), j, atol=1e-9)


@given(cost_vectors(4))
def test_walsh_energy_on_every_basis_state(j: np.ndarray) -> None:
    n = j.size.bit_length() - 1
    op = walsh_pauli_op(j)
    for k in range(j.size):
        e = Statevector.from_int(k, 1 << n).expectation_value(op).real
        assert abs(e - j[k]) < 1e-9


def test_walsh_coefficients_by_hand() -> None:
    # J(k) = 1 + 2 Z_0 - 3 Z_0 Z_1 on 2 qubits: index k has qubit 0 in bit 0
    z0 = np.array([1, -1, 1, -1])
    z0z1 = np.array([1, -1, -1, 1])
    j = 1 + 2 * z0 - 3 * z0z1
    assert np.allclose(walsh_coefficients(j), [1, 2, 0, -3])
    op = walsh_pauli_op(j)
    assert op.size == 3  # the exact zero (Z_1) is dropped
    assert sorted(op.paulis.to_labels()) == ["II", "IZ", "ZZ"]
    assert walsh_pauli_op(j + 1e-13 * np.array([0, 0, 1, 1])).size == 4  # tiny, kept
    assert walsh_pauli_op(j + 1e-13 * np.array([0, 0, 1, 1]), atol=1e-10).size == 3


def test_constant_cost_keeps_identity() -> None:
    op = walsh_pauli_op(np.zeros(8))
    assert op.size == 1 and op.paulis.to_labels() == ["III"]


def test_diagonal_of_rejects_offdiagonal_and_mixed_ops() -> None:
    op = SparsePauliOp(["ZI", "XX", "II"], [1.0, 2.0, 0.5])
    with pytest.raises(ConfigError):
        diagonal_of(op)
    assert np.allclose(diagonal_of(op, require_diagonal=False),
                       np.diag(Operator(op).data).real)
    # Y Y = -(X Z)(X Z) has no diagonal either; a phase on a Z string is folded in
    assert np.allclose(diagonal_of(SparsePauliOp(["ZZ"], [2.0]) + SparsePauliOp(["II"], [1])),
                       [3, -1, -1, 3])


def test_cost_validation_and_helpers() -> None:
    for bad in ([1.0], [1.0, 2.0, 3.0], [[1.0, 2.0]], [0.0, np.nan]):
        with pytest.raises(ConfigError):
            DiagonalCost(np.array(bad))
    c = DiagonalCost(np.array([3.0, 1.0, 1.0, 5.0]))
    assert c.n_qubits == 2 and c.argmin == 1 and c.minimum == 1.0
    assert [c.rank(k) for k in range(4)] == [2, 0, 0, 3]
    assert list(c.order) == [1, 2, 0, 3]
    assert c.values.flags.writeable is False
    assert DiagonalCost.from_dict(c.to_dict()).values.tolist() == c.values.tolist()
    with pytest.raises(ConfigError):
        c.with_values(np.zeros(8))
    assert as_diagonal(c.pauli_op()).values.tolist() == pytest.approx(c.values.tolist())


# -- engines on a diagonal cost --------------------------------------------------------------

SMALL = QubitLayout.paper(3)  # 7 qubits


def _reference_probs(ansatz, thetas):  # type: ignore[no-untyped-def]
    return np.array([Statevector(ansatz.circuit.assign_parameters(t)).probabilities()
                     for t in thetas])


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
@pytest.mark.parametrize("variant", ["FA", "NE"])
def test_statevector_diagonal_against_qiskit(kernel: str, variant: str) -> None:
    rng = np.random.default_rng(4)
    a = build_ansatz(SMALL, variant=variant, layers=2)
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    th = rng.normal(size=(5, a.n_params))
    ref = _reference_probs(a, th)
    eng = make_engine("statevector", {"kernel": kernel})
    pr = eng.prepare(a, cost)
    assert np.abs(pr.probabilities_batch(th) - ref).max() < 1e-10
    assert np.abs(pr.probabilities(th[2]) - ref[2]).max() < 1e-10
    assert np.abs(pr.energies(th) - ref @ cost.values).max() < 1e-10
    assert pr.n_evaluations == 5
    # the same energies as the Pauli path on the Walsh operator
    pauli = eng.prepare(a, cost.pauli_op())
    assert np.abs(pauli.energies(th) - ref @ cost.values).max() < 1e-10
    for alpha in (0.03, 0.2, 0.5, 1.0):
        cv = eng.prepare(a, cost, objective=CVaR(alpha=alpha))
        assert np.abs(cv.energies(th) - cvar(ref, cost, alpha)).max() < 1e-10


@pytest.mark.parametrize("engine", ["qiskit", "aer"])
def test_reference_engines_diagonal(engine: str) -> None:
    rng = np.random.default_rng(5)
    a = build_ansatz(SMALL, layers=1)
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    th = rng.normal(size=(3, a.n_params))
    ref = _reference_probs(a, th)
    pr = make_engine(engine).prepare(a, cost)
    assert np.abs(pr.energies(th) - ref @ cost.values).max() < 1e-10
    assert np.abs(pr.probabilities(th[0]) - ref[0]).max() < 1e-10
    cv = make_engine(engine).prepare(a, cost, objective="cvar")
    assert np.abs(cv.energies(th) - cvar(ref, cost, 0.1)).max() < 1e-10
    # CVaR on a Z-only operator is CVaR on its diagonal
    cz = make_engine(engine).prepare(a, cost.pauli_op(), objective=CVaR(alpha=0.1))
    assert np.abs(cz.energies(th) - cvar(ref, cost, 0.1)).max() < 1e-9


@pytest.mark.parametrize("engine", ["statevector", "qiskit", "aer"])
def test_sampled_diagonal_objective(engine: str) -> None:
    """Shots looked up in J: unbiased for <J>, close to exact CVaR for many shots."""
    rng = np.random.default_rng(6)
    a = build_ansatz(SMALL, layers=1)
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    th = rng.normal(size=(1, a.n_params))
    p = _reference_probs(a, th)[0]
    shots = 20000
    for obj, exact, tol in ((None, p @ cost.values, 0.05),
                            (CVaR(alpha=0.2), cvar(p, cost, 0.2), 0.08)):
        pr = make_engine(engine, {"shots": shots, "seed": 1}).prepare(a, cost, objective=obj)
        est = pr.energies(np.repeat(th, 4, axis=0))
        assert np.all(np.abs(est - exact) < tol)
        assert len(set(est.tolist())) > 1  # really sampled
        again = make_engine(engine, {"shots": shots, "seed": 1}).prepare(a, cost, objective=obj)
        assert again.energies(np.repeat(th, 4, axis=0)).tolist() == est.tolist()
    with pytest.raises(ConfigError):
        make_engine(engine, {"shots": 10}).prepare(a, cost)  # no seed, no rng


def test_prepare_rejects_mismatches() -> None:
    a = build_ansatz(SMALL, layers=1)
    eng = make_engine("statevector")
    with pytest.raises(ConfigError):
        eng.prepare(a, DiagonalCost(np.zeros(8)))
    with pytest.raises(ConfigError, match="CVaR needs a diagonal"):
        eng.prepare(a, SparsePauliOp("X" * a.n_qubits), objective="cvar")
    with pytest.raises(ConfigError):
        eng.prepare(a, DiagonalCost(np.zeros(1 << a.n_qubits)), objective="median")
    with pytest.raises(ConfigError):
        eng.prepare(a, np.zeros(1 << a.n_qubits))  # type: ignore[arg-type]


def test_with_cost_reuses_the_program() -> None:
    rng = np.random.default_rng(7)
    a = build_ansatz(SMALL, layers=2)
    c1 = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    c2 = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    th = rng.normal(size=(2, a.n_params))
    pr = make_engine("statevector").prepare(a, c1, objective=CVaR(alpha=0.3))
    pr.energies(th)
    re = pr.with_cost(c2)
    assert re._program is pr._program and re.n_evaluations == 0
    fresh = make_engine("statevector").prepare(a, c2, objective=CVaR(alpha=0.3))
    assert re.energies(th).tolist() == fresh.energies(th).tolist()


def test_lowest_cost_readout() -> None:
    cost = DiagonalCost(np.array([2.0, 0.5, 0.5, -1.0]))
    counts = {"00": 50, "01": 30, "10": 20}
    assert read_out(counts, "majority") == ("00", 50)
    assert read_out(counts, "lowest", cost) == ("01", 30)  # tie 01/10 -> lowest index
    assert lowest_cost({"11": 1, "00": 99}, cost) == ("11", 1)
    with pytest.raises(ConfigError):
        read_out(counts, "lowest")
    with pytest.raises(ConfigError):
        lowest_cost({}, cost)
    with pytest.raises(ConfigError):
        lowest_cost({"000": 1}, cost)
