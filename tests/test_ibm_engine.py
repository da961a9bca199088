"""The ``ibm`` device engine: compilation on fake backends, both local paths, mitigation, the
runtime path's job ids and the absence of credentials from every record."""

from __future__ import annotations

import json
import warnings
from typing import Any

import numpy as np
import pytest
from qiskit.quantum_info import SparsePauliOp, Statevector

pytest.importorskip("qiskit_ibm_runtime")

from hqcnbv.errors import ConfigError  # noqa: E402
from hqcnbv.quantum.ansatz import build_ansatz  # noqa: E402
from hqcnbv.quantum.encoding import QubitLayout  # noqa: E402
from hqcnbv.quantum.engines import make_engine  # noqa: E402
from hqcnbv.quantum.engines.ibm import IBMEngine, IBMOptions  # noqa: E402
from hqcnbv.quantum.engines.ibm.assignment import (  # noqa: E402
    apply_assignment,
    calibrated_matrices,
    measured_matrices,
    mitigate,
    nearest_probability,
    round_counts,
    total_variation,
)
from hqcnbv.quantum.engines.ibm.compiler import (  # noqa: E402
    compile_ansatz,
    compiled_energy,
    unsupported_operations,
)
from hqcnbv.quantum.engines.ibm.fast import REPORTED_TVD  # noqa: E402
from hqcnbv.quantum.engines.ibm.options import looks_like_secret  # noqa: E402
from hqcnbv.quantum.engines.statevector import StatevectorEngine  # noqa: E402

FAKE_TOKEN = "Zq3vN8xW2kLmP0aRtY7uI5oE1sD4fG6hJ9cB-_VbnMQe"  # 44 characters, like an API key


@pytest.fixture(scope="module")
def small() -> Any:
    """A 7-qubit, one-layer ansatz (the smallest layout) and a Hamiltonian with X, Y, Z."""
    ansatz = build_ansatz(QubitLayout.paper(3), variant="FA", layers=1)
    rng = np.random.default_rng(3)
    labels = ["".join(rng.choice(list("IXYZ"), ansatz.n_qubits)) for _ in range(10)]
    labels += ["Z" * ansatz.n_qubits, "X" * ansatz.n_qubits, "I" * ansatz.n_qubits]
    return ansatz, SparsePauliOp(labels, rng.normal(size=len(labels)))


@pytest.fixture(scope="module")
def paper() -> Any:
    return build_ansatz(QubitLayout.paper(4), variant="FA", layers=5)


@pytest.mark.parametrize("backend", ["fake_torino", "fake_sherbrooke"])
def test_every_compiled_operation_is_in_the_target(paper: Any, backend: str) -> None:
    engine = IBMEngine(IBMOptions(backend=backend, transpile_trials=1))
    compiled = engine.compile(paper)
    target = engine.backend.target
    for basis in ("Z" * 10, "X" * 10, "XYZXYZXYZY"):
        qc = compiled.measurement_circuit(basis)
        assert unsupported_operations(qc, target) == []
        assert qc.count_ops().get("measure") == 10
    assert compiled.two_qubit_gates == sum(compiled.gate_counts.get(g, 0)
                                           for g in ("cz", "ecr", "cx"))
    assert len(set(compiled.final_layout)) == 10
    # the check can fail: the logical circuit is not native (h, cx, rx, ry)
    assert unsupported_operations(paper.circuit, target)


def test_noiseless_compiled_energy_equals_the_logical_one(paper: Any) -> None:
    rng = np.random.default_rng(0)
    labels = ["".join(rng.choice(list("IXYZ"), 10)) for _ in range(14)] + ["Y" * 10]
    h = SparsePauliOp(labels, rng.normal(size=15))
    for backend in ("fake_torino", "fake_sherbrooke"):
        compiled = compile_ansatz(paper, IBMEngine(IBMOptions(backend=backend)).backend,
                                  optimization_level=3)
        for theta in rng.normal(0.0, 1.0, (2, paper.n_params)):
            logical = Statevector(paper.circuit.assign_parameters(theta)).expectation_value(h)
            assert compiled_energy(compiled, h, theta) == pytest.approx(float(np.real(logical)),
                                                                        abs=1e-9)


