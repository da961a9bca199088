"""The team loop as a PettingZoo ParallelEnv: the API test, and a team planner acting through
it gives the team loop's episode (skipped where pettingzoo is not installed)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

from pettingzoo.test import parallel_api_test  # noqa: E402

from hqcnbv.envs.team import TeamParallelEnv  # noqa: E402
from hqcnbv.foundation.io import strip_timing  # noqa: E402
from hqcnbv.loop import explore_team  # noqa: E402
from hqcnbv.planners import make_planner  # noqa: E402
from hqcnbv.world import load_scene  # noqa: E402

VIEW_KEYS = ("x", "y", "theta", "coverage", "path_length", "step_length", "new_cells", "path")


def test_the_team_env_passes_pettingzoos_parallel_api_test() -> None:
    env = TeamParallelEnv("S4", robots=3, resolution=0.5, max_views=20)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a missing key or a revived agent is a warning there
        parallel_api_test(env, num_cycles=1000)
    assert env.agents == []


def test_a_team_planner_through_the_env_gives_the_team_loops_episode() -> None:
    env = TeamParallelEnv("S4", robots=2, resolution=0.5, max_views=4, path_cost=0.01)
    planner = make_planner("coordinated")
    obs, infos = env.reset(seed=3)
    assert set(obs) == {"robot_0", "robot_1"} and obs["robot_1"]["poses"].shape == (2, 3)
    planner.reset_team(env.loop.context, env.loop.planner_rng, 2)
    total = {a: 0.0 for a in env.possible_agents}
    while env.agents:
        plan = planner.plan_team(env.loop.team_observation())
        before = env.loop.coverage
        obs, rew, term, trunc, info = env.step(dict(zip(env.possible_agents, plan.proposals,
                                                        strict=True)))
        for i, a in enumerate(env.possible_agents):
            move = env.loop.views[env.loop.rounds[-1].views[i]].step_length
            assert rew[a] == pytest.approx(env.loop.coverage - before - 0.01 * move)
            total[a] += rew[a]
    assert all(trunc.values()) and not any(term.values())  # the round budget
    ref = explore_team(load_scene("S4", resolution=0.5), make_planner("coordinated"),
                       robots=2, max_views=4, seed=3)
    got = [{k: v[k] for k in VIEW_KEYS} for v in strip_timing(env.loop.episode(planner)
                                                              .to_dict())["views"]]
    want = [{k: v[k] for k in VIEW_KEYS} for v in strip_timing(ref.to_dict())["views"]]
    assert got == want
    start = ref.views[1].coverage  # after both start views
    paths = ref.to_dict()["team"]["metrics"]["robot_path"]
    for i, a in enumerate(env.possible_agents):
        assert total[a] == pytest.approx(ref.final_coverage - start - 0.01 * paths[i])
    assert np.isclose(info["robot_0"]["coverage"], ref.final_coverage)
