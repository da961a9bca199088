"""Engines against Qiskit's Statevector / SparsePauliOp references."""

from __future__ import annotations

import numpy as np
import pytest
from qiskit.quantum_info import SparsePauliOp, Statevector

from hqcnbv.errors import ConfigError, UnknownNameError
from hqcnbv.planners.hqc.decoding import decode
from hqcnbv.quantum.ansatz import ANSATZ_ORDERS, ANSATZ_VARIANTS, Ansatz, build_ansatz
from hqcnbv.quantum.encoding import QubitLayout, bits_of
from hqcnbv.quantum.engines import (
    Engine,
    PreparedProblem,
    engine_names,
    make_engine,
    measurement_groups,
    parse_noise,
    pauli_terms,
    sample_counts,
    simulate,
)
from hqcnbv.quantum.engines.aer import NoiseSpec
from hqcnbv.quantum.engines.statevector import KERNELS
from hqcnbv.world.pose import Pose


def random_hamiltonian(n: int, rng: np.random.Generator, terms: int = 16) -> SparsePauliOp:
    labels = ["".join(rng.choice(list("IXYZ"), n)) for _ in range(terms - 2)]
    labels += ["Y" * n, "I" * n]  # always some Y terms and a constant
    return SparsePauliOp(labels, rng.normal(size=terms))


def hqc_hamiltonian(n: int, rng: np.random.Generator) -> SparsePauliOp:
    terms = [("Z", [q], rng.normal()) for q in range(n)]
    terms += [("X", [q], rng.normal()) for q in range(n)]
    terms += [("ZZ", [0, 1], rng.normal()), ("ZZ", [n - 2, n - 1], rng.normal())]
    terms += [("XX", [0, n - 1], rng.normal()), ("XX", [1, 2], rng.normal())]
    return SparsePauliOp.from_sparse_list(terms, n)


def reference(ansatz: Ansatz, h: SparsePauliOp, thetas: np.ndarray) -> np.ndarray:
    return np.array([Statevector(ansatz.circuit.assign_parameters(t)).expectation_value(h).real
                     for t in thetas])


def basis_theta(ansatz: Ansatz, qubits: tuple[int, ...]) -> np.ndarray:
    """Parameters of a 1-layer ansatz preparing the basis state with ``qubits`` set."""
    assert ansatz.layers == 1 and ansatz.order == "ry-ent-rx"
    n = ansatz.n_qubits
    t = np.zeros(ansatz.n_params)
    t[:n] = -np.pi / 2  # Ry(-pi/2) H|0> = |0>; CNOTs keep |0...0>
    t[[n + q for q in qubits]] = np.pi  # Rx(pi)|0> = -i|1>
    return t


def test_registry() -> None:
    assert engine_names() == ["aer", "ibm", "qiskit", "statevector"]
    for name in engine_names():
        eng = make_engine(name)
        assert isinstance(eng, Engine) and eng.name == name
        assert isinstance(eng.options.to_dict(), dict)
    with pytest.raises(UnknownNameError):
        make_engine("qpu")
    with pytest.raises(ConfigError):
        make_engine("statevector", {"shot": 10})


@pytest.mark.parametrize("q_p", [3, 4])
@pytest.mark.parametrize("variant", ANSATZ_VARIANTS)
def test_statevector_matches_qiskit_states_and_energies(q_p: int, variant: str) -> None:
    rng = np.random.default_rng(100 * q_p + ANSATZ_VARIANTS.index(variant))
    for order in ANSATZ_ORDERS:
        a = build_ansatz(QubitLayout.paper(q_p), variant=variant, layers=3 if q_p == 3 else 5,
                         order=order)
        h = random_hamiltonian(a.n_qubits, rng)
        th = rng.uniform(-np.pi, np.pi, size=(3, a.n_params))
        for kernel in KERNELS:
            psi = simulate(a, th, kernel=kernel)
            for b in range(3):
                ref = Statevector(a.circuit.assign_parameters(th[b])).data
                np.testing.assert_allclose(psi[b], ref, atol=1e-10, rtol=0)
        want = reference(a, h, th)
        for kernel in KERNELS:
            for method in ("masks", "groups", "auto"):
                pr = make_engine("statevector", {"energy": method, "kernel": kernel}).prepare(
                    a, h)
                np.testing.assert_allclose(pr.energies(th), want, atol=1e-10, rtol=0)
                if method != "auto":  # the form asked for, with either kernel
                    assert pr.energy_method == method