@pytest.mark.parametrize("path", ["fast", "faithful"])
def test_noiseless_paths_give_the_statevector_energy(small: Any, path: str) -> None:
    ansatz, h = small
    thetas = np.random.default_rng(1).normal(0.0, 1.0, (3, ansatz.n_params))
    want = StatevectorEngine().prepare(ansatz, h).energies(thetas)
    engine = IBMEngine(IBMOptions(path=path, noise_scale=0.0, shots=None, transpile_trials=1))
    prob = engine.prepare(ansatz, h)
    np.testing.assert_allclose(prob.energies(thetas), want, atol=1e-9)
    np.testing.assert_allclose(prob.probabilities(thetas[0]),
                               StatevectorEngine().prepare(ansatz, h).probabilities(thetas[0]),
                               atol=1e-9)


def test_fast_path_within_its_reported_distance_of_the_faithful_one(small: Any) -> None:
    ansatz, h = small
    engine = IBMEngine(IBMOptions(transpile_trials=1))
    fast, faithful = engine.device(ansatz, "fast"), engine.device(ansatz, "faithful")
    points = np.random.default_rng(2).normal(0.0, 0.7, (3, ansatz.n_params))
    bases = ["Z" * ansatz.n_qubits, "X" * ansatz.n_qubits]
    tv = total_variation(fast.distributions(points, bases, None, None),
                         faithful.exact(points, bases))
    assert tv.max() <= REPORTED_TVD[fast.model]
    # and the distance is a real comparison: the faithful path is noisy
    ideal = fast.ideal(points, bases)
    assert total_variation(ideal, faithful.exact(points, bases)).min() > 1e-3


def test_readout_mitigation_recovers_a_known_distribution() -> None:
    rng = np.random.default_rng(5)
    n = 4
    p = np.zeros(1 << n)
    p[[0, 5, 10, 15]] = [0.4, 0.3, 0.2, 0.1]
    backend = IBMEngine(IBMOptions()).backend
    mats = calibrated_matrices(backend.target, (0, 1, 2, 3))  # qubit 0: 17 % readout error
    assert mats[0, 1, 0] > 0.1
    measured = rng.multinomial(200_000, apply_assignment(p, mats)) / 200_000
    raw = float(total_variation(measured, p))
    fixed = float(total_variation(nearest_probability(mitigate(measured, mats)), p))
    assert raw > 0.1 and fixed < 0.01
    # a measured assignment matrix (shots of all-0 and all-1) is the calibrated one
    z = rng.multinomial(100_000, apply_assignment(np.eye(1 << n)[0], mats)) / 100_000
    o = rng.multinomial(100_000, apply_assignment(np.eye(1 << n)[-1], mats)) / 100_000
    np.testing.assert_allclose(measured_matrices(z, o), mats, atol=0.01)
    assert sum(round_counts(nearest_probability(mitigate(measured, mats)), 1000).values()) == 1000


def test_engine_mitigation_removes_the_readout_confusion(small: Any) -> None:
    ansatz, h = small
    theta = np.random.default_rng(4).normal(0.0, 1.0, ansatz.n_params)
    plain = IBMEngine(IBMOptions(shots=None, fast_model="global", transpile_trials=1))
    mitig = IBMEngine(IBMOptions(shots=None, fast_model="global", mitigation="readout",
                                 transpile_trials=1))
    fast = plain.device(ansatz, "fast")
    depolarised = (fast.fidelity * fast.ideal(theta[None], ["Z" * 7])[0, 0]
                   + (1.0 - fast.fidelity) / 128)
    np.testing.assert_allclose(mitig.prepare(ansatz, h).probabilities(theta), depolarised,
                               atol=1e-9)
    assert total_variation(plain.prepare(ansatz, h).probabilities(theta), depolarised) > 1e-3
    # a measured assignment (all-0 and all-1 shots on the path) is the calibrated one
    for path in ("fast", "faithful"):
        measured = IBMEngine(IBMOptions(path=path, mitigation="readout", assignment="measured",
                                        calibration_shots=20_000, transpile_trials=1))
        np.testing.assert_allclose(measured.mitigation_matrices(ansatz),
                                   plain.readout_matrices(plain.compile(ansatz)), atol=0.015)


