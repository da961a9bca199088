"""The ``greedy`` planner (classical next-best view)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.loop import explore
from hqcnbv.motion import MotionModel
from hqcnbv.planners import Observation, PlanningContext, make_planner
from hqcnbv.planners.gain import even_headings, view_gain
from hqcnbv.planners.greedy import GreedyOptions, GreedyPlanner
from hqcnbv.planners.paths import reachable_distances
from hqcnbv.sensor import Camera
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN, Pose, load_scene

RES = 0.25


def _context(shape: tuple[int, int], camera: Camera | None = None) -> PlanningContext:
    w, h = shape[1] * RES, shape[0] * RES
    return PlanningContext(w, h, RES, camera or Camera(),
                           MotionModel(w, h, RES, clearance=0.25))


def _obs(m: np.ndarray, pose: Pose, camera: Camera | None = None) -> Observation:
    m = m.copy()
    m.setflags(write=False)
    return Observation(m, pose, 1, _context(m.shape, camera))


def _scene_map() -> np.ndarray:
    """Known free on the left (cols 1..11), unknown on the right, a known block and walls."""
    m = np.full((24, 24), UNKNOWN, dtype=np.int8)
    m[:, 0] = OCCUPIED
    m[0, :12] = OCCUPIED
    m[23, :12] = OCCUPIED
    m[1:23, 1:12] = FREE
    m[8:12, 5:8] = OCCUPIED
    m[15:20, 14:17] = OCCUPIED  # known obstacle in the unknown part: it occludes
    return m


@pytest.mark.parametrize("weight", [0.0, 0.5])
def test_picks_the_best_candidate_over_all_reachable_viewpoints(weight: float) -> None:
    m = _scene_map()
    pose = Pose(1.625, 1.625, 0.0)
    opts = GreedyOptions(n_candidates=10_000, n_headings=8, distance_weight=weight)
    p = GreedyPlanner(opts)
    p.reset(_context(m.shape), np.random.default_rng(1))
    prop = p.plan(_obs(m, pose))
    assert not prop.done
    # brute force: every reachable cell centre and the current position, 8 headings each
    field = reachable_distances(m, pose, _context(m.shape).motion)
    best = -math.inf
    best_gain = 0
    spots = [(pose.x, pose.y, 0.0)] + [
        ((c + 0.5) * RES, (r + 0.5) * RES, float(field.distance[r, c]))
        for r, c in zip(*np.nonzero(field.reachable), strict=True)]
    for x, y, d in spots:
        for th in even_headings(8):
            g = view_gain(m, Pose(x, y, th), Camera(), RES)
            u = g * RES * RES - weight * d
            if g > 0 and u > best:
                best, best_gain = u, g
    assert math.isclose(prop.diagnostics["utility"], best, rel_tol=1e-9, abs_tol=1e-9)
    assert prop.diagnostics["gain"] == best_gain
    assert view_gain(m, prop.pose, Camera(), RES) == best_gain
    motion = _context(m.shape).motion
    assert motion.path_is_valid(m, [(pose.x, pose.y), *prop.via, (prop.pose.x, prop.pose.y)])


def test_exponential_utility() -> None:
    m = _scene_map()
    opts = GreedyOptions(n_candidates=20, utility="exponential", distance_weight=0.2)
    p = GreedyPlanner(opts)
    p.reset(_context(m.shape), np.random.default_rng(3))
    prop = p.plan(_obs(m, Pose(1.625, 1.625, 0.0)))
    d = prop.diagnostics
    assert math.isclose(d["utility"], d["gain"] * RES * RES * math.exp(-0.2 * d["path_distance"]))


def test_done_when_no_candidate_has_gain() -> None:
    m = np.full((20, 20), OCCUPIED, dtype=np.int8)
    m[1:19, 1:19] = FREE
    p = GreedyPlanner()
    p.reset(_context(m.shape), np.random.default_rng(0))
    prop = p.plan(_obs(m, Pose(2.5, 2.5, 0.0)))
    assert prop.done and prop.diagnostics["reason"] == "no candidate has positive gain"


def test_a_fruitless_viewpoint_is_not_proposed_again() -> None:
    m = _scene_map()
    p = GreedyPlanner(GreedyOptions(n_candidates=16))
    p.reset(_context(m.shape), np.random.default_rng(5))
    first = p.plan(_obs(m, Pose(1.625, 1.625, 0.0)))
    # the robot went there and the map did not change (the predicted gain was not realised)
    second = p.plan(_obs(m, first.pose))
    assert second.diagnostics["n_tabu"] == 1
    assert (second.pose.x, second.pose.y, second.pose.theta) != tuple(first.pose)
    no_tabu = GreedyPlanner(GreedyOptions(n_candidates=16, tabu=False))
    no_tabu.reset(_context(m.shape), np.random.default_rng(5))
    no_tabu.plan(_obs(m, Pose(1.625, 1.625, 0.0)))
    assert no_tabu.plan(_obs(m, first.pose)).diagnostics["n_tabu"] == 0


def test_options_are_checked_and_round_trip() -> None:
    o = GreedyOptions(n_candidates=7, max_distance=3.0)
    assert GreedyOptions.from_dict(o.to_dict()) == o
    with pytest.raises(ConfigError):
        GreedyOptions(utility="ratio")
    with pytest.raises(ConfigError):
        GreedyOptions(n_headings=0)
    with pytest.raises(ConfigError):
        GreedyOptions(max_distance=-1.0)


def test_max_distance_limits_candidates() -> None:
    m = _scene_map()
    p = GreedyPlanner(GreedyOptions(n_candidates=64, max_distance=1.0))
    p.reset(_context(m.shape), np.random.default_rng(2))
    prop = p.plan(_obs(m, Pose(1.625, 1.625, 0.0)))
    assert prop.diagnostics["path_distance"] <= 1.0 + 1e-9


def test_explores_s1_deterministically_without_fallback() -> None:
    scene = load_scene("S1")
    opts = {"n_candidates": 12, "n_headings": 8}
    a = explore(scene, make_planner("greedy", opts), max_views=4, seed=3)
    b = explore(scene, make_planner("greedy", opts), max_views=4, seed=3)
    assert [(v.x, v.y, v.theta) for v in a.views] == [(v.x, v.y, v.theta) for v in b.views]
    assert not any(v.fallback for v in a.views)
    assert a.views[-1].coverage > a.views[0].coverage
    assert all(v.diagnostics["gain"] > 0 for v in a.views[1:])
