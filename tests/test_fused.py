"""The statevector engine's cache-blocked fast path (``fusion_threshold``) against the per-gate
kernels and Qiskit: states, energies, CVaR weights and adjoint gradients."""

from __future__ import annotations

import numpy as np
import pytest
from qiskit.quantum_info import Statevector

from hqcnbv.quantum.ansatz import build_ansatz
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.engines import _fused_kernel as fk
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.engines._adjoint import adjoint_gradient, tape_of, tape_states
from hqcnbv.quantum.engines._fused import FUSION_THRESHOLD, FusedTape
from hqcnbv.quantum.engines._fused_kernel import cvar_weights, weighted_sum
from hqcnbv.quantum.objectives import CVaR, cvar_reweighted
from hqcnbv.quantum.qaoa import build_qaoa
from hqcnbv.quantum.registers import build_register_ansatz
from hqcnbv.quantum.uniform_registers import uniform_layout


def _registers(k: int, b: int):  # type: ignore[no-untyped-def]
    return build_register_ansatz(uniform_layout(k, b), entanglers="inter", layers=2)


# block / run bits small enough that every kind of pass (low, several high) occurs
BLOCKS = [(4, 2), (5, 1), (6, 3), (3, 2)]


@pytest.mark.parametrize("block,run", BLOCKS)
def test_fused_state_and_gradient_match_per_gate_tape(block: int, run: int) -> None:
    rng = np.random.default_rng(block + 10 * run)
    a = _registers(2, 5)  # 10 qubits
    tape = tape_of(a)
    th = rng.uniform(-np.pi, np.pi, a.n_params)
    ft = FusedTape(tape, block_qubits=block, run_qubits=run)
    assert any(p[0] == "high" for p in ft.passes)
    x = ft.forward(th, keep=True)
    psi = tape_states(tape, th)[0]
    np.testing.assert_allclose(x[0] + 1j * x[1], psi, atol=1e-12, rtol=0)
    ref = Statevector(a.circuit.assign_parameters(th)).data
    np.testing.assert_allclose(x[0] + 1j * x[1], ref, atol=1e-12, rtol=0)
    d = rng.normal(size=psi.size)
    value, grad = adjoint_gradient(tape, th, d, psi=psi)
    lam = ft.adjoint_buffer(x)
    lam[0], lam[1] = d * x[0], d * x[1]
    np.testing.assert_allclose(ft.backward(th, lam), grad, atol=1e-12, rtol=0)
    assert ft.energy(th, d) == pytest.approx(value, abs=1e-12)


def test_fused_gradient_matches_finite_differences_with_phases() -> None:
    rng = np.random.default_rng(3)
    cost = DiagonalCost(rng.uniform(size=1 << 7))
    a = build_qaoa(cost, 2)
    tape = tape_of(a, a.phases)
    ft = FusedTape(tape, block_qubits=4, run_qubits=2)
    th = rng.uniform(-1, 1, a.n_params)
    psi = tape_states(tape, th)[0]
    x = ft.forward(th, keep=True)
    np.testing.assert_allclose(x[0] + 1j * x[1], psi, atol=1e-12, rtol=0)
    lam = ft.adjoint_buffer(x)
    lam[0], lam[1] = cost.values * x[0], cost.values * x[1]
    grad = ft.backward(th, lam)
    np.testing.assert_allclose(grad, adjoint_gradient(tape, th, cost.values, psi=psi)[1],
                               atol=1e-12, rtol=0)
    eps, eye = 1e-6, np.eye(th.size)
    fd = [(ft.energy(th + eps * e, cost.values) - ft.energy(th - eps * e, cost.values))
          / (2 * eps) for e in eye]
    np.testing.assert_allclose(grad, fd, atol=1e-7)


def test_cvar_weights_equal_cvar_reweighted() -> None:
    rng = np.random.default_rng(4)
    cost = DiagonalCost(rng.normal(size=1 << 8))
    x = rng.normal(size=(2, 1 << 8))
    x /= np.sqrt((x ** 2).sum())
    for alpha in (0.01, 0.05, 0.3, 1.0):
        d = np.empty(cost.size)
        jb = cvar_weights(x, cost.order, cost.values, alpha, d)
        ref, ref_b = cvar_reweighted(x[0] ** 2 + x[1] ** 2, cost, alpha)
        assert jb == ref_b
        np.testing.assert_array_equal(d, ref)


@pytest.mark.parametrize("objective", [None, CVaR(alpha=0.1)])
def test_engine_threshold_switches_to_fused_path_with_equal_results(objective) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(5)
    a = _registers(2, 4)  # 8 qubits
    cost = DiagonalCost(rng.uniform(size=1 << 8))
    slow = make_engine("statevector").prepare(a, cost, objective=objective)
    fast = make_engine("statevector", {"fusion_threshold": 2}).prepare(a, cost,
                                                                        objective=objective)
    assert fast._fuse and not slow._fuse  # type: ignore[union-attr]
    assert FUSION_THRESHOLD > 16  # the stored runs (<= 16 qubits) stay on the per-gate path
    th = rng.uniform(-np.pi, np.pi, (3, a.n_params))
    np.testing.assert_allclose(fast.states(th), slow.states(th), atol=1e-12, rtol=0)
    np.testing.assert_allclose(fast.probabilities_batch(th), slow.probabilities_batch(th),
                               atol=1e-12, rtol=0)
    np.testing.assert_allclose(fast.energies(th), slow.energies(th), atol=1e-12, rtol=0)
    for t in th:
        v_fast, g_fast = fast.value_and_gradient(t)
        v_slow, g_slow = slow.value_and_gradient(t)
        assert v_fast == pytest.approx(v_slow, abs=1e-12)
        np.testing.assert_allclose(g_fast, g_slow, atol=1e-12, rtol=0)
    assert fast.n_gradients == slow.n_gradients == 3


