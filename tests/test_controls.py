"""The random controls at three budgets: exact best-of-N law, the record, and the planner's use."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.planners.hqc.objective.controls import (
    BUDGETS,
    best_of_draws,
    control_record,
    min_rank_probabilities,
)
from hqcnbv.world import load_scene


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 5), st.integers(0, 3))
def test_min_rank_law_equals_brute_force_over_every_draw(u: int, n: int) -> None:
    counts = np.zeros(u)
    for draw in itertools.product(range(u), repeat=n):
        counts[min(draw) if draw else 0] += 1
    np.testing.assert_allclose(min_rank_probabilities(u, n), counts / counts.sum(), atol=1e-12)


@pytest.mark.parametrize(("u", "n"), [(7, 1), (7, 3), (50, 40), (784, 1024)])
def test_inversion_gives_each_rank_with_its_probability(u: int, n: int) -> None:
    grid = (np.arange(20_000) + 0.5) / 20_000  # v quantiles: frequencies converge as 1/G
    ranks = np.array([best_of_draws(u, n, float(v)) for v in grid])
    freq = np.bincount(ranks, minlength=u) / grid.size
    np.testing.assert_allclose(freq, min_rank_probabilities(u, n), atol=2e-4 * (1 + u / 50))


def test_record_on_a_hand_made_cost() -> None:
    j = np.array([5.0, 1.0, 1.0, 3.0, 0.0, 9.0])
    used = np.array([0, 1, 2, 3])  # code 4 (the global minimum) names no candidate
    rec = control_record(j, used, 3, shots=2, evaluations=3, draws_per_evaluation_time=10,
                         rng=np.random.default_rng(0))
    assert rec["n_used"] == 4 and rec["n_evaluations"] == 3
    assert rec["draws"] == {"samples": 2, "evaluations": 6, "time": 30}
    # the decision (code 3, J = 3) against the used codes' minimum 1 and spread 4
    assert rec["decision"] == {"hit": False, "regret": 2.0, "regret_norm": 0.5}
    for b, n in rec["draws"].items():
        assert rec[b]["p_hit"] == pytest.approx(1 - (1 - 2 / 4) ** n)  # two codes at J = 1
        assert rec[b]["regret"] >= 0.0
    assert set(BUDGETS) <= set(rec)


def test_controls_are_recorded_and_leave_the_decisions_unchanged(
        monkeypatch: pytest.MonkeyPatch) -> None:
    scene = load_scene("S1")
    opts = {"formulation": "objective", "iterations": 5}
    a = explore(scene, make_planner("hqc", opts), max_views=5, seed=3)
    b = explore(scene, make_planner("hqc", {**opts, "objective": {
        "draws_per_evaluation_time": 7}}), max_views=5, seed=3)
    steps = [v.diagnostics for v in a.views[1:]]
    assert steps and all("controls" in d for d in steps)
    for d in steps:
        c = d["controls"]
        assert c["n_evaluations"] == d["solve"]["n_evaluations"] > 0
        assert c["draws"]["evaluations"] == c["n_evaluations"] * 1024  # the default shots
        assert c["draws"]["time"] == c["n_evaluations"] * 32768
        assert 0.0 <= c["samples"]["p_hit"] <= c["evaluations"]["p_hit"] <= 1.0
    # the controls draw from their own generator: another count changes the record only
    assert [(v.x, v.y, v.theta) for v in a.views] == [(v.x, v.y, v.theta) for v in b.views]
    assert [v.diagnostics["controls"]["draws"]["time"] for v in b.views[1:]] == [
        v.diagnostics["controls"]["n_evaluations"] * 7 for v in b.views[1:]]
    again = explore(scene, make_planner("hqc", opts), max_views=5, seed=3)
    assert [v.diagnostics["controls"] for v in again.views[1:]] == [
        d["controls"] for d in steps]
    # the same episode with no control record at all: the planner's stream is untouched
    import hqcnbv.planners.hqc.objective.step as step_module

    monkeypatch.setattr(step_module, "step_controls", lambda *a, **k: {})
    bare = explore(scene, make_planner("hqc", opts), max_views=5, seed=3)
    assert [(v.x, v.y, v.theta) for v in bare.views] == [(v.x, v.y, v.theta) for v in a.views]
    # each step's start parameters are the planner's draws: same stream, same optimum value
    assert [v.diagnostics["solve"]["final_objective"] for v in bare.views[1:]] == [
        d["solve"]["final_objective"] for d in steps]


def test_random_shots_draws_only_used_codes() -> None:
    planner = make_planner("hqc", {"formulation": "objective",
                                   "objective": {"solver": "random-shots"}, "shots": 4})
    ep = explore(load_scene("S2"), planner, max_views=8, seed=1)
    steps = [v.diagnostics for v in ep.views[1:] if "decision" in v.diagnostics]
    assert steps
    for d in steps:
        assert d["decision"]["used"] is True
        assert d["solve"]["n_pool"] == d["n_used"]
        # the arms that run no circuit are compared at the circuit's evaluation budget
        assert d["controls"]["n_evaluations"] > 0
