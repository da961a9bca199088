"""The loop's step API: reset and step give explore()'s episodes, end flags, misuse errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import strip_timing
from hqcnbv.loop import Episode, ExplorationEnv, StepResult, explore
from hqcnbv.planners import Observation, PlanningContext, Proposal, make_planner
from hqcnbv.planners.base import Planner
from hqcnbv.world import Pose, load_scene


def _drive(env: ExplorationEnv, planner: Planner, seed: int) -> tuple[Episode, list[StepResult]]:
    obs, _ = env.reset(seed=seed)
    planner.reset(env.context, env.planner_rng)
    results = []
    while not env.done:
        results.append(env.step(planner.plan(obs)))
        obs = results[-1].observation
    return env.episode(planner), results


@pytest.mark.parametrize(("name", "scene", "seed"), [("random", "S1", 3), ("frontier", "S3", 0),
                                                     ("greedy", "S2", 5)])
def test_stepping_gives_the_episode_of_explore(name: str, scene: str, seed: int) -> None:
    sc = load_scene(scene)
    ep, results = _drive(ExplorationEnv(sc, max_views=6), make_planner(name), seed)
    ref = explore(sc, make_planner(name), max_views=6, seed=seed)
    assert strip_timing(ep.to_dict()) == strip_timing(ref.to_dict())
    assert [r.view for r in results if r.view is not None] == list(ep.views[1:])


@dataclasses.dataclass(frozen=True)
class _StayOptions:
    done_after: int = 99

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


class _Stay:
    """Turns on the spot; proposes done from view ``done_after`` on."""

    name = "stay"

    def __init__(self, done_after: int = 99) -> None:
        self.options = _StayOptions(done_after)

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        pass

    def plan(self, obs: Observation) -> Proposal:
        if obs.view >= self.options.done_after:
            return Proposal(obs.pose, done=True)
        return Proposal(Pose(obs.pose.x, obs.pose.y, obs.pose.theta + 0.5))


def test_planner_done_terminates_without_a_view() -> None:
    env = ExplorationEnv(load_scene("S1"), max_views=10)
    ep, results = _drive(env, _Stay(done_after=3), 0)
    last = results[-1]
    # S1 still has reachable frontiers after three views: the planner gave up
    assert (last.terminated, last.truncated, last.terminated_by) == (False, True, "gave_up")
    assert last.view is None and last.done and last.new_cells == 0
    assert all(not r.done and r.terminated_by is None for r in results[:-1])
    assert len(ep.views) == 3 and ep.terminated_by == "gave_up"
    assert ep.frontiers_left is not None and ep.frontiers_left > 0


def test_view_budget_truncates() -> None:
    env = ExplorationEnv(load_scene("S1"), max_views=4, stall_views=None)
    ep, results = _drive(env, make_planner("random"), 1)
    assert len(results) == 3 and len(ep.views) == 4
    last = results[-1]
    assert (last.terminated, last.truncated, last.terminated_by) == (False, True, "max_views")
    assert last.view == ep.views[-1]


def test_stall_truncates() -> None:
    env = ExplorationEnv(load_scene("S1"), max_views=50, stall_views=2)
    ep, results = _drive(env, _Stay(), 0)
    last = results[-1]
    assert (last.terminated, last.truncated, last.terminated_by) == (False, True, "stalled")
    assert [r.new_cells for r in results[-2:]] == [0, 0]


def test_coverage_terminates_and_can_end_at_reset() -> None:
    env = ExplorationEnv(load_scene("S1"), coverage_target=0.05)
    _, start = env.reset(seed=0)
    assert env.done and env.terminated_by == "coverage" and start.coverage >= 0.05
    with pytest.raises(ConfigError, match="ended"):
        env.step(Proposal(env.pose))
    env = ExplorationEnv(load_scene("S2"), coverage_target=0.3, stall_views=None)
    ep, results = _drive(env, make_planner("random"), 2)
    assert results[-1].terminated and results[-1].terminated_by == "coverage"
    assert ep.final_coverage >= 0.3 > ep.views[-2].coverage


def test_step_results_carry_the_reward_terms() -> None:
    env = ExplorationEnv(load_scene("S3"), max_views=8, stall_views=None)
    ep, results = _drive(env, make_planner("random"), 4)
    gains = [r.coverage_gain for r in results]
    assert ep.views[0].coverage + sum(gains) == pytest.approx(ep.final_coverage)
    assert [r.step_length for r in results] == [v.step_length for v in ep.views[1:]]
    assert [r.new_cells for r in results] == [v.new_cells for v in ep.views[1:]]
    assert env.path_length == ep.total_path_length
    assert env.coverage == ep.final_coverage and env.n_views == len(ep.views)
    assert env.pose == Pose(ep.views[-1].x, ep.views[-1].y, ep.views[-1].theta)
    with pytest.raises(dataclasses.FrozenInstanceError):
        results[0].terminated = True  # type: ignore[misc]


def test_misuse_raises() -> None:
    env = ExplorationEnv(load_scene("S1"), max_views=2)
    with pytest.raises(ConfigError, match="reset"):
        env.step(Proposal(Pose(1.0, 1.0, 0.0)))
    with pytest.raises(ConfigError, match="reset"):
        env.planner_rng  # noqa: B018
    obs, _ = env.reset(seed=0)
    with pytest.raises(ConfigError, match="not ended"):
        env.episode(_Stay())
    assert env.step(Proposal(obs.pose)).truncated
    with pytest.raises(ConfigError, match="ended") as err:
        env.step(Proposal(obs.pose))
    assert err.value.field == "step"


def test_the_planner_sees_a_read_only_map() -> None:
    env = ExplorationEnv(load_scene("S2"))
    obs, _ = env.reset(seed=0)
    assert not obs.map.flags.writeable and not env.map.flags.writeable
    assert np.shares_memory(obs.map, env.world.map)
    with pytest.raises(ValueError):
        obs.map[0, 0] = 0


def test_reset_with_the_same_seed_restarts_the_same_episode() -> None:
    env = ExplorationEnv(load_scene("S1"), max_views=5)
    obs1, start1 = env.reset(seed=11)
    draws1 = env.planner_rng.random(4)
    map1 = np.array(obs1.map)
    _drive(env, make_planner("random"), 11)
    assert env.n_views > 1
    obs2, start2 = env.reset(seed=11)
    assert start2 == start1 and env.n_views == 1 and env.path_length == 0.0
    assert not env.done and env.terminated_by is None
    np.testing.assert_array_equal(obs2.map, map1)
    np.testing.assert_array_equal(env.planner_rng.random(4), draws1)
    env.reset(seed=12)
    assert not np.array_equal(env.planner_rng.random(4), draws1)


def test_episode_records_seed_and_settings() -> None:
    env = ExplorationEnv(load_scene("S2"), max_views=2, clearance=0.3, stall_views=None)
    ep, _ = _drive(env, _Stay(), 9)
    assert ep.seed == 9 and ep.max_views == 2 and ep.coverage_target == 0.95
    assert ep.settings["clearance"] == 0.3 and ep.settings["stall_views"] is None
    assert ep.planner == {"name": "stay", "options": {"done_after": 99}}
    env.reset(seed=np.random.SeedSequence(21))
    env.step(Proposal(env.pose))
    assert env.episode(_Stay()).seed == 21


@pytest.mark.parametrize(("kw", "field"), [({"coverage_target": 0.0}, "coverage"),
                                           ({"max_views": 0}, "max_views"),
                                           ({"stall_views": 0}, "stall_views")])
def test_bad_settings_name_their_field(kw: dict, field: str) -> None:
    with pytest.raises(ConfigError) as err:
        ExplorationEnv(load_scene("S1"), **kw)
    assert err.value.field == field