def test_compiled_once_batched_and_deterministic(small: Any, monkeypatch: Any) -> None:
    from hqcnbv.quantum.engines.ibm import compiler

    ansatz, h = small
    calls = []
    real = compiler.compile_ansatz
    monkeypatch.setattr(compiler, "compile_ansatz",
                        lambda *a, **k: calls.append(1) or real(*a, **k))
    engine = make_engine("ibm", {"seed": 3, "transpile_trials": 2})
    thetas = np.random.default_rng(0).normal(0.0, 1.0, (4, ansatz.n_params))
    first = engine.prepare(ansatz, h).energies(thetas)
    prob = engine.prepare(ansatz, h)
    runs = prob.device.n_runs
    np.testing.assert_array_equal(prob.energies(thetas), first)  # same seed, same draws
    assert len(calls) == 2  # two trials, once for both prepares
    assert prob.device.n_runs - runs == 4 * len(prob.groups)  # one batch of every group
    assert prob.n_evaluations == 4


def test_diagonal_cost_is_looked_up(small: Any) -> None:
    diagonal = pytest.importorskip("hqcnbv.quantum.diagonal")
    objectives = pytest.importorskip("hqcnbv.quantum.objectives")
    ansatz, _ = small
    cost = diagonal.DiagonalCost(np.random.default_rng(6).normal(size=128))
    thetas = np.random.default_rng(7).normal(0.0, 1.0, (2, ansatz.n_params))
    p = StatevectorEngine().prepare(ansatz, cost).probabilities_batch(thetas)
    exact = IBMEngine(IBMOptions(noise_scale=0.0, shots=None, transpile_trials=1))
    np.testing.assert_allclose(exact.prepare(ansatz, cost).energies(thetas), p @ cost.values,
                               atol=1e-9)
    cvar = exact.prepare(ansatz, cost, objective=objectives.CVaR(alpha=0.2))
    np.testing.assert_allclose(cvar.energies(thetas), objectives.cvar(p, cost, 0.2), atol=1e-9)
    sampled = IBMEngine(IBMOptions(shots=256, seed=1, transpile_trials=1)).prepare(ansatz, cost)
    e = sampled.energies(thetas)
    assert np.all(e >= cost.minimum) and np.all(e <= cost.values.max())
    assert sampled.info()["measurement_groups"] == 1


def _strings(obj: Any) -> list[str]:
    if isinstance(obj, str):
        return [obj]
    if isinstance(obj, dict):
        return [s for k, v in obj.items() for s in _strings(k) + _strings(v)]
    if isinstance(obj, list | tuple):
        return [s for v in obj for s in _strings(v)]
    return []


def test_no_credentials_in_any_record(tmp_path: Any, monkeypatch: Any) -> None:
    from hqcnbv.loop import explore
    from hqcnbv.planners import make_planner
    from hqcnbv.world import load_scene

    monkeypatch.setenv("QISKIT_IBM_TOKEN", FAKE_TOKEN)
    monkeypatch.setenv("QISKIT_IBM_CHANNEL", "ibm_quantum_platform")
    planner = make_planner("hqc", {"engine": "ibm", "iterations": 3, "shots": 64,
                                   "engine_options": {"backend": "fake_torino", "shots": 64,
                                                      "transpile_trials": 1}})
    episode = explore(load_scene("S1"), planner, max_views=2, seed=0)
    path = tmp_path / "episode.json"
    episode.save(path)
    text = path.read_text()
    record = json.loads(text)
    info = record["views"][1]["diagnostics"]["engine_info"]
    assert info["backend"]["name"] == "fake_torino" and info["two_qubit_gates"] > 0
    assert info["shots"] == 64 and len(info["layout"]["final"]) == 10
    assert FAKE_TOKEN not in text
    assert not [s for s in _strings(record) if looks_like_secret(s)]
    # credentials are refused as options
    for bad in ({"account": FAKE_TOKEN}, {"backend": FAKE_TOKEN},
                {"path": "runtime", "sampler_options": {"token": "x"}}):
        with pytest.raises(ConfigError):
            IBMOptions.from_dict(bad)