def test_fused_path_on_a_paper_ansatz() -> None:
    rng = np.random.default_rng(6)
    a = build_ansatz(QubitLayout.paper(3), variant="FA", layers=2, order="rx-ent-ry")
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    slow = make_engine("statevector").prepare(a, cost)
    fast = make_engine("statevector", {"fusion_threshold": 1}).prepare(a, cost)
    th = rng.normal(size=a.n_params)
    v, g = fast.value_and_gradient(th)
    v0, g0 = slow.value_and_gradient(th)
    assert v == pytest.approx(v0, abs=1e-12)
    np.testing.assert_allclose(g, g0, atol=1e-12, rtol=0)


def test_weighted_sum_is_the_energy_and_the_adjoint_start() -> None:
    rng = np.random.default_rng(5)
    for n in (3, 12, 14):  # below, at and above one partial-sum chunk
        x = rng.normal(size=(2, 1 << n))
        d = rng.normal(size=1 << n)
        ref = float(np.dot(x[0] ** 2 + x[1] ** 2, d))
        lam = np.full_like(x, np.nan)
        assert weighted_sum(x, d, lam) == pytest.approx(ref, rel=1e-13, abs=1e-12)
        np.testing.assert_array_equal(lam, d * x)
        assert weighted_sum(x, d, np.empty((0, 0))) == pytest.approx(ref, rel=1e-13,
                                                                     abs=1e-12)


@pytest.mark.parametrize("which", ["registers", "qaoa"])
def test_kept_states_survive_successive_calls(which: str) -> None:
    # the runs between permutations are made in the kept slots (no copies): a second call at
    # other angles, after an energy call, must not find stale or shared buffers
    rng = np.random.default_rng(8)
    if which == "registers":
        a = _registers(2, 4)
        tape = tape_of(a)
    else:
        a = build_qaoa(DiagonalCost(rng.uniform(size=1 << 6)), 2)
        tape = tape_of(a, a.phases)
    ft = FusedTape(tape, block_qubits=4, run_qubits=2)
    assert -1 in ft.home
    d = rng.normal(size=1 << tape.n_qubits)
    for _ in range(2):
        th = rng.uniform(-np.pi, np.pi, a.n_params)
        psi = tape_states(tape, th)[0]
        x = ft.forward(th, keep=True)
        np.testing.assert_allclose(x[0] + 1j * x[1], psi, atol=1e-12, rtol=0)
        lam = ft.adjoint_buffer(x)
        value = weighted_sum(x, d, lam)
        ref_value, ref_grad = adjoint_gradient(tape, th, d, psi=psi)
        assert value == pytest.approx(ref_value, abs=1e-12)
        np.testing.assert_allclose(ft.backward(th, lam), ref_grad, atol=1e-12, rtol=0)
        other = rng.normal(size=a.n_params)  # an energy between gradients (work buffers only)
        assert ft.energy(other, d) == pytest.approx(
            adjoint_gradient(tape, other, d)[0], abs=1e-12)


def test_backward_passes_undo_lam_only_after_their_terms() -> None:
    # undo: the block's terms, then its gates un-applied to lam alone (as the forward pass
    # with negated sines, after the terms); the state p is left as it is
    rng = np.random.default_rng(9)
    n, low, m = 8, 4, 2
    p = rng.normal(size=(2, 1 << n))
    lam = rng.normal(size=(2, 1 << n))
    cs, sns = np.cos([0.3, 1.1, -0.7]), np.sin([0.3, 1.1, -0.7])
    codes = np.array([1, 2, 0], dtype=np.int64)
    for kind, qubits in (("low", np.array([0, 3, 2], dtype=np.int64)),
                         ("high", np.array([4, 6, 7], dtype=np.int64))):
        qs = np.sort(qubits)
        rows = (1 << n) >> (low if kind == "low" else m + qs.size)
        parts = [np.empty((rows, 3)), np.empty((rows, 3))]
        states = [(p.copy(), lam.copy()), (p.copy(), lam.copy())]
        for undo, part, (pp, ll) in zip((False, True), parts, states, strict=True):
            if kind == "low":
                fk.low_backward(pp, ll, low, codes, qubits, cs, sns, undo, part)
            else:
                fk.high_backward(pp, ll, m, codes, qubits, cs, sns, qs, undo, part)
        ref = states[0][1]
        if kind == "low":
            fk.low_forward(ref[0], ref[1], low, codes, qubits, cs, -sns)
        else:
            fk.high_forward(ref[0], ref[1], m, codes, qubits, cs, -sns, qs)
        np.testing.assert_array_equal(parts[1], parts[0])
        np.testing.assert_array_equal(states[1][0], p)
        np.testing.assert_allclose(states[1][1], ref, atol=1e-14, rtol=0)
        assert not np.allclose(ref, lam)
