"""The Gymnasium environment hqcnbv/Explore-v0: Gymnasium's checker, the spaces and codes, the
reward and end rules, seeding, rendering, and every planner acting through it giving the
episode of explore() and hqcnbv run."""

from __future__ import annotations

import json
import logging
import math
import runpy
import sys
import warnings
from importlib.metadata import entry_points
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from hqcnbv.cli.main import main  # noqa: E402
from hqcnbv.envs import (  # noqa: E402
    ENV_ID,
    ExplorationGymEnv,
    PlannerPolicy,
    action_to_pose,
    decode_map,
    encode_map,
    pose_to_action,
)
from hqcnbv.envs.codes import observed_pose  # noqa: E402
from hqcnbv.envs.registration import register_envs  # noqa: E402
from hqcnbv.errors import ConfigError  # noqa: E402
from hqcnbv.foundation.io import strip_timing  # noqa: E402
from hqcnbv.loop import View, explore  # noqa: E402
from hqcnbv.planners import Proposal, make_planner, planner_names  # noqa: E402
from hqcnbv.planners.geometry import traversable_mask  # noqa: E402
from hqcnbv.world import FREE, OCCUPIED, Pose, Scene, load_scene  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _run(env, policy=None, *, seed=0):  # type: ignore[no-untyped-def]
    """Step ``env`` to the end with ``policy`` (a PlannerPolicy) or sampled actions."""
    obs, info = env.reset(seed=seed)
    if policy is not None:
        policy.reset(env)
    env.action_space.seed(seed)
    steps = []
    while True:
        action = policy(obs, info) if policy is not None else env.action_space.sample()
        obs, reward, terminated, truncated, info = env.step(action)
        steps.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            return steps


def _split() -> Scene:
    """Two 8 x 4 unit rooms side by side with no door: the robot starts in the left one, the
    right one it can never see."""
    grid = np.zeros((16, 66), dtype=bool)
    grid[:, 32:34] = True
    return Scene("split", 16.5, 4.0, Pose(1.0, 2.0, 0.0), resolution=0.25, raster=grid)


# ----------------------------------------------------------------- registration, checker