def test_runtime_path_records_job_ids_and_no_account(small: Any, monkeypatch: Any) -> None:
    import qiskit_ibm_runtime
    from qiskit_ibm_runtime.fake_provider import FakeNairobiV2

    ansatz, h = small
    opened: list[dict[str, Any]] = []

    class Service:  # a saved account that holds a token, as the real one does
        def __init__(self, name: str | None = None, instance: str | None = None) -> None:
            opened.append({"name": name, "instance": instance})
            self._token = FAKE_TOKEN

        def backend(self, name: str) -> Any:
            assert name == "ibm_stub"
            return FakeNairobiV2()

    monkeypatch.setattr(qiskit_ibm_runtime, "QiskitRuntimeService", Service)
    engine = IBMEngine(IBMOptions(backend="ibm_stub", path="runtime", shots=64, seed=0,
                                  account="my-saved-account", transpile_trials=1))
    prob = engine.prepare(ansatz, h)
    thetas = np.random.default_rng(0).normal(0.0, 1.0, (2, ansatz.n_params))
    assert prob.energies(thetas).shape == (2,)
    counts = prob.sample(thetas[0], 32, np.random.default_rng(1))
    assert sum(counts.values()) == 32
    info = prob.info()
    assert opened == [{"name": "my-saved-account", "instance": None}]
    assert len(info["job_ids"]) == 2 and info["local_testing_mode"]
    assert FAKE_TOKEN not in json.dumps(info)
    # the runtime's resilience options go through to EstimatorV2 on the laid-out observable:
    # the estimator is built with them and runs one job (whatever the runtime version says of
    # them in local testing mode)
    built: list[dict[str, Any]] = []

    class Estimator(qiskit_ibm_runtime.EstimatorV2):  # type: ignore[misc]
        def __init__(self, *args: Any, options: Any = None, **kwargs: Any) -> None:
            built.append(dict(options or {}))
            super().__init__(*args, options=options, **kwargs)

    monkeypatch.setattr(qiskit_ibm_runtime, "EstimatorV2", Estimator)
    est = IBMEngine(IBMOptions(backend="ibm_stub", path="runtime", shots=64, seed=0,
                               estimator_options={"resilience_level": 1}, transpile_trials=1))
    est_prob = est.prepare(ansatz, h)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # local mode may ignore resilience
        e = est_prob.energies(thetas)
    assert e.shape == (2,) and np.all(np.abs(e) <= np.abs(h.coeffs).sum() + 1e-9)
    assert len(built) == 1 and built[0]["resilience_level"] == 1
    assert built[0]["default_shots"] == 64
    assert len(est_prob.info()["job_ids"]) == 1
    assert FAKE_TOKEN not in json.dumps(est_prob.info())


