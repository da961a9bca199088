"""Tests of hqcnbv.quantum.optimizers: exact evaluation counts, Algorithm 1's update, convergence
to exact ground-state energies, determinism, the adaptive learning-rate rule, the exact solver."""

from __future__ import annotations

import json
import logging
import math

import numpy as np
import pytest
from numpy.typing import NDArray
from qiskit import QuantumCircuit
from qiskit.quantum_info import SparsePauliOp, Statevector

from hqcnbv.errors import ConfigError, UnknownNameError
from hqcnbv.quantum.exact import (
    ExactOptions,
    ExactSolver,
    exact_ground_state,
    ground_energy,
    ground_space_probabilities,
    lowest_eigenpairs,
)
from hqcnbv.quantum.optimizers import (
    AdaptiveLearningRate,
    AdaptiveSPSAOptions,
    OptimizeResult,
    SPSAOptions,
    make_optimizer,
    optimizer_names,
    spsa_evaluation_count,
)

# ---------------------------------------------------------------------------------------------
# A tiny exact batched statevector simulator (Qiskit little-endian order) and hand-built matrices

I2 = np.eye(2, dtype=complex)
X = np.array([[0, 1], [1, 0]], dtype=complex)
Y = np.array([[0, -1j], [1j, 0]], dtype=complex)
Z = np.diag([1.0, -1.0]).astype(complex)


def kron_qubits(ops: dict[int, NDArray[np.complex128]], n: int) -> NDArray[np.complex128]:
    """Tensor product with qubit 0 as the rightmost factor (Qiskit order)."""
    out = np.ones((1, 1), dtype=complex)
    for q in reversed(range(n)):
        out = np.kron(out, ops.get(q, I2))
    return out


def apply_1q(psi: NDArray[np.complex128], n: int, q: int,
             m: NDArray[np.complex128]) -> NDArray[np.complex128]:
    b = psi.shape[0]
    s = psi.reshape(b, 2 ** (n - q - 1), 2, 2 ** q)
    return np.einsum("bij,bajc->baic", m, s).reshape(b, -1)


def ry(t: NDArray[np.float64]) -> NDArray[np.complex128]:
    c, s = np.cos(t / 2), np.sin(t / 2)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2).astype(complex)


def rx(t: NDArray[np.float64]) -> NDArray[np.complex128]:
    c, s = np.cos(t / 2) + 0j, -1j * np.sin(t / 2)
    return np.stack([np.stack([c, s], -1), np.stack([s, c], -1)], -2)


def ansatz_states(theta: NDArray[np.float64], n: int, layers: int) -> NDArray[np.complex128]:
    """|+>^n, then per layer RY on every qubit, a CNOT chain, RX on every qubit."""
    b = theta.shape[0]
    psi = np.full((b, 2 ** n), 2 ** (-n / 2), dtype=complex)
    idx = np.arange(2 ** n)
    k = 0
    for _ in range(layers):
        for q in range(n):
            psi = apply_1q(psi, n, q, ry(theta[:, k]))
            k += 1
        for q in range(n - 1):
            psi = psi[:, np.where((idx >> q) & 1, idx ^ (1 << (q + 1)), idx)]
        for q in range(n):
            psi = apply_1q(psi, n, q, rx(theta[:, k]))
            k += 1
    return psi


def qiskit_ansatz(theta: NDArray[np.float64], n: int, layers: int) -> Statevector:
    qc = QuantumCircuit(n)
    qc.h(range(n))
    k = 0
    for _ in range(layers):
        for q in range(n):
            qc.ry(theta[k], q)
            k += 1
        for q in range(n - 1):
            qc.cx(q, q + 1)
        for q in range(n):
            qc.rx(theta[k], q)
            k += 1
    return Statevector(qc)


