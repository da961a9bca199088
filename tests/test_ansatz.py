"""Ansatz structure against the paper's equations (section 4.2.2)."""

from __future__ import annotations

import numpy as np
import pytest
from qiskit.quantum_info import Statevector

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.ansatz import ANSATZ_VARIANTS, build_ansatz, initial_parameters
from hqcnbv.quantum.encoding import QubitLayout

INTRA_10 = [(0, 1), (2, 3), (4, 5), (6, 7), (7, 8), (8, 9)]
ODD_10 = [(6, 0), (4, 2), (4, 0)]  # CNOT(l_orient,l_dir), CNOT(l_adj,l_dist), CNOT(l_adj,l_dir)
EVEN_10 = [(0, 4), (2, 4), (0, 6)]  # CNOT(l_dir,l_adj), CNOT(l_dist,l_adj), CNOT(l_dir,l_orient)


def circuit_cx(ansatz) -> list[tuple[int, int]]:  # type: ignore[no-untyped-def]
    qc = ansatz.circuit
    return [(qc.find_bit(i.qubits[0]).index, qc.find_bit(i.qubits[1]).index)
            for i in qc.data if i.operation.name == "cx"]


def test_parameter_count_and_order() -> None:
    a = build_ansatz()
    assert a.n_qubits == 10 and a.layers == 5 and a.variant == "FA"
    assert a.n_params == 100 == a.circuit.num_parameters
    assert list(a.circuit.parameters) == list(a.parameters)
    assert build_ansatz(QubitLayout.paper(3), layers=2).n_params == 2 * 7 * 2


@pytest.mark.parametrize("variant, per_layer", [("FA", 9), ("NE", 0), ("IG", 6), ("EG", 3)])
def test_cnot_counts(variant: str, per_layer: int) -> None:
    a = build_ansatz(variant=variant, layers=5)
    assert a.circuit.count_ops().get("cx", 0) == 5 * per_layer
    for layer in range(1, 6):
        assert len(a.cnot_pairs(layer)) == per_layer
    assert a.circuit.count_ops()["ry"] == a.circuit.count_ops()["rx"] == 50
    assert a.circuit.count_ops()["h"] == 10


def test_exact_pairs_layers_1_and_2_full() -> None:
    a = build_ansatz(variant="FA", layers=3)
    assert list(a.cnot_pairs(1)) == INTRA_10 + ODD_10  # layer 1 is odd
    assert list(a.cnot_pairs(2)) == INTRA_10 + EVEN_10
    assert list(a.cnot_pairs(3)) == INTRA_10 + ODD_10
    assert circuit_cx(a) == INTRA_10 + ODD_10 + INTRA_10 + EVEN_10 + INTRA_10 + ODD_10


def test_exact_pairs_variants() -> None:
    assert circuit_cx(build_ansatz(variant="IG", layers=2)) == INTRA_10 * 2
    assert circuit_cx(build_ansatz(variant="EG", layers=2)) == ODD_10 + EVEN_10
    assert circuit_cx(build_ansatz(variant="NE", layers=2)) == []


def test_exact_pairs_qp3() -> None:
    a = build_ansatz(QubitLayout.paper(3), variant="FA", layers=2)
    # dir (0,1), dist (2,), adj (3,), orient (4,5,6)
    assert list(a.cnot_pairs(1)) == [(0, 1), (4, 5), (5, 6), (4, 0), (3, 2), (3, 0)]
    assert list(a.cnot_pairs(2)) == [(0, 1), (4, 5), (5, 6), (0, 3), (2, 3), (0, 4)]


def test_inter_group_cnots_commute() -> None:
    for pairs in (ODD_10, EVEN_10):
        controls = {c for c, _ in pairs}
        targets = {t for _, t in pairs}
        assert not controls & targets


@pytest.mark.parametrize("order", ["ry-ent-rx", "rx-ent-ry"])
def test_gate_sequence_and_parameter_indices(order: str) -> None:
    a = build_ansatz(variant="FA", layers=2, order=order)
    n = 10
    names = [i.operation.name for i in a.circuit.data]
    first, last = ("ry", "rx") if order == "ry-ent-rx" else ("rx", "ry")
    layer = [first] * n + ["cx"] * 9 + [last] * n
    assert names == ["h"] * n + layer + layer
    qc = a.circuit
    for i in qc.data:
        if i.operation.name in ("ry", "rx"):
            q = qc.find_bit(i.qubits[0]).index
            k = i.operation.params[0].index
            layer_no, r = divmod(k, 2 * n)
            assert r == (q if i.operation.name == "ry" else n + q)
            assert layer_no in (0, 1)


@pytest.mark.parametrize("variant", ANSATZ_VARIANTS)
def test_zero_parameters_give_uniform_superposition(variant: str) -> None:
    a = build_ansatz(variant=variant, layers=2)
    p = Statevector(a.circuit.assign_parameters(np.zeros(a.n_params))).probabilities()
    np.testing.assert_allclose(p, 1 / 1024, atol=1e-14)


def test_initial_parameters() -> None:
    a = build_ansatz()
    t1 = initial_parameters(a, np.random.default_rng(7))
    t2 = initial_parameters(a, np.random.default_rng(7))
    assert t1.shape == (100,)
    np.testing.assert_array_equal(t1, t2)
    assert 0.07 < float(np.std(t1)) < 0.13 and abs(float(np.mean(t1))) < 0.04
    u = initial_parameters(a, 3, distribution="uniform")
    assert u.min() >= -np.pi and u.max() < np.pi and np.std(u) > 1.0
    assert not np.array_equal(initial_parameters(a, 8), t1)
    with pytest.raises(ConfigError):
        initial_parameters(a, 1, distribution="cauchy")


@pytest.mark.parametrize("kw", [{"variant": "XX"}, {"layers": 0}, {"layers": 2.0},
                                {"order": "rx-ry"}])
def test_bad_arguments(kw: dict[str, object]) -> None:
    with pytest.raises(ConfigError):
        build_ansatz(**kw)  # type: ignore[arg-type]


def test_grouped_layout_any_size() -> None:
    """Any group sizes: the paper's 10-qubit groups give the same circuit; 12 qubits run
    exactly."""
    from qiskit.quantum_info import SparsePauliOp

    from hqcnbv.quantum.encoding import grouped_layout
    from hqcnbv.quantum.engines import make_engine

    paper = build_ansatz(QubitLayout.paper(4), layers=2)
    same = build_ansatz(grouped_layout(10), layers=2)
    assert same.blocks == paper.blocks
    lay = grouped_layout(12)
    assert lay.sizes == {"dir": 2, "dist": 3, "adj": 3, "orient": 4} and lay.n_qubits == 12
    a = build_ansatz(lay, layers=1)
    th = np.random.default_rng(0).normal(size=a.n_params)
    p = make_engine("statevector").prepare(a, SparsePauliOp("Z" * 12)).probabilities(th)
    ref = Statevector(a.circuit.assign_parameters(th)).probabilities()
    assert np.abs(p - ref).max() < 1e-10
    assert a.to_dict()["group_sizes"]["orient"] == 4
    with pytest.raises(ConfigError):
        QubitLayout(dir_size=0)
    with pytest.raises(ConfigError):
        grouped_layout(3)
