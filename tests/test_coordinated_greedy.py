"""``coordinated-greedy``: Burgard's sequential assignment over greedy's viewpoints, checked
against a brute-force rescoring of the second robot's viewpoints on the unclaimed cells."""

from __future__ import annotations

import numpy as np

from hqcnbv.loop import TeamExplorationEnv, explore, explore_team
from hqcnbv.planners import make_planner
from hqcnbv.planners.gain import visible_unknown
from hqcnbv.planners.greedy import GreedyPlanner
from hqcnbv.world import Pose, load_scene

STARTS = (Pose(10.0, 20.0, 0.0), Pose(10.5, 20.0, 0.0))


def _first_round(name: str) -> tuple[TeamExplorationEnv, object, object]:
    env = TeamExplorationEnv(load_scene("S4", resolution=0.5), robots=2, starts=STARTS,
                             max_views=3)
    obs, _ = env.reset(seed=0)
    planner = make_planner(name)
    planner.reset_team(env.context, env.planner_rng, 2)
    return env, obs, planner.plan_team(obs)


def test_the_second_robot_takes_its_best_viewpoint_on_the_cells_left_unclaimed() -> None:
    env, obs, plan = _first_round("coordinated-greedy")
    first, second = plan.diagnostics["order"]
    # the reference: the same robots' candidates (same generators), every position rescored
    robots = [GreedyPlanner() for _ in range(2)]
    env2 = TeamExplorationEnv(load_scene("S4", resolution=0.5), robots=2, starts=STARTS,
                              max_views=3)
    obs2, _ = env2.reset(seed=0)
    for p, child in zip(robots, env2.planner_rng.spawn(2), strict=True):
        p.reset(env2.context, child)
    views = [p.candidates(obs2.robot(i)) for i, p in enumerate(robots)]
    for p, v in zip(robots, views, strict=True):
        p.score(v)
    best = [p.best(v) for p, v in zip(robots, views, strict=True)]
    assert best[first][0] >= best[second][0]
    goal = plan.proposals[first].pose
    assert goal == robots[first].propose(views[first], best[first]).pose
    m = np.asarray(obs.map)
    rows, cols = visible_unknown(m, goal, env.context.camera, env.context.resolution)
    unclaimed = m == -1
    unclaimed[rows, cols] = False
    robots[second].score(views[second], unknown=unclaimed)
    expected = robots[second].propose(views[second], robots[second].best(views[second]))
    assert plan.proposals[second].pose == expected.pose
    assert plan.diagnostics["fallbacks"] == 0


def test_coordination_lowers_the_overlap_of_two_robots_side_by_side() -> None:
    _, _, ind = _first_round("independent")
    _, _, coo = _first_round("coordinated-greedy")
    ind_gain = ind.diagnostics["union_gain"]
    coo_gain = coo.diagnostics["union_gain"]
    # side by side, greedy robots pick nearly the same view; the claimed cells push the
    # second robot elsewhere: a larger union of new cells
    assert coo_gain > ind_gain


def test_a_team_of_one_is_greedy() -> None:
    scene = load_scene("S2")
    team = explore_team(scene, make_planner("coordinated-greedy"), robots=1, max_views=8,
                        seed=3)
    single = explore(scene, make_planner("greedy"), max_views=8, seed=3)
    keys = ("x", "y", "theta", "coverage", "path_length", "new_cells")
    assert [{k: v[k] for k in keys} for v in team.to_dict()["views"]] == [
        {k: v[k] for k in keys} for v in single.to_dict()["views"]]
    assert team.terminated_by == single.terminated_by