@pytest.mark.parametrize("q_p", [3, 5])
def test_kernels_agree_beyond_the_default_size(q_p: int) -> None:
    """The compiled kernel's two memory layouts are chosen from n; check other sizes against
    the NumPy path (13 qubits: Qiskit references would be slow) and identity-padded layers."""
    rng = np.random.default_rng(q_p)
    a = build_ansatz(QubitLayout.paper(q_p), variant="FA", layers=2, order="rx-ent-ry")
    h = random_hamiltonian(a.n_qubits, rng, terms=12)
    th = rng.uniform(-np.pi, np.pi, size=(4, a.n_params))
    th[1] = 0.0  # every rotation the identity: the kernel skips identity matrices
    np.testing.assert_allclose(simulate(a, th), simulate(a, th, kernel="numpy"), atol=1e-12)
    e = [make_engine("statevector", {"kernel": k}).prepare(a, h).energies(th) for k in KERNELS]
    np.testing.assert_allclose(e[0], e[1], atol=1e-10, rtol=0)
    with pytest.raises(ConfigError, match="kernel"):
        simulate(a, th, kernel="cuda")
    with pytest.raises(ConfigError, match="kernel"):
        make_engine("statevector", {"kernel": "cuda"})


def test_statevector_hqc_shape_uses_two_groups() -> None:
    rng = np.random.default_rng(5)
    a = build_ansatz()
    h = hqc_hamiltonian(10, rng)
    pr = make_engine("statevector").prepare(a, h)
    assert pr.energy_method == "groups"
    const, groups = measurement_groups(pauli_terms(h))
    assert const == 0.0 and sorted(g.basis for g in groups) == ["X" * 10, "Z" * 10]
    th = rng.normal(size=(4, a.n_params))
    np.testing.assert_allclose(pr.energies(th), reference(a, h, th), atol=1e-10, rtol=0)


def test_probabilities_and_batch_consistency() -> None:
    rng = np.random.default_rng(11)
    a = build_ansatz(QubitLayout.paper(3), layers=3)
    h = random_hamiltonian(7, rng)
    pr = make_engine("statevector").prepare(a, h)
    th = rng.normal(size=(6, a.n_params))
    batch = pr.energies(th)
    single = np.array([pr.energies(t[None, :])[0] for t in th])
    np.testing.assert_allclose(batch, single, atol=1e-13, rtol=0)
    np.testing.assert_allclose(pr.energies(th[0]), batch[:1], atol=1e-13)  # 1-D accepted
    p = pr.probabilities(th[2])
    ref = Statevector(a.circuit.assign_parameters(th[2])).probabilities()
    np.testing.assert_allclose(p, ref, atol=1e-12)
    for kernel in KERNELS:  # batches of states, at most max_batch at a time
        for energy in ("groups", "masks"):
            small = make_engine("statevector", {"max_batch": 4, "kernel": kernel,
                                                "energy": energy}).prepare(a, h)
            np.testing.assert_allclose(small.energies(th), batch, atol=1e-12)
    with pytest.raises(ConfigError):
        make_engine("statevector", {"max_batch": 0})


def test_n_evaluations_counted_exactly() -> None:
    rng = np.random.default_rng(2)
    a = build_ansatz(QubitLayout.paper(3), layers=2)
    h = random_hamiltonian(7, rng)
    for name in ("statevector", "qiskit", "aer"):
        pr = make_engine(name).prepare(a, h)
        assert pr.n_evaluations == 0
        pr.energies(rng.normal(size=(5, a.n_params)))
        pr.energies(rng.normal(size=a.n_params))
        pr.probabilities(np.zeros(a.n_params))
        pr.sample(np.zeros(a.n_params), 10, rng)
        assert pr.n_evaluations == 6, name


def test_qiskit_engine_agrees() -> None:
    rng = np.random.default_rng(3)
    a = build_ansatz(variant="FA", layers=5)
    h = random_hamiltonian(10, rng, terms=10)
    th = rng.normal(size=(3, a.n_params))
    sv = make_engine("statevector").prepare(a, h)
    qk = make_engine("qiskit").prepare(a, h)
    assert isinstance(qk, PreparedProblem)
    np.testing.assert_allclose(qk.energies(th), sv.energies(th), atol=1e-10, rtol=0)
    np.testing.assert_allclose(qk.probabilities(th[0]), sv.probabilities(th[0]), atol=1e-12)
    # same readout for the same generator state
    c1 = sv.sample(th[0], 200, np.random.default_rng(9))
    c2 = qk.sample(th[0], 200, np.random.default_rng(9))
    assert c1 == c2 and sum(c1.values()) == 200


def test_aer_noiseless_exact_agrees() -> None:
    rng = np.random.default_rng(4)
    a = build_ansatz(QubitLayout.paper(3), variant="EG", layers=3)
    h = random_hamiltonian(7, rng)
    th = rng.normal(size=(4, a.n_params))
    pr = make_engine("aer").prepare(a, h)
    np.testing.assert_allclose(pr.energies(th), reference(a, h, th), atol=1e-9, rtol=0)
    ref = Statevector(a.circuit.assign_parameters(th[1])).probabilities()
    np.testing.assert_allclose(pr.probabilities(th[1]), ref, atol=1e-10)


