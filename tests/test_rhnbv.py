"""Tests of the rhnbv planner (receding-horizon NBV after nbvplanner)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.loop.explore import explore
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners import make_planner
from hqcnbv.planners.base import Observation, PlanningContext
from hqcnbv.planners.gain import view_gain
from hqcnbv.planners.rhnbv import RhnbvOptions, RhnbvPlanner, RrtTree, branch_gain
from hqcnbv.sensor.camera import Camera
from hqcnbv.testing import check_planner
from hqcnbv.world.grid import FREE, OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import load_scene


def _context(size: float = 10.0) -> PlanningContext:
    return PlanningContext(size, size, 0.25, Camera(), MotionModel(size, size, 0.25, 0.25))


def _obs(m: np.ndarray, pose: Pose, ctx: PlanningContext, view: int = 1) -> Observation:
    ro = m.view()
    ro.setflags(write=False)
    return Observation(ro, pose, view, ctx)


def test_branch_gain_on_a_hand_built_tree():
    tree = RrtTree(Pose(0.0, 0.0, 0.0), lam=0.5)
    a = tree.add(3.0, 4.0, 0.0, 0, 10.0)        # d = 5
    b = tree.add(3.0, 7.0, 1.0, a, 20.0)        # d = 8
    assert tree.distance[a] == 5.0 and tree.distance[b] == 8.0
    assert tree.value[a] == pytest.approx(10.0 * math.exp(-2.5), rel=1e-15)
    assert tree.value[b] == pytest.approx(10.0 * math.exp(-2.5) + 20.0 * math.exp(-4.0),
                                          rel=1e-15)
    assert tree.best == b                        # 1.18714 > 0.82085
    c = tree.add(1.0, 0.0, 0.0, 0, 2.0)          # d = 1: 2 e^-0.5 = 1.21306 beats b
    assert tree.value[c] == pytest.approx(1.2130613194252668, rel=1e-15)
    assert tree.best == c
    assert tree.branch(b) == [a, b] and tree.branch(c) == [c]
    assert tree.nearest(2.9, 6.0) == b
    assert branch_gain(1.0, 4.0, 2.0, 0.25) == pytest.approx(1.0 + 4.0 * math.exp(-0.5))
    # the root's branch gain is the zero-gain threshold, and only a larger one counts
    t2 = RrtTree(Pose(0.0, 0.0, 0.0), zero_gain=3.0, lam=0.0)
    t2.add(1.0, 0.0, 0.0, 0, 0.0)
    assert not t2.gain_found and t2.best == -1
    t2.add(2.0, 0.0, 0.0, 1, 1.0)
    assert t2.gain_found and t2.value[2] == 4.0


def _half_known_map() -> np.ndarray:
    """10 x 10 units: the left half known free, the right half unknown."""
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[:, :20] = FREE
    return m


def test_first_edge_is_executed_and_the_rest_reinserted():
    ctx = _context()
    m = _half_known_map()
    p = RhnbvPlanner(RhnbvOptions(extension_range=1.5, degressive_coeff=0.0, initial_turns=0))
    p.reset(ctx, np.random.default_rng(3))
    prop = p.plan(_obs(m, Pose(1.0, 5.0, 0.0), ctx))
    tree = p.tree
    branch = tree.branch(tree.best)
    assert len(branch) >= 2                      # precondition of this test
    assert not prop.done
    assert tuple(prop.pose) == tuple(tree.pose(branch[0]))
    assert prop.via == ()
    assert p.memory == [tree.pose(i) for i in branch[1:]]
    assert prop.diagnostics["branch_depth"] == len(branch)
    assert prop.diagnostics["best_gain"] == tree.best_value
    assert prop.diagnostics["branch_length"] == tree.distance[tree.best]
    assert prop.diagnostics["first_node_gain"] == tree.node_gain[branch[0]]
    assert p.history == [Pose(1.0, 5.0, 0.0)]
    # each gain is the visible-unknown count of gain.py
    for i in range(1, len(tree)):
        assert tree.node_gain[i] == view_gain(m, tree.pose(i), ctx.camera, 0.25,
                                              blocking=m == OCCUPIED)
    # next step from the executed node, on the same map: the memory comes back first, intact
    memory = list(p.memory)
    prop2 = p.plan(_obs(m, prop.pose, ctx, 2))
    t2 = p.tree
    assert prop2.diagnostics["reinserted"] == len(memory)
    for k, pose in enumerate(memory, start=1):
        assert t2.pose(k) == pose
        assert t2.parent[k] == k - 1             # the chain is rebuilt under the new root
    assert t2.node_gain[1] == tree.node_gain[branch[1]]


def test_reinserted_nodes_are_revalidated():
    ctx = _context()
    m = _half_known_map()
    p = RhnbvPlanner(RhnbvOptions(extension_range=1.5, degressive_coeff=0.0, initial_turns=0))
    p.reset(ctx, np.random.default_rng(3))
    prop = p.plan(_obs(m, Pose(1.0, 5.0, 0.0), ctx))
    assert len(p.memory) >= 1
    blocked = m.copy()
    blocked[:, :] = UNKNOWN                      # nothing is known free but the footprint
    fr, fc, _ = ctx.motion.swept_cells((prop.pose.x, prop.pose.y), (prop.pose.x, prop.pose.y))
    blocked[fr, fc] = FREE
    p2 = RhnbvPlanner(p.options)
    p2.reset(ctx, np.random.default_rng(0))
    p2.memory = list(p.memory)
    p2.history = [Pose(1.0, 5.0, 0.0)]
    out = p2.plan(_obs(blocked, prop.pose, ctx, 2))
    assert out.diagnostics["reinserted"] == 0
    assert out.diagnostics["tree_size"] == 0
    assert out.diagnostics["reason"] == "back_to_previous"
    assert tuple(out.pose) == (1.0, 5.0, 0.0)


def test_done_on_a_fully_known_map():
    ctx = _context()
    m = np.full((40, 40), FREE, dtype=np.int8)
    p = RhnbvPlanner(RhnbvOptions(initial_iterations=5, cutoff_iterations=20, initial_turns=0))
    p.reset(ctx, np.random.default_rng(0))
    prop = p.plan(_obs(m, Pose(5.0, 5.0, 0.0), ctx))
    assert prop.done
    assert prop.diagnostics["reason"] == "no_gain"
    assert prop.diagnostics["tree_size"] == 21   # nbvplanner: gives up once nodes > cutoff
    assert prop.diagnostics["best_gain"] == 0.0


def test_explores_s1():
    ep = explore(load_scene("S1"), make_planner("rhnbv"), max_views=5, seed=0)
    assert len(ep.views) == 5
    cov = [v.coverage for v in ep.views]
    assert all(b > a for a, b in zip(cov, cov[1:], strict=False))
    opts = RhnbvOptions()
    # the initialization motion: two turns in place cover every heading with a 120-degree FOV
    assert [v.diagnostics.get("reason") for v in ep.views[1:3]] == ["initialization"] * 2
    assert all((v.x, v.y) == (ep.views[0].x, ep.views[0].y) for v in ep.views[1:3])
    for v in ep.views[3:]:
        assert not v.fallback                    # edges are valid under the loop's own rule
        assert v.step_length <= opts.extension_range + 1e-9
        assert v.diagnostics["tree_size"] >= opts.initial_iterations
        assert v.diagnostics["best_gain"] > 0.0
    again = explore(load_scene("S1"), make_planner("rhnbv"), max_views=5, seed=0)
    assert [(v.x, v.y, v.theta) for v in again.views] == [(v.x, v.y, v.theta) for v in ep.views]


def test_conformance():
    check_planner("rhnbv", scenes=("S2",), max_views=3)


def test_options():
    with pytest.raises(ConfigError):
        RhnbvOptions(initial_iterations=50, cutoff_iterations=10)
    with pytest.raises(ConfigError):
        RhnbvOptions(extension_range=0.0)
    o = RhnbvOptions.from_dict({"degressive_coeff": 1, "cutoff_iterations": 100})
    assert o.degressive_coeff == 1.0 and RhnbvOptions.from_dict(o.to_dict()) == o
