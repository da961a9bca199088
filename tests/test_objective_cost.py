"""``J`` of the objective formulation against a brute-force computation, the code layout, the
penalties of uninformative and unused codes, and ``H_J``'s diagonal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.gain import even_headings, view_gain
from hqcnbv.planners.hqc.objective.candidates import CandidateRules, candidate_set
from hqcnbv.planners.hqc.objective.cost import (
    CostWeights,
    build_cost,
    code_maps,
    code_of,
    wedge_cells,
)
from hqcnbv.quantum.diagonal import walsh_pauli_op
from hqcnbv.quantum.encoding import QubitLayout, bits_of_index, group_value
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

RES = 0.25


def _small_world() -> tuple[np.ndarray, Pose, PlanningContext]:
    """A 10 x 10 area: the left part known free with a known box, the rest unknown."""
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[:, :22] = 0
    m[14:20, 8:12] = OCCUPIED
    m[30:34, 4:6] = OCCUPIED
    camera = Camera(fov=2 * math.pi / 3, range=4.0)
    motion = MotionModel(10.0, 10.0, RES)
    return m, Pose(2.125, 6.125, 0.0), PlanningContext(10.0, 10.0, RES, camera, motion)


def _brute_force(m, positions, ctx, w, pb, hb):  # type: ignore[no-untyped-def]
    """J on every code, each term from its definition, one pose at a time."""
    headings = even_headings(1 << hb)
    occ_r, occ_c = np.nonzero(m == OCCUPIED)
    n = pb + hb
    rows = []
    for k in range(1 << n):
        bits = bits_of_index(k, n)
        pos = group_value(bits, tuple(range(pb)))
        head = group_value(bits, tuple(range(pb, n)))
        if pos >= len(positions):
            rows.append(None)
            continue
        p = positions[pos]
        gain = view_gain(m, Pose(p.x, p.y, float(headings[head])), ctx.camera, ctx.resolution)
        cx, cy = (p.cell[1] + 0.5) * RES, (p.cell[0] + 0.5) * RES
        clear = min(cx, cy, ctx.width - cx, ctx.height - cy,
                    *np.hypot((occ_c + 0.5) * RES - cx, (occ_r + 0.5) * RES - cy))
        rows.append((gain, p.distance, max(0.0, 1.0 - clear / w.safe_distance)))
    gmax = max(r[0] for r in rows if r is not None)
    scale = gmax if w.gain_norm == "max" else wedge_cells(ctx.camera, ctx.resolution)
    j = [None if r is None or r[0] == 0 else
         -r[0] / scale + w.lambda_m * r[1] / w.path_scale + w.lambda_s * r[2] for r in rows]
    good = [v for v in j if v is not None]
    hi, lo = max(good), min(good)
    step = w.penalty * (hi - lo)
    return np.array([v if v is not None else (hi + step if rows[k] is not None else
                                              hi + 2 * step) for k, v in enumerate(j)])


@pytest.mark.parametrize("gain_norm", ["max", "wedge"])
def test_j_equals_a_brute_force_computation(gain_norm: str) -> None:
    m, pose, ctx = _small_world()
    pb, hb = 3, 3
    cands = candidate_set(m, (pose.x, pose.y), ctx, CandidateRules(ring_radii=(1.0, 2.5)),
                          n_keep=1 << pb, n_headings=1 << hb)
    assert len(cands.positions) == 8
    w = CostWeights(0.3, 0.2, gain_norm, 4.0, 1.5, 0.5)
    cost = build_cost(cands.positions, w, position_bits=pb, heading_bits=hb,
                      camera=ctx.camera, resolution=RES)
    want = _brute_force(m, cands.positions, ctx, w, pb, hb)
    np.testing.assert_allclose(cost.j, want, rtol=0, atol=1e-12)
    assert cost.informative.sum() > 10 and (~cost.informative).sum() > 0
    # the positions are ranked by their best gain
    best = [p.best_gain for p in cands.positions]
    assert best == sorted(best, reverse=True) and best[-1] > 0


def test_unused_codes_are_penalised_above_every_real_one() -> None:
    m, pose, ctx = _small_world()
    cands = candidate_set(m, (pose.x, pose.y), ctx, CandidateRules(ring_radii=(1.5,),
                                                                  ring_bearings=4),
                          n_keep=16, n_headings=4)
    n = len(cands.positions)
    assert 1 < n < 16  # room for unused codes
    cost = build_cost(cands.positions, CostWeights(0.1, 0.05, "max", 4.0, 1.0, 0.5),
                      position_bits=4, heading_bits=2, camera=ctx.camera, resolution=RES)
    pos, _ = code_maps(4, 2)
    np.testing.assert_array_equal(cost.used, pos < n)
    real, unused = cost.j[cost.used], cost.j[~cost.used]
    assert unused.min() > real.max()
    informative = cost.j[cost.informative]
    silent = cost.j[cost.used & ~cost.informative]
    assert silent.size and silent.min() > informative.max()
    assert cost.high == informative.max() and cost.low == informative.min()
    span = cost.high - cost.low
    np.testing.assert_allclose(unused, cost.high + span)
    np.testing.assert_allclose(silent, cost.high + 0.5 * span)
    best = cost.diagonal.argmin
    assert cost.diagonal.rank(best) == 0 and cost.used[best]
    u = cost.diagonal.unit().values
    assert u.min() == 0.0 and u.max() == 1.0
    assert int(np.argmin(u)) == best
    np.testing.assert_array_equal(np.argsort(u, kind="stable"), np.argsort(cost.j, kind="stable"))


def test_code_layout_matches_the_qubit_groups() -> None:
    layout = QubitLayout.paper(4)
    pos, head = code_maps(6, 4)
    position_qubits = (*layout.dir, *layout.dist, *layout.adj)
    for k in range(1024):
        bits = bits_of_index(k, 10)
        assert pos[k] == group_value(bits, position_qubits)
        assert head[k] == group_value(bits, layout.orient)
        assert code_of(int(pos[k]), int(head[k]), 6, 4) == k


@given(st.lists(st.floats(-5, 5, allow_nan=False), min_size=64, max_size=64))
def test_walsh_operator_has_j_on_its_diagonal(values: list[float]) -> None:
    j = np.array(values)
    op = walsh_pauli_op(j)
    assert op.num_qubits == 6
    np.testing.assert_allclose(np.real(op.to_matrix(sparse=True).diagonal()), j, atol=1e-9)
    assert np.allclose(op.to_matrix(sparse=True).toarray(), np.diag(j), atol=1e-9)


def test_h_j_of_a_planning_step_has_j_on_its_diagonal() -> None:
    m, pose, ctx = _small_world()
    cands = candidate_set(m, (pose.x, pose.y), ctx, CandidateRules(), n_keep=64,
                          n_headings=16)
    cost = build_cost(cands.positions, CostWeights(0.1, 0.05, "max", 4.0, 1.0, 0.5),
                      position_bits=6, heading_bits=4, camera=ctx.camera, resolution=RES)
    op = walsh_pauli_op(cost.j)
    assert all(set(label) <= {"I", "Z"} for label in op.paulis.to_labels())
    np.testing.assert_allclose(np.real(op.to_matrix(sparse=True).diagonal()), cost.j,
                               atol=1e-9)
