"""Adjoint gradients against finite differences and parameter shift; the gradient optimizers."""

from __future__ import annotations

import numpy as np
import pytest
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.ansatz import build_ansatz
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.objectives import CVaR, cvar_reweighted
from hqcnbv.quantum.optimizers import evaluation_budget, make_optimizer
from hqcnbv.quantum.optimizers.gradient import parameter_shift_gradient

LAYOUT = QubitLayout.paper(3)  # 7 qubits


def central_difference(fun, theta: np.ndarray, eps: float = 1e-5) -> np.ndarray:  # type: ignore[no-untyped-def]
    eye = np.eye(theta.size)
    f = fun(np.concatenate([theta + eps * eye, theta - eps * eye]))
    return (f[:theta.size] - f[theta.size:]) / (2 * eps)


@pytest.mark.parametrize("variant,order", [("FA", "ry-ent-rx"), ("NE", "ry-ent-rx"),
                                           ("EG", "rx-ent-ry")])
def test_adjoint_expectation_matches_shift_and_differences(variant: str, order: str) -> None:
    rng = np.random.default_rng(1)
    a = build_ansatz(LAYOUT, variant=variant, layers=2, order=order)
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    pr = make_engine("statevector").prepare(a, cost)
    th = rng.normal(size=a.n_params)
    value, grad = pr.value_and_gradient(th)
    assert value == pytest.approx(float(pr.energies(th[None])[0]), abs=1e-12)
    e0, shift = parameter_shift_gradient(pr.energies, th)
    assert e0 == pytest.approx(value, abs=1e-12)
    np.testing.assert_allclose(grad, shift, atol=1e-10)
    np.testing.assert_allclose(grad, central_difference(pr.energies, th), atol=1e-7)
    assert pr.n_gradients == 1 and pr.n_evaluations == 1 + 1 + 2 * a.n_params + 1 + 2 * a.n_params


def test_adjoint_pauli_cost_with_y_terms() -> None:
    rng = np.random.default_rng(2)
    a = build_ansatz(LAYOUT, layers=2)
    n = a.n_qubits
    labels = ["".join(rng.choice(list("IXYZ"), n)) for _ in range(12)] + ["Y" * n]
    h = SparsePauliOp(labels, rng.normal(size=len(labels)))
    for kernel in ("numba", "numpy"):
        pr = make_engine("statevector", {"kernel": kernel}).prepare(a, h)
        th = rng.normal(size=a.n_params)
        value, grad = pr.value_and_gradient(th)
        assert value == pytest.approx(float(pr.energies(th[None])[0]), abs=1e-12)
        np.testing.assert_allclose(grad, parameter_shift_gradient(pr.energies, th)[1],
                                   atol=1e-10)
    with pytest.raises(ConfigError):
        pr.value_and_gradient(th, alpha=0.5)


def test_cvar_gradient_at_fixed_tail_set() -> None:
    rng = np.random.default_rng(3)
    a = build_ansatz(LAYOUT, layers=2)
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    for alpha in (0.05, 0.3):
        pr = make_engine("statevector").prepare(a, cost, objective=CVaR(alpha=alpha))
        th = rng.normal(size=a.n_params)
        value, grad = pr.value_and_gradient(th)
        assert value == pytest.approx(float(pr.energies(th[None])[0]), abs=1e-12)
        # CVaR is piecewise smooth: a small step keeps the tail set, so differences agree
        np.testing.assert_allclose(grad, central_difference(pr.energies, th, 1e-6), atol=1e-6)
        # and it is the expectation gradient of the reweighted diagonal
        d, offset = cvar_reweighted(pr.probabilities(th), cost, alpha)
        rew = make_engine("statevector").prepare(a, DiagonalCost(d))
        np.testing.assert_allclose(grad, rew.gradient(th), atol=1e-12)
        assert rew.energies(th[None])[0] + offset == pytest.approx(value, abs=1e-12)


def test_cvar_reweighted_by_hand() -> None:
    cost = DiagonalCost(np.array([-1.0, 4.0, -3.0, 2.0]))
    d, jb = cvar_reweighted(np.array([0.2, 0.4, 0.1, 0.3]), cost, 0.25)
    # tail: all of state 2, boundary state 0 (J=-1): D_2 = (-3 - -1) / 0.25
    assert jb == -1.0 and d.tolist() == pytest.approx([0.0, 0.0, -8.0, 0.0])


def test_gradient_optimizers_count_exactly() -> None:
    rng = np.random.default_rng(4)
    a = build_ansatz(LAYOUT, layers=1)
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    x0 = rng.normal(0, 0.1, size=a.n_params)
    eng = make_engine("statevector")
    adam = make_optimizer("adam-adjoint", {"iterations": 12})
    pr = eng.prepare(a, cost)
    res = adam.minimize(pr.energies, x0, rng=rng)  # the bound method finds its problem
    assert res.n_evaluations == pr.n_evaluations == 13 == evaluation_budget(adam)
    assert res.n_gradients == pr.n_gradients == 12 and len(res.cost_trace) == 13
    assert res.fun == pytest.approx(float(pr.energies(res.x_array[None])[0]))
    assert res.fun < res.cost_trace[0]
    lb = make_optimizer("lbfgs-adjoint", {"iterations": 9})
    pr = eng.prepare(a, cost)
    res = lb.minimize(pr, x0, rng=rng)
    assert res.n_evaluations == pr.n_evaluations <= 9 and res.n_gradients == res.n_evaluations
    assert res.fun == pytest.approx(float(eng.prepare(a, cost).energies(res.x_array[None])[0]))
    shift = make_optimizer("adam-shift", {"iterations": 3})
    pr = make_engine("qiskit").prepare(a, cost)
    res = shift.minimize(pr.energies, x0, rng=rng)
    assert res.n_evaluations == pr.n_evaluations == 3 * (2 * a.n_params + 1) + 1
    with pytest.raises(ConfigError, match="simulator-only"):
        adam.minimize(pr.energies, x0, rng=rng)


def test_adam_adjoint_drives_the_alpha_schedule() -> None:
    rng = np.random.default_rng(5)
    a = build_ansatz(LAYOUT, layers=1)
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    adam = make_optimizer("adam-adjoint", {"iterations": 10})
    budget = evaluation_budget(adam)
    assert budget == 11
    obj = CVaR(alpha=0.5, final_alpha=0.05).with_horizon(budget - 1)
    pr = make_engine("statevector").prepare(a, cost, objective=obj)
    adam.minimize(pr, rng.normal(0, 0.1, size=a.n_params), rng=rng)
    assert pr.n_evaluations == 11 and pr.alpha == pytest.approx(0.05)
