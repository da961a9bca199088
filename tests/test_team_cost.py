"""The team cost: batch evaluation against a double loop, the joint diagonal's register order,
the union and pairwise gains, the synthetic instances and the map builder."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hqcnbv.errors import ConfigError
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.gain import view_gain
from hqcnbv.planners.team import (
    SyntheticSpec,
    TeamCost,
    assignment_index,
    build_team_cost,
    index_assignment,
    overlap_fraction,
    synthetic_instance,
)
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose


def _random_cost(k: int, b: int, seed: int) -> TeamCost:
    rng = np.random.default_rng(seed)
    n = 1 << b
    u = rng.normal(size=(k, n))
    w = tuple(rng.random((n, n)) for _ in range(k * (k - 1) // 2))
    return TeamCost(u, w)


def _double_loop(cost: TeamCost, x: tuple[int, ...]) -> float:
    total = sum(float(cost.u[i, c]) for i, c in enumerate(x))
    for p, (i, j) in enumerate(cost.pairs):
        total += float(cost.w[p][x[i], x[j]])
    return total


@given(st.integers(1, 4), st.integers(1, 3), st.integers(0, 10_000))
def test_batch_evaluation_equals_double_loop(k: int, b: int, seed: int) -> None:
    cost = _random_cost(k, b, seed)
    xs = list(itertools.product(range(1 << b), repeat=k))
    batch = np.asarray(cost.evaluate(np.array(xs)))
    ref = np.array([_double_loop(cost, x) for x in xs])
    assert np.allclose(batch, ref, rtol=0, atol=1e-12)
    assert cost.evaluate(xs[-1]) == pytest.approx(ref[-1], abs=1e-12)


@pytest.mark.parametrize(("k", "b"), [(1, 3), (2, 2), (3, 2), (4, 2), (3, 3)])
def test_diagonal_register_order(k: int, b: int) -> None:
    cost = _random_cost(k, b, 7)
    diag = cost.diagonal()
    assert diag.n_qubits == k * b
    for x in itertools.product(range(1 << b), repeat=k):
        idx = sum(c << (i * b) for i, c in enumerate(x))
        assert int(assignment_index(x, b)) == idx
        assert tuple(index_assignment(idx, k, b)) == x
        # qubit i b + q is bit q of x_i
        bits = diag.bitstring(idx)[::-1]
        assert all(int(bits[i * b + q]) == (x[i] >> q) & 1 for i in range(k) for q in range(b))
        assert diag.values[idx] == pytest.approx(_double_loop(cost, x), abs=1e-12)


def test_table_cap_and_bad_input() -> None:
    cost = _random_cost(3, 2, 0)
    with pytest.raises(ConfigError):
        cost.diagonal(max_qubits=5)
    with pytest.raises(ConfigError):
        TeamCost(np.zeros((2, 3)), (np.zeros((3, 3)),))
    with pytest.raises(ConfigError):
        TeamCost(np.zeros((2, 4)), ())
    with pytest.raises(ConfigError):
        cost.evaluate([0, 1])
    with pytest.raises(ConfigError):
        cost.evaluate([0, 1, 4])
    again = TeamCost.from_dict(cost.to_dict())
    assert np.array_equal(again.table(), cost.table())


def test_union_and_pairwise_gain() -> None:
    cells = ((np.array([0, 1, 2]), np.array([5])), (np.array([1, 2, 3]), np.array([9])),
             (np.array([2, 3, 4]), np.array([5])))
    ov = []
    for i, j in ((0, 1), (0, 2), (1, 2)):
        ov.append(np.array([[np.intersect1d(a, c).size for c in cells[j]] for a in cells[i]]))
    gains = np.array([[3, 1], [3, 1], [3, 1]])
    cost = TeamCost(np.zeros((3, 2)), tuple(np.zeros((2, 2)) for _ in range(3)), gains=gains,
                    cells=cells, overlaps=tuple(ov))
    # cell 2 is seen by all three views: the pairwise estimate subtracts it three times
    assert cost.union_gain((0, 0, 0)) == 5
    assert cost.pairwise_gain((0, 0, 0)) == 9 - (2 + 1 + 2)
    assert cost.union_gain((1, 1, 1)) == 2 and cost.pairwise_gain((1, 1, 1)) == 3 - 1


def test_synthetic_instances_overlap_and_determinism() -> None:
    spec = SyntheticSpec(n_robots=4, bits=5)
    a = synthetic_instance(spec, np.random.default_rng(3))
    b = synthetic_instance(spec, np.random.default_rng(3))
    assert np.array_equal(a.table(), b.table())
    assert 0.3 < overlap_fraction(a) < 0.65
    # w is cells shared over the gain scale (plus conflicts): every overlap is counted
    assert a.overlaps is not None and a.cells is not None
    i, j = a.pairs[0]
    shared = np.intersect1d(a.cells[i][3], a.cells[j][5]).size
    assert a.overlaps[0][3, 5] == shared
    x = (3, 5, 0, 0)
    assert a.pairwise_gain(x) <= sum(int(a.gains[r, c]) for r, c in enumerate(x))  # type: ignore[index]
    padded = synthetic_instance(SyntheticSpec(n_robots=2, bits=3, n_used=5), 0)
    assert padded.used is not None and padded.used.sum() == 10
    assert padded.u[:, 5:].min() > padded.u[:, :5].max()


def test_build_from_map() -> None:
    res = 0.25
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[:, :22] = 0
    m[14:20, 8:12] = OCCUPIED
    camera = Camera(fov=2 * math.pi / 3, range=4.0)
    ctx = PlanningContext(10.0, 10.0, res, camera, MotionModel(10.0, 10.0, res))
    poses = [Pose(2.125, 6.125, 0.0), Pose(3.125, 2.125, 0.0)]
    prob = build_team_cost(m, poses, ctx, position_bits=3, heading_bits=2)
    assert prob is not None
    cost = prob.cost
    assert (cost.n_robots, cost.bits) == (2, 5)
    assert cost.cells is not None and cost.gains is not None
    for i in range(2):
        t = prob.tables[i]
        for c in np.flatnonzero(t.gain > 0)[:6]:
            p = prob.candidates[i].positions[int(t.position[c])]
            pose = Pose(p.x, p.y, float(prob.candidates[i].headings[t.heading[c]]))
            # a view's cell set is what its gain counts
            assert cost.cells[i][c].size == view_gain(m, pose, camera, res)
        # eq. 1 with E over the team's largest gain, away from the other robot's pose
        good = t.gain > 0
        scale = max(tt.gain_scale for tt in prob.tables)
        wt = t.weights
        ref = -t.gain / scale + wt.lambda_m * t.path / t.path_scale + wt.lambda_s * t.safety
        other = poses[1 - i]
        far = np.array([math.hypot(prob.candidates[i].positions[int(t.position[c])].x - other.x,
                                   prob.candidates[i].positions[int(t.position[c])].y - other.y)
                        >= prob.separation if good[c] else False for c in range(t.j.size)])
        assert far.any()
        assert np.allclose(cost.u[i][far], ref[far], atol=1e-12)
        assert cost.u[i][~good].min() > cost.u[i][good & far].max()
    # two goals closer than two clearances conflict
    assert prob.separation == pytest.approx(2 * ctx.motion.radius)


def test_pairmax_travel_is_twice_the_longest_move_for_two_robots() -> None:
    res = 0.25
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[:, :22] = 0
    m[14:20, 8:12] = OCCUPIED
    ctx = PlanningContext(10.0, 10.0, res, Camera(fov=2 * math.pi / 3, range=4.0),
                          MotionModel(10.0, 10.0, res))
    poses = [Pose(2.125, 6.125, 0.0), Pose(3.125, 2.125, 0.0)]
    plain = build_team_cost(m, poses, ctx, position_bits=3, heading_bits=2)
    pm = build_team_cost(m, poses, ctx, position_bits=3, heading_bits=2, travel="pairmax")
    assert plain is not None and pm is not None
    t = [np.where(tb.gain > 0, tb.weights.lambda_m * tb.path / tb.path_scale, 0.0)
         for tb in plain.tables]
    good = [tb.gain > 0 for tb in plain.tables]
    np.testing.assert_array_equal(pm.cost.u, plain.cost.u)
    checked = 0
    for a, b in itertools.product(range(32), repeat=2):
        if not (good[0][a] and good[1][b]) or plain.cost.w[0][a, b] > 1.0:
            continue  # padding or a clearance conflict (its penalty differs)
        # own travel terms plus the spread: t_0 + t_1 + |t_0 - t_1| = 2 max(t_0, t_1)
        extra = float(pm.cost.evaluate((a, b)) - plain.cost.evaluate((a, b)))
        assert extra == pytest.approx(2 * max(t[0][a], t[1][b]) - t[0][a] - t[1][b], abs=1e-12)
        checked += 1
    assert checked > 100
    with pytest.raises(ValueError, match="travel"):
        build_team_cost(m, poses, ctx, position_bits=3, heading_bits=2, travel="mean")
