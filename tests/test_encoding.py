"""Qubit layout, bit order and decoding, pinned on hand-made states (no endianness slip)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from qiskit import QuantumCircuit
from qiskit.quantum_info import Statevector

from hqcnbv.errors import ConfigError
from hqcnbv.planners.hqc.decode_tables import (
    DIRECTION_ANGLES,
    DIRECTIONS,
    DecodeTables,
    heading_bits,
)
from hqcnbv.planners.hqc.decoding import decode
from hqcnbv.quantum.encoding import (
    QubitLayout,
    bits_of,
    bits_of_index,
    bitstring_of,
    group_value,
    index_of_bits,
)
from hqcnbv.world.pose import Pose

POSE = Pose(5.0, 5.0, 0.3)


def key_with_x(qubits: tuple[int, ...], n: int = 10) -> str:
    """The one outcome of a circuit with X on ``qubits``, as Qiskit reports it."""
    qc = QuantumCircuit(n)
    for q in qubits:
        qc.x(q)
    probs = Statevector(qc).probabilities_dict()
    assert len(probs) == 1
    return next(iter(probs))


def test_layout_paper_default() -> None:
    lay = QubitLayout()
    assert lay.n_qubits == 10
    assert lay.dir == (0, 1)
    assert lay.dist == (2, 3)
    assert lay.adj == (4, 5)
    assert lay.orient == (6, 7, 8, 9)
    assert lay.starts == {"dir": 0, "dist": 2, "adj": 4, "orient": 6}
    assert lay.sizes == {"dir": 2, "dist": 2, "adj": 2, "orient": 4}


@pytest.mark.parametrize("q_p, n", [(3, 7), (4, 10), (5, 13), (6, 16)])
def test_layout_groups_partition_qubits(q_p: int, n: int) -> None:
    lay = QubitLayout.paper(q_p)
    assert lay.n_qubits == n == 2 + 2 * (q_p - 2) + q_p
    flat = [q for g in lay.groups.values() for q in g]
    assert flat == list(range(n))
    assert len(lay.dist) == len(lay.adj) == q_p - 2 and len(lay.orient) == q_p


@pytest.mark.parametrize("bad", [2, 0, -1, 4.0, True, "4"])
def test_layout_rejects_bad_qp(bad: object) -> None:
    with pytest.raises(ConfigError):
        QubitLayout.paper(bad)  # type: ignore[arg-type]


def test_qiskit_key_is_little_endian() -> None:
    key = key_with_x((0,))
    assert key == "0000000001"
    assert bits_of(key) == (1, 0, 0, 0, 0, 0, 0, 0, 0, 0)
    key = key_with_x((9, 2))
    assert bits_of(key) == (0, 0, 1, 0, 0, 0, 0, 0, 0, 1)
    assert bitstring_of(bits_of(key)) == key
    assert index_of_bits(bits_of(key)) == int(key, 2) == 2**9 + 2**2
    assert bits_of_index(int(key, 2), 10) == bits_of(key)


def test_group_value_first_qubit_is_msb() -> None:
    bits = bits_of(key_with_x((2,)))
    assert group_value(bits, (2, 3)) == 2
    bits = bits_of(key_with_x((3,)))
    assert group_value(bits, (2, 3)) == 1
    bits = bits_of(key_with_x((6, 9)))
    assert group_value(bits, (6, 7, 8, 9)) == 0b1001


@pytest.mark.parametrize("qubits, name, angle", [
    ((), "E", 0.0), ((1,), "N", math.pi / 2), ((0,), "W", math.pi), ((0, 1), "S", -math.pi / 2),
])
def test_direction_from_q0_q1(qubits: tuple[int, ...], name: str, angle: float) -> None:
    d = decode(key_with_x(qubits), POSE)
    assert d.direction_name == name
    assert DIRECTIONS[d.direction] == name
    assert DIRECTION_ANGLES[d.direction] == pytest.approx(angle)


@pytest.mark.parametrize("qubits, index, step", [((), 0, 1.0), ((3,), 1, 2.0), ((2,), 2, 3.0),
                                                  ((2, 3), 3, 4.0)])
def test_distance_group(qubits: tuple[int, ...], index: int, step: float) -> None:
    d = decode(key_with_x(qubits), POSE)
    assert (d.distance_index, d.step) == (index, step)
    assert d.direction_name == "E" and d.adjust_index == 0 and d.orient_index == 0


@pytest.mark.parametrize("qubits, index, offset", [
    ((), 0, -3 * math.pi / 16), ((5,), 1, -math.pi / 16), ((4,), 2, math.pi / 16),
    ((4, 5), 3, 3 * math.pi / 16)])
def test_adjustment_group(qubits: tuple[int, ...], index: int, offset: float) -> None:
    d = decode(key_with_x(qubits), POSE)
    assert d.adjust_index == index
    assert d.offset == pytest.approx(offset, abs=1e-15)
    assert d.move_angle == pytest.approx(offset, abs=1e-15)  # direction E


@pytest.mark.parametrize("qubits, index, heading", [
    ((), 0, 0.0), ((9,), 1, math.pi / 8), ((8,), 2, math.pi / 4), ((7,), 4, math.pi / 2),
    ((6,), 8, -math.pi), ((6, 7, 8, 9), 15, -math.pi / 8)])
def test_orientation_group(qubits: tuple[int, ...], index: int, heading: float) -> None:
    d = decode(key_with_x(qubits), POSE)
    assert d.orient_index == index
    assert d.heading == pytest.approx(heading, abs=1e-15)
    assert d.target.theta == d.heading
    assert d.distance_index == d.adjust_index == d.direction == 0


def test_target_hand_computed() -> None:
    # N (qubit 1), distance 3 (qubits 2, 3 -> step 4), adjustment 0 (-3pi/16), heading 4 (pi/2)
    d = decode(key_with_x((1, 2, 3, 7)), Pose(5.0, 5.0, 0.0))
    assert d.move_angle == pytest.approx(5 * math.pi / 16)
    assert d.target.x == pytest.approx(5.0 + 2.222280932078408, abs=1e-12)
    assert d.target.y == pytest.approx(5.0 + 3.325878449210181, abs=1e-12)
    assert d.target.theta == pytest.approx(math.pi / 2)
    json.dumps(d.to_dict())
    assert d.to_dict()["target"] == list(d.target)


def test_default_move_directions_evenly_spaced() -> None:
    lay = QubitLayout()
    offs = DecodeTables().offset_table(lay)
    angles = sorted((a + o) % (2 * math.pi) for a in DIRECTION_ANGLES for o in offs)
    assert len(angles) == 16
    gaps = np.diff(angles + [angles[0] + 2 * math.pi])
    np.testing.assert_allclose(gaps, math.pi / 8, atol=1e-12)
    # each main direction covers its own quadrant, symmetric about the axis
    assert sum(offs) == pytest.approx(0.0, abs=1e-15)
    assert max(abs(o) for o in offs) < math.pi / 4


def test_tables_derive_from_qp() -> None:
    t = DecodeTables()
    lay3 = QubitLayout.paper(3)
    assert t.step_table(lay3) == (2.0, 4.0)
    assert t.offset_table(lay3) == pytest.approx((-math.pi / 8, math.pi / 8))
    assert len(t.heading_table(lay3)) == 8
    assert DecodeTables.for_camera(8.0).step_table(QubitLayout()) == (1.0, 2.0, 3.0, 4.0)
    assert DecodeTables.for_camera(10.0, fraction=0.4).step_table(lay3) == (2.0, 4.0)


def test_tables_options_and_validation() -> None:
    t = DecodeTables.from_dict({"steps": [0.5, 1, 1.5, 2]})
    assert t.steps == (0.5, 1, 1.5, 2)
    assert decode(key_with_x((2, 3)), POSE, tables=t).step == 2.0
    assert DecodeTables.from_dict(t.to_dict()) == t
    with pytest.raises(ConfigError):
        decode(key_with_x(()), POSE, tables=DecodeTables(steps=(1.0, 2.0)))
    with pytest.raises(ConfigError):
        DecodeTables(max_step=0.0)
    with pytest.raises(ConfigError):
        DecodeTables(steps=(1.0, -1.0, 2.0, 3.0))
    with pytest.raises(ConfigError):
        DecodeTables.from_dict({"step": [1]})


@pytest.mark.parametrize("bad", ["", "012", "00000 00001", "000000001", 5])
def test_bad_bitstrings(bad: object) -> None:
    with pytest.raises(ConfigError):
        decode(bad, POSE)  # type: ignore[arg-type]


@pytest.mark.parametrize("q_p", [3, 4])
def test_heading_bits_round_trip(q_p: int) -> None:
    lay = QubitLayout.paper(q_p)
    table = DecodeTables().heading_table(lay)
    spacing = 2 * math.pi / len(table)
    for k, h in enumerate(table):
        for jitter in (0.0, 0.4 * spacing, -0.4 * spacing):
            bits = heading_bits(h + jitter, layout=lay)
            assert len(bits) == q_p
            assert int("".join(map(str, bits)), 2) == k  # element 0 is the MSB
            key = key_with_x(tuple(q for q, b in zip(lay.orient, bits, strict=True) if b),
                             lay.n_qubits)
            assert decode(key, POSE, layout=lay).heading == pytest.approx(h)


def test_heading_bits_wraps_around() -> None:
    assert heading_bits(math.pi - 0.01) == (1, 0, 0, 0)
    assert heading_bits(-math.pi + 0.01) == (1, 0, 0, 0)
    assert heading_bits(2 * math.pi - 0.1) == (0, 0, 0, 0)
    assert heading_bits(-math.pi / 8) == (1, 1, 1, 1)