class Energy:
    """Batched energy <psi(theta)|H|psi(theta)>, recording every batch size it is called with."""

    def __init__(self, h: NDArray[np.complex128], n: int, layers: int):
        self.h, self.n, self.layers = h, n, layers
        self.n_params = 2 * n * layers
        self.batches: list[int] = []

    def __call__(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        assert theta.ndim == 2 and theta.shape[1] == self.n_params
        self.batches.append(theta.shape[0])
        psi = ansatz_states(theta, self.n, self.layers)
        return np.real(np.einsum("bi,ij,bj->b", psi.conj(), self.h, psi))

    @property
    def calls(self) -> int:
        return sum(self.batches)


# H2 = 1.0 Z0 + 0.5 Z0 Z1 - 0.7 X1 + 0.3 X0 (2 qubits), hand-built and as a SparsePauliOp
H2_MAT = (kron_qubits({0: Z}, 2) + 0.5 * kron_qubits({0: Z, 1: Z}, 2)
          - 0.7 * kron_qubits({1: X}, 2) + 0.3 * kron_qubits({0: X}, 2))
H2_OP = SparsePauliOp.from_sparse_list(
    [("Z", [0], 1.0), ("ZZ", [0, 1], 0.5), ("X", [1], -0.7), ("X", [0], 0.3)], num_qubits=2)
# H3 = Z0 - 0.8 Z1 Z2 + 0.6 Z0 Z1 + 0.4 (X0 + X1 + X2) + 0.2 Y1 (3 qubits)
H3_MAT = (kron_qubits({0: Z}, 3) - 0.8 * kron_qubits({1: Z, 2: Z}, 3)
          + 0.6 * kron_qubits({0: Z, 1: Z}, 3)
          + 0.4 * (kron_qubits({0: X}, 3) + kron_qubits({1: X}, 3) + kron_qubits({2: X}, 3))
          + 0.2 * kron_qubits({1: Y}, 3))
H3_OP = SparsePauliOp.from_sparse_list(
    [("Z", [0], 1.0), ("ZZ", [1, 2], -0.8), ("ZZ", [0, 1], 0.6), ("X", [0], 0.4),
     ("X", [1], 0.4), ("X", [2], 0.4), ("Y", [1], 0.2)], num_qubits=3)


def sphere(theta: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.sum((theta - 0.3) ** 2, axis=1)


# ---------------------------------------------------------------------------------------------
# the reference machinery itself

def test_hand_built_matrices_match_qiskit() -> None:
    np.testing.assert_allclose(H2_OP.to_matrix(), H2_MAT, atol=1e-12)
    np.testing.assert_allclose(H3_OP.to_matrix(), H3_MAT, atol=1e-12)


def test_test_simulator_matches_qiskit_statevector() -> None:
    rng = np.random.default_rng(3)
    theta = rng.uniform(-np.pi, np.pi, (2, 12))
    ours = ansatz_states(theta, 3, 2)
    for b in range(2):
        ref = qiskit_ansatz(theta[b], 3, 2).data
        np.testing.assert_allclose(ours[b], ref, atol=1e-12)


# ---------------------------------------------------------------------------------------------
# registry, options, records

def test_registry_names_and_unknown() -> None:
    assert optimizer_names() == ["adam-adjoint", "adam-shift", "adaptive-spsa", "cobyla",
                                 "lbfgs-adjoint", "powell", "spsa"]
    for name in ("adam", "exact"):  # exact is a solver beside the optimizers
        with pytest.raises(UnknownNameError):
            make_optimizer(name)


@pytest.mark.parametrize("name, options, field", [
    ("spsa", {"iterations": 0}, "iterations"),
    ("spsa", {"c": -1.0}, "c"),
    ("spsa", {"calibration_steps": 0}, "calibration_steps"),
    ("spsa", {"return_point": "middle"}, "return_point"),
    ("spsa", {"bogus": 1}, "bogus"),
    ("adaptive-spsa", {"momentum": 1.0}, "momentum"),
    ("adaptive-spsa", {"kappa_down": 1.5}, "kappa_down"),
    ("adaptive-spsa", {"eta_max_ratio": 0.5}, "eta_max_ratio"),
    ("adaptive-spsa", {"stagnation_window": 0}, "stagnation_window"),
    ("adaptive-spsa", {"decay": "yes"}, "decay"),
    ("cobyla", {"max_evaluations": 0}, "max_evaluations"),
    ("powell", {"iterations": 1.5}, "iterations"),
])
def test_option_validation_names_the_field(name: str, options: dict[str, object],
                                           field: str) -> None:
    with pytest.raises(ConfigError) as err:
        make_optimizer(name, options)
    assert err.value.field == field


def test_options_round_trip_through_json() -> None:
    for name in optimizer_names():
        opt = make_optimizer(name)
        d = json.loads(json.dumps(opt.options.to_dict()))
        assert type(opt.options).from_dict(d) == opt.options
    o = AdaptiveSPSAOptions.from_dict({"iterations": 20, "kappa_up": 1})
    assert o.kappa_up == 1.0 and o.iterations == 20 and o.A == pytest.approx(2.0)


def test_result_round_trip() -> None:
    opt = make_optimizer("adaptive-spsa", {"iterations": 5, "calibration_steps": 2})
    res = opt.minimize(sphere, np.zeros(3), rng=np.random.default_rng(0))
    back = OptimizeResult.from_dict(json.loads(json.dumps(res.to_dict())))
    assert back == res
    assert len(res.learning_rates) == 5 and res.message.startswith("adaptive-spsa")


def test_bad_start_point_and_bad_objective() -> None:
    opt = make_optimizer("spsa", {"iterations": 2})
    with pytest.raises(ConfigError) as err:
        opt.minimize(sphere, np.array([0.0, np.nan]), rng=np.random.default_rng(0))
    assert err.value.field == "x0"
    with pytest.raises(ValueError, match="shape"):
        opt.minimize(lambda t: np.zeros(1), np.zeros(2), rng=np.random.default_rng(0))


# ---------------------------------------------------------------------------------------------
# exact evaluation counts

@pytest.mark.parametrize("name", ["spsa", "adaptive-spsa"])
@pytest.mark.parametrize("n_iter, k, r", [(1, 1, 1), (7, 3, 1), (12, 5, 2)])
def test_spsa_evaluation_count_is_exact(name: str, n_iter: int, k: int, r: int) -> None:
    f = Energy(H2_MAT, 2, 1)
    opts = {"iterations": n_iter, "calibration_steps": k, "resamplings": r}
    res = make_optimizer(name, opts).minimize(f, np.full(4, 0.1), rng=np.random.default_rng(1))
    expected = 2 * k + n_iter * (1 + 2 * r) + 1
    assert res.n_evaluations == f.calls == expected
    assert spsa_evaluation_count(make_optimizer(name, opts).options) == expected
    # one calibration batch, one batch per iteration, one final evaluation
    assert f.batches == [2 * k] + [1 + 2 * r] * n_iter + [1]
    assert res.n_iterations == n_iter
    assert len(res.cost_trace) == n_iter + 1 and len(res.learning_rates) == n_iter


def test_spsa_default_count_formula() -> None:
    assert spsa_evaluation_count(SPSAOptions()) == 3 * 150 + 2 * 25 + 1
    assert spsa_evaluation_count(SPSAOptions(a=0.5, iterations=10)) == 3 * 10 + 1


def test_given_gain_skips_calibration() -> None:
    f = Energy(H2_MAT, 2, 1)
    res = make_optimizer("spsa", {"iterations": 4, "a": 0.3}).minimize(
        f, np.zeros(4), rng=np.random.default_rng(2))
    assert f.batches == [3, 3, 3, 3, 1] and res.n_evaluations == 13


@pytest.mark.parametrize("name", ["cobyla", "powell"])
def test_scipy_budget_is_exact_when_hit(name: str) -> None:
    f = Energy(H3_MAT, 3, 1)
    res = make_optimizer(name, {"max_evaluations": 17}).minimize(
        f, np.full(6, 0.2), rng=np.random.default_rng(0))
    assert res.n_evaluations == f.calls == 17
    assert set(f.batches) == {1}
    assert len(res.cost_trace) == 17
    assert res.message.startswith(name)
    # x is the best evaluated point and fun its energy; the trace is the running best
    assert res.fun == pytest.approx(float(f(np.array([res.x]))[0]), abs=1e-12)
    assert res.fun == min(res.cost_trace) == res.cost_trace[-1]
    assert all(a >= b for a, b in zip(res.cost_trace, res.cost_trace[1:], strict=False))


@pytest.mark.parametrize("name", ["cobyla", "powell"])
def test_scipy_counts_exactly_when_converging_early(name: str) -> None:
    calls = []

    def fun(t: NDArray[np.float64]) -> NDArray[np.float64]:
        calls.append(t.shape[0])
        return sphere(t)

    opt = make_optimizer(name, {"iterations": 400})
    assert opt.options.budget == 1201
    res = opt.minimize(fun, np.zeros(2), rng=np.random.default_rng(0))
    assert res.n_evaluations == sum(calls) < 1201
    np.testing.assert_allclose(res.x, [0.3, 0.3], atol=1e-3)
    assert res.n_iterations >= 1


# ---------------------------------------------------------------------------------------------
# Algorithm 1's update, the gain sequences and the returned point

def test_spsa_first_step_matches_algorithm_1_by_hand() -> None:
    n_iter, a, c = 3, 0.2, 0.15
    f = Energy(H2_MAT, 2, 1)
    x0 = np.array([0.1, -0.2, 0.3, 0.4])
    res = make_optimizer("spsa", {"iterations": n_iter, "a": a, "c": c}).minimize(
        f, x0, rng=np.random.default_rng(11))
    # replay with the same generator: one Bernoulli vector per iteration
    rng = np.random.default_rng(11)
    big_a = 0.1 * n_iter
    x = x0.copy()
    for k in range(n_iter):
        d = (2 * rng.integers(0, 2, size=(1, 4)) - 1).astype(float)[0]
        ck = c / (k + 1) ** 0.101
        assert f(x[None])[0] == pytest.approx(res.cost_trace[k], abs=1e-13)
        g = (f((x + ck * d)[None])[0] - f((x - ck * d)[None])[0]) / (2 * ck) * d
        eta = a / (big_a + k + 1) ** 0.602
        assert res.learning_rates[k] == pytest.approx(eta, rel=1e-13)
        x = x - eta * g
    np.testing.assert_allclose(res.x, x, atol=1e-13)
    assert res.fun == pytest.approx(res.cost_trace[-1]) == pytest.approx(f(x[None])[0])


def test_calibration_sets_first_step_magnitude() -> None:
    # linear f = w . theta: every |E(+) - E(-)| / 2c = |w . d|; with all w_i equal to 1 and P = 1
    # the gradient magnitude is 1, so a = target and eta_0 = target / (A + 1)^alpha
    res = make_optimizer("spsa", {"iterations": 10, "calibration_steps": 4}).minimize(
        lambda t: t[:, 0], np.zeros(1), rng=np.random.default_rng(0))
    target = 2 * math.pi / 10
    assert res.learning_rates[0] == pytest.approx(target / (1.0 + 1.0) ** 0.602, rel=1e-12)


def test_flat_landscape_calibration_falls_back(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING):
        res = make_optimizer("spsa", {"iterations": 3}).minimize(
            lambda t: np.zeros(len(t)), np.zeros(2), rng=np.random.default_rng(0))
    assert "zero gradient" in caplog.text
    assert res.learning_rates[0] == pytest.approx(2 * math.pi / 10 / 1.3 ** 0.602)


def test_return_point_best_vs_last() -> None:
    # a large fixed gain overshoots on a quadratic: the last iterate is not the best
    opts = {"iterations": 6, "a": 3.0, "c": 0.01}
    last = make_optimizer("spsa", opts).minimize(sphere, np.zeros(2),
                                                 rng=np.random.default_rng(0))
    best = make_optimizer("spsa", {**opts, "return_point": "best"}).minimize(
        sphere, np.zeros(2), rng=np.random.default_rng(0))
    assert last.cost_trace == best.cost_trace and last.n_evaluations == best.n_evaluations
    assert last.fun == last.cost_trace[-1]
    assert best.fun == min(best.cost_trace) < last.fun
    assert best.fun == pytest.approx(float(sphere(np.array([best.x]))[0]), abs=1e-14)


# ---------------------------------------------------------------------------------------------
# convergence to exact ground-state energies

def test_exact_energies_match_hand_built_eigvalsh() -> None:
    for op, mat in [(H2_OP, H2_MAT), (H3_OP, H3_MAT)]:
        e, v = exact_ground_state(op)
        ref = np.linalg.eigvalsh(mat)
        assert e == pytest.approx(ref[0], abs=1e-12)
        assert ground_energy(op) == pytest.approx(ref[0], abs=1e-12)
        assert np.linalg.norm(v) == pytest.approx(1.0)
        np.testing.assert_allclose(mat @ v, e * v, atol=1e-10)


@pytest.mark.parametrize("name", ["spsa", "adaptive-spsa"])
@pytest.mark.parametrize("case", ["2q", "3q"])
def test_spsa_converges_to_ground_energy(name: str, case: str) -> None:
    # the paper's budget (150 iterations, default options), three perturbation seeds
    op, mat, n, layers = {"2q": (H2_OP, H2_MAT, 2, 2), "3q": (H3_OP, H3_MAT, 3, 2)}[case]
    e0 = exact_ground_state(op)[0]
    span = float(np.linalg.eigvalsh(mat)[-1] - e0)
    f = Energy(mat, n, layers)
    x0 = np.full(f.n_params, 0.1)
    gaps = []
    for seed in range(3):
        res = make_optimizer(name).minimize(f, x0, rng=np.random.default_rng(seed))
        assert res.cost_trace[0] - e0 > 0.2 * span  # the start is far from the ground state
        assert res.fun >= e0 - 1e-12  # variational principle
        gaps.append((res.fun - e0) / span)
    assert np.median(gaps) < 0.01 and max(gaps) < 0.03


@pytest.mark.parametrize("name", ["cobyla", "powell"])
def test_scipy_converges_to_ground_energy(name: str) -> None:
    e0 = exact_ground_state(H2_OP)[0]
    f = Energy(H2_MAT, 2, 2)
    res = make_optimizer(name).minimize(f, np.full(8, 0.1), rng=np.random.default_rng(0))
    assert res.fun - e0 < 1e-3
    assert res.n_evaluations == f.calls <= 451


# ---------------------------------------------------------------------------------------------
# determinism

@pytest.mark.parametrize("name", ["spsa", "adaptive-spsa"])
def test_same_seed_same_result_different_seed_different_perturbations(name: str) -> None:
    opt = make_optimizer(name, {"iterations": 15, "calibration_steps": 3})
    seen: list[list[NDArray[np.float64]]] = []

    def run(seed: int) -> OptimizeResult:
        batches: list[NDArray[np.float64]] = []
        f = Energy(H2_MAT, 2, 1)

        def fun(t: NDArray[np.float64]) -> NDArray[np.float64]:
            batches.append(t.copy())
            return f(t)

        seen.append(batches)
        return opt.minimize(fun, np.full(4, 0.2), rng=np.random.default_rng(seed))

    r1, r2, r3 = run(5), run(5), run(6)
    assert r1 == r2
    assert all(np.array_equal(a, b) for a, b in zip(seen[0], seen[1], strict=True))
    assert r1.cost_trace != r3.cost_trace
    assert not np.array_equal(seen[0][0], seen[2][0])  # calibration perturbations differ
    assert not np.array_equal(seen[0][1], seen[2][1])  # first-iteration perturbations differ


# ---------------------------------------------------------------------------------------------
# the adaptive learning rate responds as defined

def test_rule_by_hand_sequence() -> None:
    o = AdaptiveSPSAOptions(momentum=0.5, kappa_up=0.1, kappa_down=0.5, progress_window=1,
                            stagnation_window=100, rtol=0.0, atol=0.0)
    rule = AdaptiveLearningRate(2.0, o)
    assert rule.update(10.0) == 2.0
    assert rule.update(9.0) == pytest.approx(2.0 * (1 + 0.5 * 0.1))          # up, u = 0
    assert rule.update(9.5) == pytest.approx(2.1 * (1 + 0.5 * 0.05 - 0.5 * 0.5))  # down
    eta2 = 2.1 * (1 + 0.5 * 0.05 - 0.5 * 0.5)
    u2 = eta2 / 2.1 - 1
    assert rule.update(9.5) == pytest.approx(eta2 * (1 + 0.5 * u2))           # hold
    assert rule.events == ["up", "down", "hold"]


def test_rule_clips_to_its_range() -> None:
    o = AdaptiveSPSAOptions(kappa_up=1.0, eta_max_ratio=2.0, kappa_down=1.0, eta_min_ratio=0.1)
    rule = AdaptiveLearningRate(1.0, o)
    etas = [rule.update(c) for c in [10.0 - i for i in range(20)]]
    assert max(etas) == pytest.approx(2.0) and etas[-1] == pytest.approx(2.0)
    etas = [rule.update(c) for c in [0.0 + 10 * i for i in range(40)]]
    assert min(etas) == pytest.approx(0.1) and etas[-1] == pytest.approx(0.1)


def test_rate_rises_under_steady_progress() -> None:
    # f = theta on one parameter: the SPSA gradient is exactly 1, so every step improves
    res = make_optimizer("adaptive-spsa", {"iterations": 12, "a": 0.1}).minimize(
        lambda t: t[:, 0], np.zeros(1), rng=np.random.default_rng(0))
    lr = np.array(res.learning_rates)
    assert np.all(np.diff(lr) > 0)
    assert "up=11 down=0 hold=0 stagnation=0" in res.message
    # the cost trace decreases by exactly eta_k per iteration
    np.testing.assert_allclose(-np.diff(res.cost_trace), lr, rtol=1e-12)
    # and it grows faster than plain SPSA's decaying gain would allow
    assert lr[-1] > 1.5 * lr[0]


def test_rate_falls_when_cost_worsens() -> None:
    # f = theta^2 (one parameter): the SPSA gradient is exactly 2 theta; eta_0 = 1.5 makes
    # theta_1 = theta_0 (1 - 2 eta_0) = -2 theta_0, a 4x worse cost
    big_a = 0.1 * 3
    a = 1.5 * (big_a + 1) ** 0.602
    res = make_optimizer("adaptive-spsa", {"iterations": 3, "a": a}).minimize(
        lambda t: t[:, 0] ** 2, np.ones(1), rng=np.random.default_rng(0))
    assert res.learning_rates[0] == pytest.approx(1.5)
    assert res.cost_trace[1] == pytest.approx(4.0)
    assert res.learning_rates[1] == pytest.approx(1.5 * (1 - 0.5 * 0.5))
    # theta_2 = -2 (1 - 2 * 1.125) = 2.5: cost 6.25, worse than the window mean (1 + 4) / 2
    assert res.cost_trace[2] == pytest.approx(6.25)
    assert "up=0 down=2 hold=0 stagnation=0" in res.message


def test_stagnation_rule_fires_on_flat_function() -> None:
    w = 4
    res = make_optimizer("adaptive-spsa", {"iterations": 13, "a": 0.1,
                                           "stagnation_window": w}).minimize(
        lambda t: np.full(len(t), 3.0), np.zeros(2), rng=np.random.default_rng(0))
    lr = np.array(res.learning_rates) / res.learning_rates[0]
    np.testing.assert_allclose(lr[:w], 1.0)                 # hold: nothing changes
    assert lr[w] == pytest.approx(1 + 0.5 * 0.5)            # the stagnation boost
    assert lr[w + 1] == pytest.approx(1.25 * (1 + 0.5 * 0.25))  # its momentum
    assert "stagnation=3" in res.message                     # at t = 4, 8, 12


def test_no_stagnation_when_kappa_zero_and_plain_spsa_rates_decay() -> None:
    res = make_optimizer("adaptive-spsa", {"iterations": 9, "a": 0.1,
                                           "kappa_stagnation": 0.0}).minimize(
        lambda t: np.zeros(len(t)), np.zeros(2), rng=np.random.default_rng(0))
    np.testing.assert_allclose(res.learning_rates, res.learning_rates[0])
    plain = make_optimizer("spsa", {"iterations": 9, "a": 0.1}).minimize(
        lambda t: np.zeros(len(t)), np.zeros(2), rng=np.random.default_rng(0))
    assert np.all(np.diff(plain.learning_rates) < 0)


def test_decay_option_multiplies_by_spsa_gain_decay() -> None:
    res = make_optimizer("adaptive-spsa", {"iterations": 5, "a": 0.1, "decay": True,
                                           "kappa_stagnation": 0.0}).minimize(
        lambda t: np.zeros(len(t)), np.zeros(2), rng=np.random.default_rng(0))
    big_a = 0.5
    eta0 = 0.1 / (big_a + 1) ** 0.602
    expected = [eta0 * ((big_a + 1) / (big_a + k + 1)) ** 0.602 for k in range(5)]
    np.testing.assert_allclose(res.learning_rates, expected, rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# the exact solver

def test_exact_ground_state_known_basis_state_and_index_order() -> None:
    # Z0 - 2 Z1: qubit 0 = 1 (Z = -1), qubit 1 = 0 (Z = +1) -> little-endian index 0b01 = 1
    op = SparsePauliOp.from_sparse_list([("Z", [0], 1.0), ("Z", [1], -2.0)], num_qubits=2)
    e, v = exact_ground_state(op)
    assert e == pytest.approx(-3.0)
    np.testing.assert_allclose(v, [0, 1, 0, 0], atol=1e-12)


def test_exact_ground_state_phase_is_fixed_and_entangled_state() -> None:
    # -X0X1 - Z0Z1: ground state the Bell state (|00> + |11>)/sqrt 2, E = -2
    op = SparsePauliOp.from_list([("XX", -1.0), ("ZZ", -1.0)])
    e, v = exact_ground_state(op)
    assert e == pytest.approx(-2.0)
    np.testing.assert_allclose(v, np.array([1, 0, 0, 1]) / math.sqrt(2), atol=1e-10)


@pytest.mark.parametrize("method", ["sparse", "auto", "dense"])
def test_exact_sparse_path_matches_dense(method: str) -> None:
    rng = np.random.default_rng(4)
    n = 7  # dim 128 > dense_max_dim: auto uses eigsh
    terms = [("Z", [q], rng.normal()) for q in range(n)]
    terms += [("X", [q], 0.5 * rng.normal()) for q in range(n)]
    terms += [("ZZ", [q, q + 1], rng.normal()) for q in range(n - 1)]
    terms += [("YY", [0, 3], 0.3)]
    op = SparsePauliOp.from_sparse_list(terms, num_qubits=n)
    ref_vals, ref_vecs = np.linalg.eigh(op.to_matrix())
    solver = ExactSolver(ExactOptions.from_dict({"method": method}))
    e, v = solver.solve(op)
    assert e == pytest.approx(ref_vals[0], abs=1e-10)
    assert abs(np.vdot(ref_vecs[:, 0], v)) == pytest.approx(1.0, abs=1e-8)
    e2, v2 = solver.solve(op)
    assert e2 == e and np.array_equal(v, v2)  # deterministic
    vals, _ = lowest_eigenpairs(op, 3, method=method)
    np.testing.assert_allclose(vals, ref_vals[:3], atol=1e-9)


def test_ground_space_probabilities_degenerate() -> None:
    # Z0 Z1: ground space span{|01>, |10>}, uniform mixture -> [0, 1/2, 1/2, 0]
    zz = SparsePauliOp.from_list([("ZZ", 1.0)])
    np.testing.assert_allclose(ground_space_probabilities(zz), [0, 0.5, 0.5, 0], atol=1e-12)
    # non-degenerate: |v|^2 of the ground state
    e, v = exact_ground_state(H3_OP)
    np.testing.assert_allclose(ground_space_probabilities(H3_OP), np.abs(v) ** 2, atol=1e-10)
    # 7 qubits, Z0 only: 64-fold degenerate (odd indices), through the sparse path
    z0 = SparsePauliOp.from_sparse_list([("Z", [0], 1.0)], num_qubits=7)
    p = ExactSolver().ground_space_probabilities(z0)
    expected = np.where(np.arange(128) % 2 == 1, 1 / 64, 0.0)
    np.testing.assert_allclose(p, expected, atol=1e-10)
    # a tolerance that merges a near-degenerate pair
    near = SparsePauliOp.from_sparse_list([("Z", [0], 1.0), ("Z", [1], 1e-6)], num_qubits=2)
    np.testing.assert_allclose(ground_space_probabilities(near, 1e-8), [0, 0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(ground_space_probabilities(near, 1e-3), [0, 0.5, 0, 0.5],
                               atol=1e-12)


def test_exact_options_validated_and_round_trip() -> None:
    with pytest.raises(ConfigError) as err:
        ExactOptions.from_dict({"method": "qr"})
    assert err.value.field == "method"
    o = ExactOptions(method="dense", dense_max_dim=8)
    assert ExactOptions.from_dict(json.loads(json.dumps(o.to_dict()))) == o


def test_lowest_eigenpairs_repeats_are_equal_copies() -> None:
    rng = np.random.default_rng(3)
    labels = ["".join(rng.choice(list("IXZ"), 8)) for _ in range(30)]
    op = SparsePauliOp.from_list([(lab, float(c)) for lab, c in
                                  zip(labels, rng.normal(size=30), strict=True)]).simplify()
    v1, u1 = lowest_eigenpairs(op, 2)
    v1c, u1c = v1.copy(), u1.copy()
    v1[:] = 0.0  # the caller's arrays are its own
    u1[:] = 0.0
    v2, u2 = lowest_eigenpairs(op, 2)
    assert np.array_equal(v2, v1c) and np.array_equal(u2, u1c)
    dense = np.linalg.eigvalsh(op.to_matrix())
    np.testing.assert_allclose(v2, dense[:2], atol=1e-8)
    other = SparsePauliOp.from_list([(labels[0], 1.0)] + [(lab, 0.5) for lab in labels[1:3]])
    np.testing.assert_allclose(lowest_eigenpairs(other, 1)[0],
                               np.linalg.eigvalsh(other.to_matrix())[:1], atol=1e-8)
