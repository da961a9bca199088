"""The five-component Hamiltonian: hand-computed coefficients, Pauli positions, variants, argmin."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.planners.hqc.decode_tables import DIRECTIONS
from hqcnbv.planners.hqc.decoding import decode
from hqcnbv.planners.hqc.features import Features
from hqcnbv.planners.hqc.hamiltonian import (
    HamiltonianStructure,
    HamiltonianWeights,
    build_hamiltonian,
    coh_pairs,
    direction_coefficients,
    h_dir,
    hamiltonian_components,
    pauli_terms,
)
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.exact import exact_ground_state

LAYOUT = QubitLayout()
W = HamiltonianWeights(l_dir=1.0, l_diag=1.0, l_dist=2.0, l_adj=4.0, l_orient=8.0,
                       l_orient_x=0.5, gamma=0.5, l_couple=0.25, l_coh=3.0, l_coh_x=0.2)


def feats(**kw: float | tuple[int, ...]) -> Features:
    base: dict = dict(e_E=0.1, e_N=0.5, e_W=0.2, e_S=0.3, e_NE=0.4, e_NW=0.6, e_SW=0.7,
                      e_SE=0.05, d_obs=4.0, d_max=8.0, c=0.25, rho=0.5, D=0.2,
                      target_angle=0.0, b=(1, -1, 1, -1), radius=8.0, n_unknown=10,
                      frontier=True)
    base.update(kw)
    return Features(**base)


def label(paulis: dict[int, str], n: int = 10) -> str:
    chars = ["I"] * n
    for q, p in paulis.items():
        chars[n - 1 - q] = p
    return "".join(chars)


def as_dict(op: SparsePauliOp) -> dict[str, float]:
    return {k: v for k, v in pauli_terms(op.simplify(atol=1e-14)) if abs(v) > 1e-14}


def test_hand_computed_complete_hamiltonian() -> None:
    f = feats()
    h = as_dict(build_hamiltonian(f, variant="CH", weights=W, layout=LAYOUT))
    conf = 0.5 * (1 - 0.2)  # rho (1 - D) = 0.4
    expect = {
        label({0: "Z"}): math.tanh(0.2 + 0.3 - 0.1 - 0.5),        # e_W+e_S-e_E-e_N = -0.1
        label({1: "Z"}): math.tanh(0.5 + 0.3 - 0.1 - 0.2),        # e_N+e_S-e_E-e_W = 0.5
        label({0: "Z", 1: "Z"}): math.tanh(0.5 + 0.2 - 0.1 - 0.3),  # parity: 0.3
        label({2: "Z"}): 2.0 * 0.5 * 0.5,                          # l_dist 2^-1 d/dmax
        label({3: "Z"}): 2.0 * 0.25 * 0.5,
        label({4: "Z"}): 4.0 * 0.5 * 0.75,                         # l_adj 2^-1 (1-c)
        label({5: "Z"}): 4.0 * 0.25 * 0.75,
        label({6: "Z"}): 8.0 * 0.5 * conf * 1,
        label({7: "Z"}): 8.0 * 0.25 * conf * -1,
        label({8: "Z"}): 8.0 * 0.125 * conf * 1,
        label({9: "Z"}): 8.0 * 0.0625 * conf * -1,
        label({6: "Z", 7: "Z"}): -0.25 * conf * (1 * -1),
        label({7: "Z", 8: "Z"}): -0.25 * conf * (-1 * 1),
        label({8: "Z", 9: "Z"}): -0.25 * conf * (1 * -1),
        label({0: "X", 4: "X"}): 3.0 * 0.75,
        label({2: "X", 4: "X"}): 3.0 * 0.75,
        label({0: "X", 6: "X"}): 3.0 * 0.75,
    }
    for q in range(10):
        expect[label({q: "X"})] = 0.2 * 0.75
    for i, q in enumerate((6, 7, 8, 9)):
        expect[label({q: "X"})] += 0.5 * 0.2 * 0.5 ** i
    assert set(h) == set(expect)
    for k, v in expect.items():
        assert h[k] == pytest.approx(v, abs=1e-12), k


def test_paper_zz_mode_uses_diagonals() -> None:
    f = feats()
    a = direction_coefficients(f, W, zz_mode="paper")
    assert a[2] == pytest.approx(math.tanh(0.05 + 0.4 - 0.7 - 0.6))
    op = as_dict(h_dir(f, weights=W, layout=LAYOUT,
                       zz_mode="paper"))
    assert op["IIIIIIIIZZ"] == pytest.approx(a[2])


def test_components_sum_to_total_and_act_on_their_qubits() -> None:
    f = feats()
    comps = hamiltonian_components(f, weights=W, layout=LAYOUT)
    total = sum(comps.values(), SparsePauliOp("I" * 10, 0.0))
    diff = (total - build_hamiltonian(f, weights=W, layout=LAYOUT)).simplify(atol=1e-12)
    assert np.allclose(diff.coeffs, 0.0)
    support = {"dir": {0, 1}, "dist": {2, 3}, "adj": {4, 5}, "orient": {6, 7, 8, 9}}
    for name, qs in support.items():
        for lab in as_dict(comps[name]):
            used = {9 - i for i, ch in enumerate(lab) if ch != "I"}
            assert used <= qs, (name, lab)
    assert coh_pairs(LAYOUT) == [(0, 4), (2, 4), (0, 6)]


@pytest.mark.parametrize("variant", ["CH", "NC", "SQX"])
def test_variant_term_sets(variant: str) -> None:
    h = as_dict(build_hamiltonian(feats(), variant=variant, weights=W, layout=LAYOUT))
    has_x = [k for k in h if "X" in k]
    xx = [k for k in h if k.count("X") == 2]
    if variant == "NC":
        assert not has_x
        assert all(set(k) <= {"I", "Z"} for k in h)
    elif variant == "SQX":
        assert not xx and len(has_x) == 10
    else:
        assert len(xx) == 3 and len(has_x) == 13


def test_nc_can_keep_orientation_x() -> None:
    s = HamiltonianStructure(nc_keeps_orient_x=True)
    h = as_dict(build_hamiltonian(feats(), variant="NC", weights=W, layout=LAYOUT, structure=s))
    assert sorted(k for k in h if "X" in k) == sorted(label({q: "X"}) for q in (6, 7, 8, 9))


def test_couplings_all_and_none() -> None:
    h_all = as_dict(build_hamiltonian(feats(), variant="NC", weights=W, layout=LAYOUT,
                                      structure=HamiltonianStructure(couple="all")))
    h_none = as_dict(build_hamiltonian(feats(), variant="NC", weights=W, layout=LAYOUT,
                                       structure=HamiltonianStructure(couple="none")))
    zz_orient = lambda h: [k for k in h if k.count("Z") == 2 and k[-2:] == "II"]  # noqa: E731
    assert len(zz_orient(h_all)) == 6 and len(zz_orient(h_none)) == 0


def direction_energies(f: Features, w: HamiltonianWeights, zz_mode: str) -> np.ndarray:
    """Energy of each direction value 0..3 (E, N, W, S) under H_dir, from its matrix."""
    op = h_dir(f, weights=w, layout=QubitLayout.paper(3), zz_mode=zz_mode)
    diag = np.real(np.diag(op.to_matrix()))
    # value 2*q0 + q1 -> basis index q0 + 2*q1 (other qubits 0)
    return np.array([diag[(v >> 1) + 2 * (v & 1)] for v in range(4)])


@given(st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
       st.floats(0.1, 5.0))
def test_h_dir_parity_orders_directions_exactly(e: list[float], lam: float) -> None:
    f = feats(e_E=e[0], e_N=e[1], e_W=e[2], e_S=e[3])
    w = HamiltonianWeights(l_dir=lam, l_diag=lam)
    en = direction_energies(f, w, "parity")
    ev = np.array(e)
    # energies are ordered as -e: for every pair with distinct e, the larger e is lower
    for i in range(4):
        for j in range(4):
            if ev[i] > ev[j] + 1e-9:
                assert en[i] < en[j]
    top2 = np.sort(ev)[-2:]
    if top2[1] - top2[0] > 1e-9:
        assert int(np.argmin(en)) == int(np.argmax(ev))


def test_paper_zz_mode_can_pick_a_less_unexplored_direction() -> None:
    # N is the most unexplored, but the diagonal formula's negative alpha_ZZ favours the
    # E/S parity: a1 = tanh(-1.5), a2 = tanh(0.1), a3 = tanh(-2) -> E(E) = -1.77 < E(N) = -0.04
    f = feats(e_E=0.7, e_N=0.8, e_W=0.0, e_S=0.0, e_NE=0.0, e_NW=1.0, e_SW=1.0, e_SE=0.0)
    w = HamiltonianWeights()
    assert DIRECTIONS[int(np.argmin(direction_energies(f, w, "parity")))] == "N"
    assert DIRECTIONS[int(np.argmin(direction_energies(f, w, "paper")))] == "E"


def test_ground_state_of_nc_decodes_to_intended_move() -> None:
    # N most unexplored, far from obstacles, nothing explored, concentrated target at pi/2
    f = feats(e_E=0.0, e_N=1.0, e_W=0.2, e_S=0.1, d_obs=8.0, c=0.0, rho=1.0, D=0.0,
              b=(-1, 1, -1, -1))  # heading value 4 = pi/2
    h = build_hamiltonian(f, variant="NC", layout=LAYOUT)
    _, vec = exact_ground_state(h)
    k = int(np.argmax(np.abs(vec) ** 2))
    assert np.abs(vec[k]) ** 2 == pytest.approx(1.0)
    from hqcnbv.world.pose import Pose

    steps = (1.0, 2.0, 3.0, 4.0)
    offsets = (math.pi / 4, -math.pi / 8, math.pi / 8, 0.0)
    from hqcnbv.planners.hqc.decode_tables import DecodeTables

    d = decode(format(k, "010b"), Pose(0.0, 0.0, 0.0), layout=LAYOUT,
               tables=DecodeTables(steps=steps, offsets=offsets))
    assert d.direction_name == "N"
    assert d.step == 4.0 and d.offset == 0.0
    assert d.heading == pytest.approx(math.pi / 2)


def test_errors_and_roundtrip() -> None:
    with pytest.raises(ConfigError) as e:
        build_hamiltonian(feats(), variant="XX", layout=LAYOUT)
    assert e.value.field == "hamiltonian"
    with pytest.raises(ConfigError):
        HamiltonianStructure(zz_mode="x")
    with pytest.raises(ConfigError):
        HamiltonianWeights(l_dir=float("nan"))
    assert HamiltonianWeights.from_dict(W.to_dict()) == W


def test_other_qp_layout_sizes() -> None:
    lay = QubitLayout.paper(5)
    f = feats(b=(1, -1, 1, -1, 1))
    h = build_hamiltonian(f, layout=lay)
    assert h.num_qubits == lay.n_qubits == 13
    z_dist = [k for k, _ in pauli_terms(h) if k.count("Z") == 1
              and 12 - k.index("Z") in lay.dist]
    assert len(z_dist) == 3


def test_fast_operator_builder_equals_from_sparse_list() -> None:
    from hqcnbv.planners.hqc.hamiltonian import _op

    terms = [("Z", [0], 0.5), ("XX", [1, 3], -0.25), ("YZ", [2, 0], 1.5), ("Y", [3], 0.1),
             ("ZZ", [0, 1], 0.5)]
    want = SparsePauliOp.from_sparse_list([(p, q, c) for p, q, c in terms], num_qubits=4)
    got = _op(terms, 4)
    assert got == want
    np.testing.assert_allclose(got.to_matrix(), want.to_matrix(), atol=0)
    assert _op([], 3) == SparsePauliOp.from_sparse_list([("", [], 0.0)], num_qubits=3)
    with pytest.raises(ConfigError, match="qubits"):
        _op([("ZZ", [1, 1], 1.0)], 4)
    with pytest.raises(ConfigError, match="qubits"):
        _op([("Z", [4], 1.0)], 4)
    with pytest.raises(ConfigError, match="Pauli"):
        _op([("Q", [0], 1.0)], 4)