def stat_bound(h: SparsePauliOp, shots: int) -> float:
    """Upper bound on the standard deviation of a shot estimate (``sum |c| / sqrt(shots)``)."""
    return float(np.abs(pauli_terms(h).coeffs).sum()) / np.sqrt(shots)


@pytest.mark.parametrize("engine, opts", [("statevector", {"shots": 4000, "seed": 1}),
                                          ("aer", {"shots": 4000, "seed": 1})])
def test_shot_estimates_within_statistics(engine: str, opts: dict[str, int]) -> None:
    rng = np.random.default_rng(6)
    a = build_ansatz(QubitLayout.paper(3), layers=2)
    h = random_hamiltonian(7, rng, terms=6)
    th = rng.normal(size=(3, a.n_params))
    pr = make_engine(engine, opts).prepare(a, h)
    est = pr.energies(th)
    exact = reference(a, h, th)
    err = np.abs(est - exact)
    assert err.max() < 5 * stat_bound(h, 4000)
    assert err.max() > 0  # really sampled
    again = make_engine(engine, opts).prepare(a, h).energies(th)
    np.testing.assert_array_equal(est, again)  # seeded


def test_shot_emulation_exact_on_eigenstates() -> None:
    a = build_ansatz(QubitLayout.paper(3), layers=1)
    n = 7
    xs = SparsePauliOp.from_sparse_list([("X", [0], 0.5), ("XX", [2, 5], -1.5), ("", [], 0.25)],
                                        n)
    zs = SparsePauliOp.from_sparse_list([("Z", [0], 0.5), ("ZZ", [1, 3], 2.0),
                                         ("Z", [4], -1.0)], n)
    ys = SparsePauliOp.from_sparse_list([("Y", [1], 0.7), ("YY", [3, 6], 0.3)], n)
    pr = make_engine("statevector", {"shots": 50, "seed": 3}).prepare(a, xs)
    assert pr.energies(np.zeros(a.n_params))[0] == pytest.approx(0.5 - 1.5 + 0.25, abs=1e-12)
    pr = make_engine("statevector", {"shots": 50, "seed": 3}).prepare(a, zs)
    t = basis_theta(a, (0, 3))  # Z0 = -1, Z1 Z3 = -1, Z4 = +1
    assert pr.energies(t)[0] == pytest.approx(-0.5 - 2.0 - 1.0, abs=1e-12)
    pr = make_engine("statevector", {"shots": 50, "seed": 3}).prepare(a, ys)
    t = np.zeros(a.n_params)
    t[:n] = -np.pi / 2
    t[n:] = -np.pi / 2  # Rx(-pi/2)|0> = |+i>, Y eigenvalue +1
    assert pr.energies(t)[0] == pytest.approx(1.0, abs=1e-12)


def test_random_energies_need_a_generator() -> None:
    a = build_ansatz(QubitLayout.paper(3), layers=1)
    h = SparsePauliOp.from_sparse_list([("Z", [0], 1.0)], 7)
    for name, opts in (("statevector", {"shots": 10}), ("aer", {"shots": 10}),
                       ("aer", {"precision": 0.1})):
        with pytest.raises(ConfigError):
            make_engine(name, opts).prepare(a, h)
        pr = make_engine(name, opts).prepare(a, h, rng=np.random.default_rng(0))
        assert pr.energies(np.zeros(a.n_params)).shape == (1,)


NOISELESS = ("statevector", "qiskit", "aer")
"""The engines whose default is noiseless (``ibm`` carries its device's noise)."""


def test_sample_counts_and_decoding_of_basis_states() -> None:
    a = build_ansatz(variant="FA", layers=1)
    h = SparsePauliOp("I" * 10)
    # direction S (q0, q1), distance 2 (q2), adjustment 1 (q5), heading index 9 (q6, q9)
    t = basis_theta(a, (0, 1, 2, 5, 6, 9))
    for name in NOISELESS:
        counts = make_engine(name).prepare(a, h).sample(t, 64, np.random.default_rng(1))
        assert counts == {"1001100111": 64}, name
        d = decode(next(iter(counts)), Pose(10.0, 10.0, 0.0))
        assert (d.direction_name, d.step, d.adjust_index, d.orient_index) == ("S", 3.0, 1, 9)
        assert d.target.y == pytest.approx(10.0 - 3.0 * np.cos(np.pi / 16))
        assert bits_of(next(iter(counts)))[:3] == (1, 1, 1)