def test_circuit_command_prints_the_compiled_circuit(tmp_path: Any, capsys: Any) -> None:
    from hqcnbv.cli.main import main

    out = tmp_path / "torino.txt"
    assert main(["circuit", "--backend", "fake_torino", "--transpile-trials", "1",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "fake_torino" in text and "two-qubit gates: " in text and "layout" in text
    assert "every operation native on its qubits" in text
    drawing = out.read_text()
    assert "√X" in drawing and "Rz" in drawing and "H " not in drawing  # native gates
    assert main(["circuit", "--backend", "fake_torino", "--optimization-level", "7",
                 "--out", str(out)]) == 2
    assert "--optimization-level" in capsys.readouterr().err


def test_run_backend_flag_means_the_ibm_engine() -> None:
    import argparse

    from hqcnbv.cli.run import planner_options

    def args(**kw: Any) -> argparse.Namespace:
        base = {"options": None, "option": [], "planner": "hqc", "ansatz": None,
                "hamiltonian": None, "engine": None, "optimizer": None, "iterations": None,
                "shots": None, "noise": None, "backend": None}
        return argparse.Namespace(**{**base, **kw})

    opts = planner_options(args(backend="fake_sherbrooke"))
    assert opts == {"engine": "ibm", "engine_options": {"backend": "fake_sherbrooke"}}
    with pytest.raises(ConfigError, match="ibm engine"):
        planner_options(args(backend="fake_torino", engine="aer"))


def test_noise_table_reads_the_decision_and_recheck_columns() -> None:
    from hqcnbv.experiments.experiment_table import NOISE, NOISE_ARMS, Experiment
    from hqcnbv.experiments.noise import noise_lines
    from hqcnbv.experiments.results import Results
    from hqcnbv.experiments.rows import CSV_COLUMNS
    from hqcnbv.experiments.store import rows_to_table

    exp = Experiment(NOISE, "noise", "", ("S1",), NOISE_ARMS[1:2])
    rows = []
    for seed, flags in enumerate([("1", "0", "1"), ("0", "0", "0")]):
        for view, flag in enumerate(("",) + flags, start=1):
            row = dict.fromkeys(CSV_COLUMNS, "")
            row.update(run_id=f"r{seed}", status="ok", kind="episode", scene="S1",
                       planner="hqc", engine="ibm", options="{}",
                       memberships=f"{NOISE}:Torino", seed_index=str(seed), max_views="4",
                       n_views="4", terminated_by="max_views", view=str(view),
                       coverage=str(0.1 * view), path_length="0", step_length="0",
                       fallback="0", plan_time_s="0", decision_is_argmin=flag)
            if seed == 0 and view == 2:
                row.update(device_same_majority="1", device_tvd="0.05")
            rows.append(row)
    results = Results.from_rows(rows, table=rows_to_table(rows))
    line = next(x for x in noise_lines(results, exp) if x.startswith("| S1 | Torino"))
    # run rates 2/3 and 0: mean 33.3 %, 6 steps; one re-run step, same majority, TVD 0.050
    assert "| 2 | 33.3 [" in line and "(6)" in line and "| 1 | 100 | 0.050 |" in line


def test_a_scaled_noise_leaves_the_backend_calibration_alone(small: Any, monkeypatch: Any
                                                             ) -> None:
    """One worker runs many tasks: a run with ``noise_scale=2`` must not change what a later
    run on the same backend sees (the scaled target once rewrote the backend's own errors)."""
    from hqcnbv.quantum.engines.ibm import backends

    ansatz, h = small
    thetas = np.random.default_rng(4).normal(0.0, 1.0, (2, ansatz.n_params))

    def energies(scale: float) -> Any:
        opts = IBMOptions(noise_scale=scale, shots=None, transpile_trials=1)
        return IBMEngine(opts).prepare(ansatz, h).energies(thetas)

    for cache in ("_BACKENDS", "_NOISE", "_TARGETS"):
        monkeypatch.setattr(backends, cache, {})
    alone = energies(1.0)
    for cache in ("_BACKENDS", "_NOISE", "_TARGETS"):
        monkeypatch.setattr(backends, cache, {})
    backend = backends.load_backend("fake_torino")
    q = 3
    error = backend.target["measure"][(q,)].error
    scaled = backends.scaled_target(backend, 2.0, [q])
    assert scaled["measure"][(q,)].error == pytest.approx(min(0.5, 2 * error))
    assert backend.target["measure"][(q,)].error == error
    energies(2.0)
    np.testing.assert_array_equal(energies(1.0), alone)
