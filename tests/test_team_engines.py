"""The team circuit on Aer's matrix_product_state method (``aer-mps``): the table-free pieces
(pair terms, moments, QAOA's pairwise cost layer) against the joint table, sampled energies
against the statevector engine's exact ones, the truncation read from Aer's log against the
true fidelity, a run beyond the table's cap, the options' checks, and the compiled depth."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from qiskit.quantum_info import Statevector

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import active_limits, use_limits
from hqcnbv.planners.team import CircuitOptions, SyntheticSpec, TeamCost, synthetic_instance
from hqcnbv.planners.team.circuit import circuit_problem, mps_problem, solve_circuit
from hqcnbv.planners.team.cost import MAX_TABLE_QUBITS, index_assignment
from hqcnbv.planners.team.hqcteam import TeamCircuitOptions, TeamCircuitPlanner
from hqcnbv.planners.team.phases import phase_terms, team_moments, team_qaoa
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines.aer_mps import MPSEngine, MPSOptions, parse_mps_log
from hqcnbv.quantum.engines.statevector import StatevectorEngine
from hqcnbv.quantum.objectives import CVaR, Expectation
from hqcnbv.quantum.optimizers import make_optimizer


def _instance(k: int, b: int, seed: int = 0) -> TeamCost:
    return synthetic_instance(SyntheticSpec(n_robots=k, bits=b), np.random.default_rng(seed))


def test_pair_terms_and_moments_are_the_tables() -> None:
    cost = _instance(3, 4, seed=1)
    table = cost.table()
    idx = np.arange(table.size)
    a = index_assignment(idx, cost.n_robots, cost.bits)
    total = np.zeros_like(table)
    for robots, f in phase_terms(cost):
        k = sum(a[:, r] << (cost.bits * n) for n, r in enumerate(robots))
        total += f[k]
    np.testing.assert_allclose(total, table, atol=1e-12)
    mean, std = team_moments(cost)
    assert mean == pytest.approx(float(table.mean()), abs=1e-12)
    assert std == pytest.approx(float(table.std()), rel=1e-12)


@pytest.mark.parametrize("k,b", [(2, 5), (3, 3)])
def test_pairwise_qaoa_is_the_statevector_engines_qaoa(k: int, b: int) -> None:
    cost = _instance(k, b)
    theta = np.array([0.9, 0.35, 0.5, 0.2])
    _, prepared, _, _ = circuit_problem(cost, CircuitOptions(ansatz="qaoa", layers=2),
                                        np.random.default_rng(0))
    want = np.asarray(prepared.probabilities(theta))
    got = Statevector(team_qaoa(cost, 2).bind(theta)).probabilities()
    np.testing.assert_allclose(got, want, atol=1e-10)
    other = Statevector(team_qaoa(cost, 2).bind(theta + 0.3)).probabilities()
    assert np.abs(other - want).max() > 1e-3  # the comparison can fail


def _sampling_tolerance(p: np.ndarray, values: np.ndarray, alpha: float, shots: int) -> float:
    """Five standard errors of the sampled CVaR_alpha (the mean at alpha 1) of ``shots``
    outcomes of the distribution ``p`` over ``values`` (asymptotic variance of the
    empirical CVaR: tail variance plus the quantile term, over ``alpha shots``)."""
    order = np.argsort(values, kind="stable")
    v, q = values[order], p[order]
    c = np.cumsum(q)
    tail = np.clip(np.minimum(c, alpha) - np.concatenate(([0.0], np.minimum(c, alpha)[:-1])),
                   0.0, None)
    cv = float(tail @ v) / alpha
    var_t = float(tail @ (v - cv) ** 2) / alpha
    quant = float(v[np.searchsorted(c, alpha - 1e-12)])
    var = (var_t + (1.0 - alpha) * (quant - cv) ** 2) / (alpha * shots)
    return 5.0 * float(np.sqrt(var)) + 1e-9


@pytest.mark.parametrize("ansatz", ["registers", "qaoa"])
@pytest.mark.parametrize("alpha", [None, 0.25])
def test_mps_energies_agree_with_the_statevector_engines_exact_ones(ansatz: str,
                                                                    alpha: float | None) -> None:
    cost = _instance(2, 5, seed=2)
    o = CircuitOptions(ansatz=ansatz, layers=2, cvar_alpha=alpha)
    shots = 8192
    _, problem, start, unit = mps_problem(cost, o, np.random.default_rng(3),
                                          MPSEngine(MPSOptions(shots=shots)))
    # the statevector engine on the same unit scale (the MPS path's bounds, not the table's)
    table = (cost.table() - unit.offset) / unit.scale
    ansatz_sv, _, _, _ = circuit_problem(cost, o, np.random.default_rng(3))
    objective = Expectation() if alpha is None else CVaR(alpha=alpha)
    sv = StatevectorEngine().prepare(ansatz_sv, DiagonalCost(table), objective=objective)
    rng = np.random.default_rng(4)
    thetas = [start, start + rng.normal(0.0, 0.4, start.shape)]
    exact = [float(sv.energies(t[None, :])[0]) for t in thetas]
    for t, e in zip(thetas, exact, strict=True):
        got = float(problem.energies(t[None, :])[0])
        p = np.asarray(sv.probabilities(t))
        tol = _sampling_tolerance(p, table, 1.0 if alpha is None else alpha, shots)
        assert abs(got - e) <= tol, (got, e, tol)
    # the two parameter sets are told apart: a wrong circuit would not pass
    p0 = np.asarray(sv.probabilities(thetas[0]))
    assert abs(exact[1] - exact[0]) > _sampling_tolerance(p0, table, alpha or 1.0, shots)
    assert problem.n_evaluations == 2


def test_truncation_is_read_from_aers_log() -> None:
    from qiskit_aer import AerSimulator

    from hqcnbv.quantum.engines import aer_mps

    cost = _instance(2, 5, seed=5)
    o = CircuitOptions(layers=2)
    theta = np.random.default_rng(6).uniform(-np.pi, np.pi, 2 * cost.n_qubits * 2)
    exact_probs = None
    for cap in (None, 4):
        _, problem, _, _ = mps_problem(cost, o, np.random.default_rng(7), MPSEngine(
            MPSOptions(shots=64, max_bond_dimension=cap)))
        problem.outcomes(theta[None, :], 64, log=True)
        tr = problem.last_truncation
        assert tr is not None
        if cap is None:
            assert tr.discarded_weight < 1e-10 and tr.fidelity_estimate > 1.0 - 1e-10
            assert tr.largest_bond == 32  # 2^(n/2), exact
            exact_probs = problem
        else:
            assert tr.largest_bond <= cap and tr.n_truncations > 0
            assert tr.discarded_weight > 1e-2 and tr.fidelity_estimate < 0.99
            # the estimate tracks the truncated state's true fidelity
            qc = problem.ansatz.circuit.assign_parameters(theta)
            exact = Statevector(qc).data
            qc.save_statevector()
            sim = AerSimulator(method="matrix_product_state", mps_log_data=True,
                               matrix_product_state_max_bond_dimension=cap)
            res = sim.run(qc).result()
            fid = abs(np.vdot(exact, np.asarray(res.data(0)["statevector"]))) ** 2
            again = parse_mps_log(aer_mps._new_log(res.results[0].metadata["MPS_log_data"]))
            assert again.discarded_weight == pytest.approx(tr.discarded_weight, rel=1e-6)
            assert abs(again.fidelity_estimate - fid) < 0.15 and fid < 0.99
    assert exact_probs is not None


def test_a_register_circuit_beyond_the_table_runs_on_mps(monkeypatch: pytest.MonkeyPatch
                                                          ) -> None:
    cost = _instance(4, 7, seed=8)
    assert cost.n_qubits == 28 > MAX_TABLE_QUBITS

    def no_table(*args: object, **kw: object) -> None:
        raise AssertionError("the joint table was built")

    monkeypatch.setattr(TeamCost, "table", no_table)
    with use_limits(dataclasses.replace(active_limits(), max_qubits=28)):
        sol = solve_circuit(cost, np.random.default_rng(9),
                            options=CircuitOptions(optimizer="spsa", shots=64),
                            engine=MPSEngine(MPSOptions(shots=64, max_bond_dimension=4)),
                            optimizer=make_optimizer("spsa", {"iterations": 1,
                                                              "calibration_steps": 1}))
    assert len(sol.assignment) == 4
    assert all(0 <= c < cost.n_codes for c in sol.assignment)
    assert sol.cost == pytest.approx(float(cost.evaluate(sol.assignment)))
    d = sol.diagnostics
    assert d["n_energy_evaluations"] == 6 and d["p_optimum"] is None
    mps = d["mps"]
    assert mps["max_bond_dimension"] == 4 and 1 <= mps["largest_bond"] <= 4
    assert mps["discarded_weight"] > 0.0 and 0.0 < mps["fidelity_estimate"] < 1.0


def test_the_statevector_engine_refuses_beyond_the_table() -> None:
    cost = _instance(5, 5)
    with pytest.raises(ConfigError, match="aer-mps"):
        circuit_problem(cost, CircuitOptions(), np.random.default_rng(0))


def test_mps_options_are_checked() -> None:
    with pytest.raises(ConfigError) as e:
        TeamCircuitOptions(engine="aer-mps")  # adam-adjoint needs adjoint gradients
    assert e.value.field == "optimizer"
    with pytest.raises(ConfigError) as e:
        TeamCircuitOptions(mps_max_bond_dimension=8)  # statevector engine
    assert e.value.field == "mps_max_bond_dimension"
    with pytest.raises(ConfigError) as e:
        TeamCircuitOptions(engine="aer-mps", optimizer="spsa", mps_truncation_threshold=0.0)
    assert e.value.field == "mps_truncation_threshold"
    with pytest.raises(ConfigError) as e:
        TeamCircuitOptions(engine="aer-mps", optimizer="spsa", mps_max_bond_dimension=0)
    assert e.value.field == "mps_max_bond_dimension"
    with pytest.raises(ConfigError):
        TeamCircuitOptions(engine="mps")
    with pytest.raises(ConfigError):
        MPSOptions(shots=0)
    o = TeamCircuitOptions(engine="aer-mps", optimizer="cobyla", mps_max_bond_dimension=16,
                           mps_truncation_threshold=1e-8, shots=128)
    assert TeamCircuitOptions.from_dict(o.to_dict()) == o
    assert o.mps_options() == MPSOptions(shots=128, truncation_threshold=1e-8,
                                         max_bond_dimension=16)
    with pytest.raises(ConfigError):
        TeamCircuitOptions.from_dict({**o.to_dict(), "bond_dimension": 4})
    planner = TeamCircuitPlanner(o)
    assert isinstance(planner.engine, MPSEngine) and planner.engine.options == o.mps_options()
    with pytest.raises(ConfigError, match="registers"):
        mps_problem(_instance(2, 7), CircuitOptions(ansatz="qaoa"), np.random.default_rng(0),
                    MPSEngine())


def test_compiled_depths_on_fake_torino() -> None:
    pytest.importorskip("qiskit_ibm_runtime")
    from hqcnbv.planners.team.depth import team_circuit_depths

    cost = _instance(2, 4)
    out = team_circuit_depths(cost, full_diagonal=True)
    assert set(out) == {"registers", "qaoa", "qaoa-full-diagonal"}
    for counts in out.values():
        assert all(isinstance(v, int) and v > 0 for v in counts.values())
        assert counts["gates"] > counts["two_qubit_gates"]
    # K = 2: the one pair term is the whole diagonal
    assert out["qaoa"] == out["qaoa-full-diagonal"]
    # the register ansatz's CNOTs are at least its logical ones (routing only adds)
    from hqcnbv.quantum.registers import build_register_ansatz
    from hqcnbv.quantum.uniform_registers import uniform_layout

    reg = build_register_ansatz(uniform_layout(2, 4), entanglers="inter", layers=2)
    assert out["registers"]["two_qubit_gates"] >= reg.circuit.count_ops()["cx"]


def test_qaoa_on_mps_is_refused_beyond_two_robots() -> None:
    with pytest.raises(ConfigError, match="registers") as e:
        mps_problem(_instance(3, 4), CircuitOptions(ansatz="qaoa"), np.random.default_rng(0),
                    MPSEngine())
    assert e.value.field == "ansatz"


@pytest.mark.filterwarnings("ignore:.*MAXFUN")  # scipy: a 2-iteration budget is below its own
def test_the_round_record_holds_the_truncation() -> None:
    from hqcnbv.loop import explore_team
    from hqcnbv.world import load_scene

    planner = TeamCircuitPlanner(TeamCircuitOptions(
        engine="aer-mps", optimizer="cobyla", iterations=2, shots=128,
        mps_max_bond_dimension=4))
    ep = explore_team(load_scene("S4", resolution=0.5), planner, robots=2, max_views=2, seed=0)
    assert ep.team is not None and len(ep.team.rounds) == 2
    d = ep.team.rounds[1].diagnostics
    assert d["solver"] == "cvar-vqe" and d["n_qubits"] == 10 and d["reference"] == "exact"
    assert d["cost"] >= d["reference_cost"] - 1e-12
    mps = d["solver_diagnostics"]["mps"]
    assert mps["max_bond_dimension"] == 4 and mps["shots"] == 128
    assert 1 <= mps["largest_bond"] <= 4 and 0.0 < mps["fidelity_estimate"] <= 1.0
    assert d["solver_diagnostics"]["n_energy_evaluations"] == 7  # cobyla: 3 x 2 + 1


def test_the_hqc_team_formulation_runs_on_aer_mps_with_its_truncation_recorded() -> None:
    """``hqc --formulation team --engine aer-mps``: the planner's circuit is the MPS engine,
    ``engine_options`` are its truncation options, and every round records the truncation."""
    from hqcnbv.loop import explore_team
    from hqcnbv.planners import make_planner
    from hqcnbv.world.scene import load_scene

    opts = {"formulation": "team", "engine": "aer-mps", "iterations": 2, "shots": 64,
            "engine_options": {"max_bond_dimension": 4},
            "team": {"position_bits": 2, "heading_bits": 2}}
    planner = make_planner("hqc", opts)
    ep = explore_team(load_scene("S1"), planner, robots=2, max_views=2, seed=0).to_dict()
    mps = ep["team"]["rounds"][1]["diagnostics"]["solver_diagnostics"]["mps"]
    assert mps["max_bond_dimension"] == 4 and mps["largest_bond"] <= 4
    assert 0.0 < mps["fidelity_estimate"] <= 1.0
    with pytest.raises(ConfigError, match="engine_options.max_bond_dimension"):
        make_planner("hqc", {**opts, "engine_options": {"max_bond_dimension": 0}})
    with pytest.raises(ConfigError, match="unknown engine 'aer-mps'"):
        make_planner("hqc", {"formulation": "objective", "engine": "aer-mps"})
