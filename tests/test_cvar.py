"""CVaR_alpha (Barkoutsos et al. 2020): hand-computed cases, shots vs exact, the schedule."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.ansatz import build_ansatz
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.objectives import (
    CVaR,
    Expectation,
    cvar,
    cvar_of_outcomes,
    empirical_distribution,
    make_objective,
    tail_weights,
)

# J by index and p: sorted by J the states are 2 (J=-3, p=.1), 0 (J=-1, p=.2), 3 (J=2, p=.3),
# 1 (J=4, p=.4)
J = DiagonalCost(np.array([-1.0, 4.0, -3.0, 2.0]))
P = np.array([0.2, 0.4, 0.1, 0.3])


def test_cvar_by_hand_with_fractional_boundary() -> None:
    # alpha = 0.25: all of state 2 (0.1) and 0.15 of state 0's 0.2
    assert cvar(P, J, 0.25) == pytest.approx((0.1 * -3 + 0.15 * -1) / 0.25)  # -1.8
    assert cvar(P, J, 0.25) == pytest.approx(-1.8)
    # alpha = 0.1: exactly state 2 (boundary at a state's edge)
    assert cvar(P, J, 0.1) == pytest.approx(-3.0)
    # alpha = 0.05: half of state 2 -> still its J
    assert cvar(P, J, 0.05) == pytest.approx(-3.0)
    # alpha = 0.5: 0.1*-3 + 0.2*-1 + 0.2*2 over 0.5
    assert cvar(P, J, 0.5) == pytest.approx((-0.3 - 0.2 + 0.4) / 0.5)
    # alpha = 1: the expectation
    assert cvar(P, J, 1.0) == pytest.approx(P @ J.values)
    w = tail_weights(P, J, 0.25)
    assert w.tolist() == pytest.approx([0.15, 0.0, 0.1, 0.0])


def test_cvar_from_shots_by_hand() -> None:
    # 10 shots: costs sorted -3, -1, -1, 2, 2, 2, 4, 4, 4, 4
    outcomes = np.array([2, 0, 0, 3, 3, 3, 1, 1, 1, 1])
    assert cvar_of_outcomes(outcomes, J, 0.25) == pytest.approx((-3 - 1 - 0.5) / 2.5)
    assert cvar_of_outcomes(outcomes, J, 0.3) == pytest.approx((-3 - 1 - 1) / 3)
    assert cvar_of_outcomes(outcomes, J, 1.0) == pytest.approx(np.mean(J.values[outcomes]))
    emp = empirical_distribution(outcomes, 4)
    for alpha in (0.05, 0.25, 0.3, 0.77, 1.0):
        assert cvar_of_outcomes(outcomes, J, alpha) == pytest.approx(cvar(emp, J, alpha))


@given(st.integers(0, 2**32 - 1), st.floats(0.01, 1.0))
def test_cvar_properties(seed: int, alpha: float) -> None:
    rng = np.random.default_rng(seed)
    cost = DiagonalCost(rng.integers(-3, 4, size=16).astype(float))  # many ties
    p = rng.dirichlet(np.ones(16) * 0.3)
    c = cvar(p, cost, alpha)
    assert cost.minimum - 1e-9 <= c <= p @ cost.values + 1e-9
    assert tail_weights(p, cost, alpha).sum() == pytest.approx(alpha)
    # independent of how the tied states are ordered: permute states with equal J
    perm = np.arange(16)
    for v in np.unique(cost.values):
        idx = np.flatnonzero(cost.values == v)
        perm[idx] = rng.permutation(idx)
    assert cvar(p[perm], cost, alpha) == pytest.approx(c)
    # monotone in alpha
    assert cvar(p, cost, min(1.0, alpha + 0.1)) >= c - 1e-9


@pytest.mark.parametrize("engine", ["statevector", "aer"])
def test_cvar_from_many_shots_matches_exact(engine: str) -> None:
    rng = np.random.default_rng(11)
    a = build_ansatz(QubitLayout.paper(3), layers=2)
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    th = rng.normal(size=(6, a.n_params))
    exact = make_engine("statevector").prepare(a, cost, objective=CVaR(alpha=0.1))
    shots = make_engine(engine, {"shots": 40000, "seed": 2}).prepare(
        a, cost, objective=CVaR(alpha=0.1))
    assert np.abs(shots.energies(th) - exact.energies(th)).max() < 0.06


def test_schedule_follows_the_evaluation_count() -> None:
    obj = CVaR(alpha=0.5, final_alpha=0.1, horizon=10)
    assert [obj.alpha_at(e) for e in (0, 5, 10, 20)] == pytest.approx([0.5, 0.3, 0.1, 0.1])
    geo = CVaR(alpha=0.5, final_alpha=0.05, horizon=10, schedule="geometric")
    assert geo.alpha_at(5) == pytest.approx(0.5 * 0.1 ** 0.5)
    with pytest.raises(ConfigError, match="horizon"):
        CVaR(alpha=0.5, final_alpha=0.1).alpha_at(0)
    assert CVaR(alpha=0.5, final_alpha=0.1).with_horizon(4).alpha_at(2) == pytest.approx(0.3)
    # the prepared problem uses alpha(n_evaluations) for a whole batch, then advances
    rng = np.random.default_rng(3)
    a = build_ansatz(QubitLayout.paper(3), layers=1)
    cost = DiagonalCost(rng.normal(size=1 << a.n_qubits))
    th = rng.normal(size=(3, a.n_params))
    pr = make_engine("statevector").prepare(a, cost, objective=obj)
    probs = pr.probabilities_batch(th)
    assert pr.alpha == 0.5
    assert pr.energies(th) == pytest.approx(cvar(probs, cost, 0.5))
    assert pr.n_evaluations == 3 and pr.alpha == pytest.approx(0.38)
    assert pr.energies(th) == pytest.approx(cvar(probs, cost, 0.38))
    assert pr.energies(th, alpha=1.0) == pytest.approx(probs @ cost.values)  # override
    assert pr.n_evaluations == 9


def test_objective_factory() -> None:
    assert isinstance(make_objective(None), Expectation)
    assert make_objective("cvar", {"alpha": 0.2}) == CVaR(alpha=0.2)
    assert make_objective({"name": "cvar", "alpha": 0.3}) == CVaR(alpha=0.3)
    assert make_objective(CVaR(alpha=0.4)) == CVaR(alpha=0.4)
    for bad in ({"alpha": 0.0}, {"alpha": 1.5}, {"final_alpha": -1}, {"horizon": 0},
                {"schedule": "cubic"}, {"beta": 1}):
        with pytest.raises(ConfigError):
            make_objective("cvar", bad)
    with pytest.raises(ConfigError):
        make_objective("median")
