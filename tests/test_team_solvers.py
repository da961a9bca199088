"""Team solvers: exact against brute force, CP-SAT against exact, the heuristics' feasibility,
exact costs and evaluation counts, determinism, and QAOA's one-pass diagonal phase against
Qiskit's Statevector."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from qiskit.quantum_info import Statevector

from hqcnbv.planners.team import (
    AnnealOptions,
    CircuitOptions,
    CpSatOptions,
    SyntheticSpec,
    TeamCost,
    solve_anneal,
    solve_burgard,
    solve_circuit,
    solve_cpsat,
    solve_exact,
    solve_random,
    synthetic_instance,
)
from hqcnbv.planners.team.circuit import circuit_problem


def _instance(k: int, b: int, seed: int, n_used: int | None = None) -> TeamCost:
    return synthetic_instance(SyntheticSpec(n_robots=k, bits=b, n_used=n_used),
                              np.random.default_rng(seed))


def _brute(cost: TeamCost) -> tuple[tuple[int, ...], float]:
    best, best_x = np.inf, ()
    for x in itertools.product(range(cost.n_codes), repeat=cost.n_robots):
        j = float(cost.evaluate(x))
        if j < best - 1e-12:
            best, best_x = j, x
    return best_x, best


def _feasible(cost: TeamCost, x: tuple[int, ...]) -> bool:
    assert cost.used is not None
    return len(x) == cost.n_robots and all(cost.used[i, c] for i, c in enumerate(x))


@pytest.mark.parametrize(("k", "b", "seed"), [(1, 3, 0), (2, 3, 1), (3, 2, 2), (3, 3, 3),
                                              (4, 2, 4)])
def test_exact_equals_brute_force(k: int, b: int, seed: int) -> None:
    cost = _instance(k, b, seed)
    sol = solve_exact(cost)
    x, j = _brute(cost)
    assert sol.cost == pytest.approx(j, abs=1e-12)
    assert float(cost.evaluate(sol.assignment)) == sol.cost
    assert sol.assignment == x  # ties: the lowest index, as the brute force's first
    assert sol.n_evaluations == cost.n_assignments and sol.optimal and sol.gap == 0.0
    assert solve_exact(cost).to_dict() == sol.to_dict()


@pytest.mark.parametrize(("k", "b", "seed"), [(2, 3, 5), (3, 3, 6), (3, 4, 7)])
def test_cpsat_equals_exact(k: int, b: int, seed: int) -> None:
    cost = _instance(k, b, seed, n_used=(1 << b) - 2)
    ex = solve_exact(cost)
    cp = solve_cpsat(cost, options=CpSatOptions(max_deterministic_time=50.0))
    assert cp.optimal and _feasible(cost, cp.assignment)
    assert cp.cost == pytest.approx(ex.cost, abs=1e-9)
    assert cp.bound is not None and cp.bound <= ex.cost + 1e-12
    assert cp.gap is not None and cp.gap < 1e-3
    again = solve_cpsat(cost, options=CpSatOptions(max_deterministic_time=50.0))
    assert again.assignment == cp.assignment


def test_cpsat_count_limit_reports_bound() -> None:
    cost = _instance(4, 5, 8)
    cp = solve_cpsat(cost, options=CpSatOptions(max_deterministic_time=0.05))
    assert _feasible(cost, cp.assignment)
    assert cp.bound is not None and cp.bound <= cp.cost
    assert cp.diagnostics["deterministic_time"] <= 0.05 * 1.5 + 0.05


def test_heuristics_feasible_exact_costs_and_counts() -> None:
    cost = _instance(3, 4, 9, n_used=13)
    opt = solve_exact(cost).cost
    rng = np.random.default_rng(np.random.SeedSequence(11).spawn(1)[0])
    an = solve_anneal(cost, rng, options=AnnealOptions(steps=3000, restarts=2))
    bu = solve_burgard(cost)
    ra = solve_random(cost, 777, rng, chunk=100)
    for sol in (an, bu, ra):
        assert _feasible(cost, sol.assignment)
        assert sol.cost == float(cost.evaluate(sol.assignment))
        assert sol.cost >= opt - 1e-12
    assert an.n_evaluations == 2 * 3001
    assert bu.n_evaluations == 13 * (3 + 2 + 1)
    assert ra.n_evaluations == 777
    assert an.cost == pytest.approx(opt, abs=1e-9)  # annealing finds the optimum here


def test_random_uses_only_used_codes_and_is_seeded() -> None:
    cost = _instance(2, 3, 10, n_used=3)
    a = solve_random(cost, 50, np.random.default_rng(1))
    b = solve_random(cost, 50, np.random.default_rng(1))
    assert a.to_dict() == b.to_dict()
    assert max(a.assignment) < 3
    c1 = solve_anneal(cost, np.random.default_rng(2), options=AnnealOptions(steps=200))
    c2 = solve_anneal(cost, np.random.default_rng(2), options=AnnealOptions(steps=200))
    assert c1.to_dict() == c2.to_dict()


def test_burgard_is_sequential_greedy() -> None:
    # one robot alone: its own argmin
    cost = _instance(1, 3, 12)
    assert solve_burgard(cost).assignment == (int(np.argmin(cost.u[0])),)
    cost = _instance(3, 3, 13)
    sol = solve_burgard(cost)
    first = sol.diagnostics["order"][0]
    assert sol.assignment[first] == int(np.argmin(cost.u[first]))
    assert cost.u[first].min() == cost.u.min()


@pytest.mark.parametrize("ansatz", ["registers", "qaoa"])
def test_circuit_solvers_feasible_and_seeded(ansatz: str) -> None:
    cost = _instance(2, 4, 14)
    o = CircuitOptions(ansatz=ansatz, layers=2, iterations=5, shots=64)
    a = solve_circuit(cost, np.random.default_rng(3), options=o)
    b = solve_circuit(cost, np.random.default_rng(3), options=o)
    assert a.to_dict() == b.to_dict()
    assert a.cost == float(cost.evaluate(a.assignment))
    assert a.n_evaluations == 64
    assert a.diagnostics["n_energy_evaluations"] == 5 + 1  # adam-adjoint: iterations + 1
    assert a.diagnostics["cost_evaluations"] == 7 * 64
    assert a.cost >= solve_exact(cost).cost


def test_qaoa_diagonal_phase_equals_qiskit_statevector() -> None:
    cost = _instance(2, 3, 15)
    rng = np.random.default_rng(4)
    ansatz, prepared, _, unit = circuit_problem(cost, CircuitOptions(ansatz="qaoa", layers=2),
                                                rng)
    theta = rng.normal(size=(2, ansatz.n_params))
    states = prepared.states(theta)
    for t, psi in zip(theta, states, strict=True):
        ref = Statevector(ansatz.circuit.assign_parameters(t))
        assert abs(abs(np.vdot(ref.data, psi)) - 1.0) < 1e-10
    # the cost layer's diagonal is the joint table in register order
    assert np.allclose(unit.values * np.ptp(cost.table()) + cost.table().min(), cost.table())


def test_register_ansatz_has_inter_register_entanglers() -> None:
    cost = _instance(3, 4, 16)
    ansatz, _, _, _ = circuit_problem(cost, CircuitOptions(), np.random.default_rng(0))
    pairs = [p for blk in ansatz.blocks if blk.kind == "cx" for p in blk.pairs]
    across = [(c, t) for c, t in pairs if c // 4 != t // 4]
    assert across and all(abs(c // 4 - t // 4) == 1 for c, t in across)