def test_check_env_passes_without_warnings() -> None:
    env = gym.make(ENV_ID, scene="S2", render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []


def test_registered_by_import_by_module_prefix_and_by_entry_point() -> None:
    assert ENV_ID in gym.registry
    env = gym.make(f"hqcnbv.envs:{ENV_ID}", scene="S1")
    assert isinstance(env.unwrapped, ExplorationGymEnv)
    # Gymnasium 0.26-0.29 call the entry point inside the namespace named after it.
    (ep,) = [e for e in entry_points(group="gymnasium.envs") if e.name == "hqcnbv"]
    del gym.registry[ENV_ID]
    try:
        with gym.envs.registration.namespace(ep.name):
            ep.load()()
        assert gym.registry[ENV_ID].entry_point == "hqcnbv.envs.env:ExplorationGymEnv"
    finally:
        register_envs()


def test_bad_options_are_config_errors() -> None:
    with pytest.raises(ConfigError, match="max_views"):
        ExplorationGymEnv("S1", max_views=0)
    with pytest.raises(ConfigError, match="unknown option"):
        ExplorationGymEnv("S1", colour="red")
    with pytest.raises(ConfigError, match="render_mode"):
        ExplorationGymEnv("S1", render_mode="ascii")
    with pytest.raises(ConfigError, match="fov"):
        ExplorationGymEnv("S1", fov=-1.0)
    with pytest.raises(ConfigError, match="topic"):
        ExplorationGymEnv("S1", topic="/map")


# ----------------------------------------------------------------- spaces and codes


def test_observation_is_the_loops_map_and_pose() -> None:
    env = ExplorationGymEnv("S3", max_views=4)
    env.action_space.seed(1)
    obs, info = env.reset(seed=1)
    for k in range(3):
        assert env.observation_space.contains(obs)
        m = env.loop.map
        assert np.array_equal(obs["map"] == 0, m == -1)
        assert np.array_equal(obs["map"] == 1, m == 0)
        assert np.array_equal(obs["map"] == 2, m == 100)
        assert tuple(obs["pose"]) == tuple(env.loop.pose)
        assert info["views"] == k + 1
        obs, _, _, _, info = env.step(env.action_space.sample())


def test_map_codes_round_trip_and_reject_foreign_values() -> None:
    m = np.array([[-1, 0, 100], [100, -1, 0]], dtype=np.int8)
    assert encode_map(m).tolist() == [[0, 1, 2], [2, 0, 1]]
    assert np.array_equal(decode_map(encode_map(m)), m)
    with pytest.raises(ConfigError, match="50"):
        encode_map(np.array([[0, 50]], dtype=np.int8))
    with pytest.raises(ConfigError, match="codes"):
        decode_map(np.array([[3]], dtype=np.uint8))


def test_action_mapping_corners_clipping_and_errors() -> None:
    assert action_to_pose([-1, -1, 0], 20.0, 10.0) == Pose(0.0, 0.0, 0.0)
    assert action_to_pose([1, 1, 0.5], 20.0, 10.0) == Pose(20.0, 10.0, math.pi / 2)
    assert action_to_pose([3, -7, 1], 20.0, 10.0) == Pose(20.0, 0.0, -math.pi)  # clipped
    with pytest.raises(ConfigError, match="finite"):
        action_to_pose([0, float("nan"), 0], 20.0, 10.0)
    with pytest.raises(ConfigError, match="3 components"):
        action_to_pose([0, 0], 20.0, 10.0)


@given(st.floats(0, 20), st.floats(0, 10), st.floats(-math.pi, math.pi, exclude_max=True))
def test_pose_to_action_inverts_action_to_pose(x: float, y: float, theta: float) -> None:
    back = action_to_pose(pose_to_action(Pose(x, y, theta), 20.0, 10.0), 20.0, 10.0)
    assert back.x == pytest.approx(x, abs=20 * 2e-7)
    assert back.y == pytest.approx(y, abs=10 * 2e-7)
    assert math.cos(back.theta - theta) == pytest.approx(1.0, abs=1e-9)


def test_observed_heading_is_kept_in_range_and_wrapped_outside() -> None:
    assert observed_pose(Pose(1, 2, math.pi))[2] == math.pi
    assert observed_pose(Pose(1, 2, 3 * math.pi / 2))[2] == pytest.approx(-math.pi / 2)


# ----------------------------------------------------------------- reward, ends, info


def test_reward_is_coverage_gain_minus_path_cost_and_adds_up() -> None:
    env = ExplorationGymEnv("S1", max_views=8, path_cost=0.01)
    obs, info = env.reset(seed=2)
    start_coverage = info["coverage"]
    steps = _run(env, seed=2)
    views = env.loop.views
    for (_, reward, *_), before, after in zip(steps, views[:-1], views[1:], strict=True):
        assert reward == pytest.approx(after.coverage - before.coverage
                                       - 0.01 * after.step_length, abs=1e-12)
    total = sum(s[1] for s in steps)
    assert total == pytest.approx(steps[-1][4]["coverage"] - start_coverage
                                  - 0.01 * steps[-1][4]["path_length"], abs=1e-12)


def test_view_budget_truncates_and_coverage_terminates() -> None:
    steps = _run(ExplorationGymEnv("S2", max_views=3), seed=0)
    assert [(s[2], s[3]) for s in steps] == [(False, False), (False, True)]
    assert steps[-1][4]["terminated_by"] == "max_views" and steps[-1][4]["views"] == 3
    steps = _run(ExplorationGymEnv("S2", coverage_target=0.3), seed=0)
    assert steps[-1][2] and not steps[-1][3]
    assert steps[-1][4]["terminated_by"] == "coverage" and steps[-1][4]["is_success"]
    assert steps[-1][4]["coverage"] >= 0.3 > steps[0][4]["coverage"] - steps[0][1]


def test_stepping_after_the_end_or_before_reset_is_an_error() -> None:
    env = ExplorationGymEnv("S2", max_views=2)
    with pytest.raises(ConfigError, match="reset"):
        env.step(env.action_space.sample())
    _run(env)
    with pytest.raises(ConfigError, match="reset"):
        env.step(env.action_space.sample())


def test_no_frontier_terminates_below_the_coverage_target() -> None:
    scene = _split()
    env = ExplorationGymEnv(scene, fov=2 * math.pi, range=30.0)
    obs, info = env.reset(seed=0)  # one view sees the whole left room: nothing else to see
    assert info["terminated_by"] == "no_frontier" and info["coverage"] == 0.5
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert (terminated, truncated, reward, info["views"], info["view"]) == (True, False, 0.0,
                                                                          1, None)
    env = ExplorationGymEnv(scene, fov=2 * math.pi, range=4.5)
    obs, info = env.reset(seed=0)
    assert info["terminated_by"] is None and info["coverage"] < 0.5
    obs, reward, terminated, truncated, info = env.step(
        pose_to_action(Pose(7.0, 2.0, 0.0), scene.width, scene.height))
    assert (terminated, truncated, info["terminated_by"]) == (True, False, "no_frontier")
    assert info["coverage"] == 0.5 and not info["is_success"]


def test_info_carries_the_recorded_view_and_the_fallback() -> None:
    env = ExplorationGymEnv("S2", max_views=5)
    env.reset(seed=0)
    # S2's middle obstacle covers (10, 10): a straight move there is cut short.
    *_, info = env.step(pose_to_action(Pose(10.0, 10.0, 0.0), 20.0, 20.0))
    view = env.loop.views[-1]
    assert View.from_dict(info["view"]) == view  # the record, as in episode.json
    assert info["fallback"] is True and view.fallback
    assert info["path_length"] == view.path_length and info["new_cells"] == view.new_cells
    assert json.loads(json.dumps(info)) == info


# ----------------------------------------------------------------- seeding


def test_seeded_resets_repeat_and_unseeded_resets_continue() -> None:
    def rollout(env: ExplorationGymEnv, seeds: list[int | None]) -> list[list[float]]:
        out = []
        for s in seeds:
            env.reset(seed=s)
            env.action_space.seed(0)
            out.append([float(v) for v in env.step(env.action_space.sample())[0]["pose"]])
            out.append([float(env.planner_rng.random())])
        return out

    a = rollout(ExplorationGymEnv("S1", random_start=True), [5, None, None])
    b = rollout(ExplorationGymEnv("S1", random_start=True), [5, None, None])
    c = rollout(ExplorationGymEnv("S1", random_start=True), [6, None, None])
    assert a == b and a != c
    assert a[0] != a[2] != a[4]  # each unseeded reset starts elsewhere


def test_planner_generator_is_explores() -> None:
    env = ExplorationGymEnv("S1")
    env.reset(seed=11)
    assert env.planner_rng.random() == np.random.default_rng(np.random.SeedSequence(11)).random()


def test_random_start_is_a_standable_cell_and_options_start_wins() -> None:
    env = ExplorationGymEnv("S3", random_start=True)
    truth = np.where(env.scene.occupancy, OCCUPIED, FREE).astype(np.int8)
    ok = traversable_mask(truth, env.loop.motion)
    starts = set()
    for seed in range(6):
        env.reset(seed=seed)
        p = env.loop.pose
        assert ok[int(p.y / 0.25), int(p.x / 0.25)]
        starts.add(p)
    assert len(starts) == 6
    obs, _ = env.reset(seed=0, options={"start": (4.5, 7.0, 0.5)})
    assert tuple(obs["pose"]) == (4.5, 7.0, 0.5)
    with pytest.raises(ConfigError, match="start"):
        env.reset(options={"start": (2.5, 3.0, 0.0)})  # inside one of S3's obstacles
    with pytest.raises(ConfigError, match="unknown reset option"):
        env.reset(options={"goal": 1})


# ----------------------------------------------------------------- rendering


def test_rgb_array_frames_show_the_episode() -> None:
    env = ExplorationGymEnv("S2", max_views=4, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    _run(env)
    last = env.render()
    assert first is not None and last is not None
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert first.shape == last.shape
    assert len(np.unique(last.reshape(-1, 3), axis=0)) > 20  # not blank
    assert not np.array_equal(first, last)  # more views, more drawn
    env.close()


def test_human_mode_without_a_display_warns_once_and_draws_nothing(
        caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING, logger="hqcnbv.envs.render"):
        env = ExplorationGymEnv("S2", max_views=3, render_mode="human")
        _run(env)
        assert env.render() is None
    assert sum("cannot open a window" in r.message for r in caplog.records) == 1
    env.close()
    env.close()


# ----------------------------------------------------------------- planners as policies


def _same_views(env_episode, ref_episode) -> None:  # type: ignore[no-untyped-def]
    got = strip_timing(env_episode.to_dict())
    want = strip_timing(ref_episode.to_dict())
    assert got["views"] == want["views"]
    for key in ("seed", "settings", "final_coverage", "total_path_length", "terminated_by",
                "planner", "scene"):
        assert got[key] == want[key], key


@pytest.mark.parametrize("name", planner_names())
def test_every_planner_acting_through_the_env_gives_explores_episode(name: str) -> None:
    env = gym.make(ENV_ID, scene="S2", max_views=6)
    policy = PlannerPolicy(name)
    _run(env, policy, seed=3)
    ref = explore(load_scene("S2"), make_planner(name), max_views=6, seed=3)
    _same_views(env.unwrapped.episode(policy.planner), ref)


@pytest.mark.parametrize(("name", "scene", "views"), [("frontier", "S3", 14),
                                                      ("greedy", "S3", 10)])
def test_polyline_planners_give_explores_episode(name: str, scene: str, views: int) -> None:
    env = gym.make(ENV_ID, scene=scene, max_views=views)
    policy = PlannerPolicy(name)
    _run(env, policy, seed=0)
    ep = env.unwrapped.episode(policy.planner)
    assert any(len(v.path) > 2 for v in ep.views)  # waypoints were followed
    _same_views(ep, explore(load_scene(scene), make_planner(name), max_views=views, seed=0))


def test_a_planner_through_the_env_gives_the_episode_of_hqcnbv_run(tmp_path: Path) -> None:
    out = tmp_path / "run"
    argv = ["run", "--scene", "S3", "--planner", "frontier", "--seed", "7", "--max-views", "8",
            "--coverage", "0.9", "--out", str(out)]
    assert main(argv) == 0
    ref = json.loads((out / "episode.json").read_text())
    env = gym.make(ENV_ID, scene="S3", max_views=8, coverage_target=0.9)
    policy = PlannerPolicy("frontier")
    _run(env, policy, seed=7)
    got = strip_timing(env.unwrapped.episode(policy.planner).to_dict())
    assert got["views"] == strip_timing(ref)["views"]
    assert got["terminated_by"] == ref["terminated_by"]


def test_policy_action_targets_the_planners_pose() -> None:
    env = ExplorationGymEnv("S2", max_views=3)
    obs, info = env.reset(seed=0)
    policy = PlannerPolicy("greedy")
    policy.reset(env)
    twin = make_planner("greedy")
    twin.reset(env.context, np.random.default_rng(np.random.SeedSequence(0)))
    action = policy.action(obs, info)
    assert env.action_space.contains(action)
    want = twin.plan(policy.observation(obs, info)).pose
    got = action_to_pose(action, 20.0, 20.0)
    assert (got.x, got.y) == pytest.approx((want.x, want.y), abs=1e-5)
    done = Proposal(Pose(0, 0, 0), done=True)
    *_, terminated, truncated, info = env.step(done)
    # frontiers are left after one view: the loop calls that giving up (a truncation)
    assert not terminated and truncated and info["terminated_by"] == "gave_up"


def test_policy_needs_a_reset_and_an_explore_env() -> None:
    policy = PlannerPolicy("random")
    with pytest.raises(ConfigError, match="reset"):
        policy.observation({"map": np.zeros((2, 2), np.uint8), "pose": np.zeros(3)})
    with pytest.raises(ConfigError, match="Explore-v0"):
        policy.reset(object())
    with pytest.raises(ConfigError, match="by name"):
        PlannerPolicy(make_planner("random"), {"tries": 3})


# ----------------------------------------------------------------- the example


def test_random_agent_example_runs(capsys: pytest.CaptureFixture[str],
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    script = ROOT / "examples" / "random_agent.py"
    monkeypatch.setattr(sys, "argv", [str(script), "--scene", "S2", "--episodes", "2",
                                      "--max-views", "5", "--seed", "1"])
    with pytest.raises(SystemExit) as exit_info:
        runpy.run_path(str(script), run_name="__main__")
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert out.count("episode ") == 2 and "steps/s" in out
    assert "5 views" in out