def test_sample_counts_helper() -> None:
    p = np.array([0.5, 0.0, 0.25, 0.25])
    c = sample_counts(p, 1000, np.random.default_rng(0))
    assert set(c) <= {"00", "10", "11"} and sum(c.values()) == 1000
    assert abs(c["00"] - 500) < 80
    assert c == sample_counts(p, 1000, np.random.default_rng(0))
    with pytest.raises(ConfigError):
        sample_counts(np.ones(3) / 3, 10, np.random.default_rng(0))
    with pytest.raises(ConfigError):
        sample_counts(p, 0, np.random.default_rng(0))


@pytest.mark.parametrize("spec, want", [
    ("p1=0.001,p2=0.01,readout=0.02", NoiseSpec(0.001, 0.01, 0.02)),
    (" p2 = 0.5 ", NoiseSpec(0.0, 0.5, 0.0)),
    ("readout=1,p1=0", NoiseSpec(0.0, 0.0, 1.0)),
])
def test_noise_spec_parsing(spec: str, want: NoiseSpec) -> None:
    assert parse_noise(spec) == want


@pytest.mark.parametrize("spec", ["", "p1", "p3=0.1", "p1=abc", "p1=1.5", "p1=-0.1",
                                  "p1=0.1,p1=0.2", "p1=nan"])
def test_noise_spec_errors(spec: str) -> None:
    with pytest.raises(ConfigError):
        parse_noise(spec)
    with pytest.raises(ConfigError):
        make_engine("aer", {"noise": spec})


def test_aer_noise_changes_results() -> None:
    rng = np.random.default_rng(8)
    a = build_ansatz(QubitLayout.paper(3), layers=2)
    h = hqc_hamiltonian(7, rng)
    th = rng.normal(size=(2, a.n_params))
    exact = reference(a, h, th)
    noisy = make_engine("aer", {"noise": "p1=0.01,p2=0.05"}).prepare(a, h)
    e = noisy.energies(th)
    assert np.abs(e - exact).min() > 1e-3
    # depolarising noise shrinks every non-identity expectation towards 0
    assert np.all(np.abs(e) < np.abs(exact) + 1e-12)
    p = noisy.probabilities(th[0])
    assert p.sum() == pytest.approx(1.0)
    ref = Statevector(a.circuit.assign_parameters(th[0])).probabilities()
    assert np.abs(p - ref).max() > 1e-4


def test_aer_readout_error_flips_samples() -> None:
    a = build_ansatz(QubitLayout.paper(3), layers=1)
    h = SparsePauliOp("I" * 7)
    t = basis_theta(a, ())
    clean = make_engine("aer").prepare(a, h).sample(t, 500, np.random.default_rng(0))
    assert clean == {"0000000": 500}
    noisy = make_engine("aer", {"noise": "readout=0.1"}).prepare(a, h)
    counts = noisy.sample(t, 500, np.random.default_rng(0))
    assert 0.3 < 1 - counts.get("0000000", 0) / 500 < 0.7  # 1 - 0.9^7 = 0.52
    assert counts == noisy.sample(t, 500, np.random.default_rng(0))


def test_problem_validation() -> None:
    a = build_ansatz(QubitLayout.paper(3), layers=1)
    for name in engine_names():
        eng = make_engine(name)
        with pytest.raises(ConfigError):
            eng.prepare(a, SparsePauliOp("Z" * 10))
        with pytest.raises(ConfigError):
            eng.prepare(a, SparsePauliOp("Z" * 7, coeffs=[1j]))
        pr = eng.prepare(a, SparsePauliOp("Z" * 7))
        with pytest.raises(ConfigError):
            pr.energies(np.zeros((2, 3)))
        with pytest.raises(ConfigError):
            pr.probabilities(np.full(a.n_params, np.nan))
    with pytest.raises(ConfigError):
        make_engine("aer", {"shots": 10, "precision": 0.1})
    with pytest.raises(ConfigError):
        make_engine("statevector", {"energy": "dense"})


@pytest.mark.parametrize("engine", ["statevector", "aer"])
def test_shot_energies_exact_on_ten_qubit_basis_state(engine: str) -> None:
    a = build_ansatz(layers=1)
    h = SparsePauliOp.from_sparse_list([("Z", [0], 1.0), ("Z", [9], 2.0), ("Z", [8], 4.0),
                                        ("ZZ", [1, 9], 8.0)], 10)
    t = basis_theta(a, (0, 9))  # Z0 = -1, Z9 = -1, Z8 = +1, Z1 Z9 = -1
    pr = make_engine(engine, {"shots": 20, "seed": 0}).prepare(a, h)
    assert pr.energies(t)[0] == pytest.approx(-1.0 - 2.0 + 4.0 - 8.0, abs=1e-12)
