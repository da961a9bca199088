"""The ``frontier`` planner: cost, goal choice, blacklisting, termination and a short episode."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.loop import explore
from hqcnbv.motion import MotionModel
from hqcnbv.planners import Observation, PlanningContext, make_planner
from hqcnbv.planners.frontier import FrontierOptions, FrontierPlanner, unknown_heading
from hqcnbv.planners.gain import even_headings, view_gain
from hqcnbv.planners.geometry import traversable_mask
from hqcnbv.sensor import Camera
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN, Pose, load_scene

RES = 0.25


def _context(shape: tuple[int, int]) -> PlanningContext:
    w, h = shape[1] * RES, shape[0] * RES
    return PlanningContext(w, h, RES, Camera(), MotionModel(w, h, RES, clearance=0.25))


def _room() -> np.ndarray:
    """A walled 20 x 20-cell room (rows/cols 10..29) in unknown space with two openings.

    Left: 3 cells (rows 18..20 of the wall column 9) -> frontier cells (18..20, 10), 0.75 long.
    Right: 12 cells (rows 14..25 of wall column 30) -> frontier cells (14..25, 29), 3 long.
    """
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[9:31, 9:31] = OCCUPIED
    m[10:30, 10:30] = FREE
    m[18:21, 9] = UNKNOWN
    m[14:26, 30] = UNKNOWN
    return m


def _centre(r: int, c: int) -> tuple[float, float]:
    return ((c + 0.5) * RES, (r + 0.5) * RES)


def _planner(**kw: object) -> FrontierPlanner:
    p = FrontierPlanner(FrontierOptions.from_dict(kw))
    p.reset(_context((40, 40)), np.random.default_rng(0))
    return p


def _obs(m: np.ndarray, xy: tuple[float, float], view: int = 1) -> Observation:
    m = m.copy()
    m.setflags(write=False)
    return Observation(m, Pose(xy[0], xy[1], 0.0), view, _context(m.shape))


ROBOT = _centre(19, 13)


def test_picks_the_cheapest_frontier_by_explore_lite_cost() -> None:
    m = _room()
    prop = _planner().plan(_obs(m, ROBOT))
    d = prop.diagnostics
    assert not prop.done
    assert d["n_frontiers"] == 2 and d["n_reachable_frontiers"] == 2
    # left: goal (19, 11), path 2 cells = 0.5; cost 3 * 0.5 - 1 * 3 cells = -1.5
    # (right: 3 * 3.75 - 12 = -0.75)
    assert d["goal_cell"] == [19, 11]
    assert math.isclose(d["path_distance"], 0.5)
    assert math.isclose(d["cost"], -1.5)
    assert (prop.pose.x, prop.pose.y) == _centre(19, 11)
    motion = _context(m.shape).motion
    assert motion.path_is_valid(m, [ROBOT, *prop.via, (prop.pose.x, prop.pose.y)])
    # heading="gain": the heading of 16 with the most visible unknown cells (view_gain)
    gains = [view_gain(m, Pose(prop.pose.x, prop.pose.y, th), Camera(), RES)
             for th in even_headings(16)]
    assert view_gain(m, prop.pose, Camera(), RES) == max(gains) > 0


def test_a_larger_gain_scale_prefers_the_long_far_frontier() -> None:
    m = _room()
    prop = _planner(gain_scale=10.0).plan(_obs(m, ROBOT))
    d = prop.diagnostics
    # right: centroid row 19.5 -> first nearest cell (19, 29); goal (19, 28), 15 cells = 3.75
    # cost 3 * 3.75 - 10 * 12 = -108.75 (left: 1.5 - 30 = -28.5)
    assert d["goal_cell"] == [19, 28]
    assert math.isclose(d["cost"], -108.75)
    assert math.isclose(d["frontier_size"], 12)
    motion = _context(m.shape).motion
    assert motion.path_is_valid(m, [ROBOT, *prop.via, (prop.pose.x, prop.pose.y)])


def test_euclidean_distance_option_uses_the_nearest_frontier_cell() -> None:
    m = _room()
    prop = _planner(distance="euclidean").plan(_obs(m, ROBOT))
    # straight-line distance from (19, 13) to frontier cell (19, 10): 3 cells = 0.75
    assert math.isclose(prop.diagnostics["distance"], 0.75)
    assert math.isclose(prop.diagnostics["cost"], 3 * 0.75 - 3)


def test_length_size_option_uses_units() -> None:
    m = _room()
    d = _planner(size="length").plan(_obs(m, ROBOT)).diagnostics
    # left: 3 * 0.5 - 0.75 = 0.75; right: 3 * 3.75 - 3.0 = 8.25
    assert d["goal_cell"] == [19, 11] and math.isclose(d["cost"], 0.75)
    d = _planner(size="length", potential_scale=0.15).plan(_obs(m, ROBOT)).diagnostics
    # left: 0.075 - 0.75 = -0.675; right: 0.5625 - 3.0 = -2.4375
    assert d["goal_cell"] == [19, 28] and math.isclose(d["cost"], -2.4375)


def test_unreached_goal_is_blacklisted() -> None:
    m = _room()
    p = _planner()
    first = p.plan(_obs(m, ROBOT))
    assert first.diagnostics["goal_cell"] == [19, 11]
    # the robot did not get there (as after the loop's fallback): blacklist, pick the other
    second = p.plan(_obs(m, ROBOT, 2))
    assert second.diagnostics["blacklisted_unreached"] == first.diagnostics["centroid"]
    assert second.diagnostics["goal_cell"] == [19, 28]
    assert p.blacklist == (tuple(first.diagnostics["centroid"]),)
    assert second.diagnostics["n_skipped_blacklisted"] == 1


def test_goal_without_progress_is_blacklisted() -> None:
    m = _room()
    p = _planner()
    first = p.plan(_obs(m, ROBOT))
    goal = (first.pose.x, first.pose.y)
    # at the goal with an unchanged map: the distance fell (0.5 -> 0), explore_lite counts it
    # as progress and keeps the goal for one more view
    second = p.plan(_obs(m, goal, 2))
    assert second.diagnostics["goal_cell"] == [19, 11]
    assert "blacklisted_no_progress" not in second.diagnostics
    # still there, still unchanged: no progress -> blacklisted, the other frontier is chosen
    third = p.plan(_obs(m, goal, 3))
    assert third.diagnostics["blacklisted_no_progress"] == [first.diagnostics["centroid"]]
    assert third.diagnostics["goal_cell"] == [19, 28]


def test_done_when_no_reachable_frontier() -> None:
    m = _room()
    m[18:21, 9] = OCCUPIED
    m[14:26, 30] = OCCUPIED
    # a separate, walled pocket with a frontier, unreachable from the room
    m[1:6, 1:6] = FREE
    m[0:7, 6] = OCCUPIED
    m[6, 0:7] = OCCUPIED
    prop = _planner().plan(_obs(m, ROBOT))
    assert prop.done
    assert prop.diagnostics["reason"] == "no reachable frontier left"
    assert prop.diagnostics["n_frontiers"] >= 1 and prop.diagnostics["n_reachable_frontiers"] == 0


def test_done_when_no_frontier_and_when_all_blacklisted() -> None:
    m = np.full((20, 20), OCCUPIED, dtype=np.int8)
    m[1:19, 1:19] = FREE
    p = FrontierPlanner()
    p.reset(_context(m.shape), np.random.default_rng(0))
    prop = p.plan(_obs(m, _centre(5, 5)))
    assert prop.done and prop.diagnostics["reason"] == "no frontier left"
    room = _room()
    q = _planner()
    q.plan(_obs(room, ROBOT))
    q.plan(_obs(room, ROBOT, 2))      # blacklists the left frontier (not reached)
    last = q.plan(_obs(room, ROBOT, 3))  # and now the right one (not reached either)
    assert last.done and last.diagnostics["reason"] == "every reachable frontier is blacklisted"


def test_goal_is_traversable_even_though_frontier_cells_are_not() -> None:
    m = _room()
    prop = _planner().plan(_obs(m, ROBOT))
    motion = _context(m.shape).motion
    t = traversable_mask(m, motion)
    r, c = prop.diagnostics["goal_cell"]
    assert t[r, c] and not t[19, 10]
    assert math.isclose(prop.diagnostics["snap"], RES)


def test_unknown_heading_points_at_the_unknown_side() -> None:
    m = np.full((40, 40), FREE, dtype=np.int8)
    m[:, 30:] = UNKNOWN
    th = unknown_heading(m, 5.0, 5.0, Camera(), RES)
    assert th is not None and abs(th) < 1e-9
    assert unknown_heading(np.full((8, 8), FREE, dtype=np.int8), 1.0, 1.0, Camera(), RES) is None


def test_options_are_checked_and_round_trip() -> None:
    o = FrontierOptions(potential_scale=2.0, heading="unknown")
    assert FrontierOptions.from_dict(o.to_dict()) == o
    with pytest.raises(ConfigError):
        FrontierOptions(heading="north")
    with pytest.raises(ConfigError):
        FrontierOptions(progress_views=0)
    with pytest.raises(ConfigError):
        FrontierOptions(distance="manhattan")


def test_explores_s1_with_valid_paths_and_no_fallback() -> None:
    scene = load_scene("S1")
    ep = explore(scene, make_planner("frontier"), max_views=6, seed=0)
    assert len(ep.views) == 6
    assert not any(v.fallback for v in ep.views)
    cov = [v.coverage for v in ep.views]
    assert cov[-1] > cov[0] and all(b >= a for a, b in zip(cov, cov[1:], strict=False))
    # the executed path is the planned one: every view ends where the planner said
    for v in ep.views[1:]:
        assert v.planned is not None and (v.x, v.y) == v.planned[:2]
        assert v.diagnostics["n_frontiers"] >= 1
