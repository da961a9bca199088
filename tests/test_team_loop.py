"""The team loop: K = 1 is the single-robot loop, goals stay apart, the makespan adds the
rounds' longest moves, runs are deterministic, and every team planner explores S4."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import strip_timing
from hqcnbv.loop import ExplorationEnv, TeamExplorationEnv, explore, explore_team
from hqcnbv.loop.episode import Episode
from hqcnbv.loop.recordcheck import episode_from_record
from hqcnbv.loop.teamrecord import TEAM_SCHEMA
from hqcnbv.planners import Proposal, make_planner
from hqcnbv.planners.team.joint import JointExactOptions, JointExactPlanner
from hqcnbv.planners.teamplan import TeamPlan
from hqcnbv.world import Pose, load_scene
from tests.pinned import PINNED, assert_pinned

TEAM_PLANNERS = ("independent", "coordinated", "coordinated-greedy", "joint-exact",
                 "joint-anneal")
VIEW_KEYS = ("x", "y", "theta", "coverage", "path_length", "step_length", "fallback",
             "new_cells", "path", "planned")


def _s4() -> object:
    return load_scene("S4", resolution=0.5)


def _views(ep: Episode) -> list[dict]:
    return [{k: v[k] for k in VIEW_KEYS} for v in ep.to_dict()["views"]]


# -- K = 1 -----------------------------------------------------------------------------------
@pytest.mark.parametrize("case", [c for c in PINNED["episodes"] if c["planner"] != "hqc"],
                         ids=lambda c: f"{c['planner']}-{c['scene']}-{c['seed']}")
def test_a_team_of_one_reproduces_the_pinned_episode(case: dict) -> None:
    planner = make_planner("independent", {"planner": case["planner"],
                                           "options": case["options"]})
    ep = explore_team(load_scene(case["scene"]), planner, robots=1,
                      max_views=case["max_views"], seed=case["seed"])
    assert_pinned(ep, case)


@pytest.mark.parametrize("name", ["coordinated", "joint-exact"])
def test_a_team_of_one_equals_the_single_robot_episode_of_the_same_planner(name: str) -> None:
    scene = load_scene("S2")
    team = explore_team(scene, make_planner(name), robots=1, max_views=6, seed=3)
    single = explore(scene, make_planner(name), max_views=6, seed=3)
    assert _views(team) == _views(single)
    assert team.terminated_by == single.terminated_by
    assert team.team is not None and single.team is None
    assert "team" not in single.to_dict()
    m = team.to_dict()["team"]["metrics"]
    assert m["overlap_rate"] == pytest.approx(0.0, abs=1e-12)
    assert m["robot_coverage"] == [pytest.approx(team.final_coverage, abs=1e-12)]
    assert m["makespan"] == pytest.approx(team.total_path_length, abs=1e-12)


def test_exploration_env_with_robots_builds_the_team_loop() -> None:
    scene = _s4()
    assert type(ExplorationEnv(scene)) is ExplorationEnv
    env = ExplorationEnv(scene, robots=3, max_views=4)
    assert isinstance(env, TeamExplorationEnv) and env.n_robots == 3
    env.reset(seed=0)
    assert len(env.views) == 3 and env.n_rounds == 0


# -- rounds ----------------------------------------------------------------------------------
def _pairwise_ok(poses: tuple[Pose, ...], sep: float) -> bool:
    return all(math.hypot(a.x - b.x, a.y - b.y) >= sep - 1e-9
               for a, b in itertools.combinations(poses, 2))


def test_a_goal_near_another_robots_goal_or_pose_is_blocked() -> None:
    env = TeamExplorationEnv(_s4(), robots=2, max_views=5)
    env.reset(seed=0)
    p0, p1 = env.poses
    assert p0 == Pose(10.0, 20.0, 0.0) and _pairwise_ok(env.poses, env.separation)
    # robot 1 aims 0.2 units from robot 0's goal: it stays and turns in place
    r = env.step([Proposal(Pose(12.0, 20.0, 0.0)), Proposal(Pose(12.2, 20.0, 1.0))])
    assert env.rounds[-1].blocked == (1,)
    assert env.poses[0] == Pose(12.0, 20.0, 0.0)
    assert env.poses[1] == Pose(p1.x, p1.y, 1.0)
    assert r.step_length == pytest.approx(2.0)  # the round's longest move
    # robot 0 aims at robot 1's current position: blocked by the pose
    env.step([Proposal(Pose(p1.x, p1.y, 0.0)), Proposal(Pose(p1.x, p1.y - 2.0, 0.0))])
    assert env.rounds[-1].blocked == (0,)
    assert env.poses[0] == Pose(12.0, 20.0, 0.0)
    assert _pairwise_ok(env.poses, env.separation)
    with pytest.raises(ConfigError):
        env.step([Proposal(Pose(12.0, 21.0, 0.0))])  # one proposal for two robots


@pytest.mark.parametrize("name", TEAM_PLANNERS)
def test_rounds_keep_robots_apart_and_the_makespan_adds_the_longest_moves(name: str) -> None:
    scene = _s4()
    env = TeamExplorationEnv(scene, robots=4, max_views=5)
    obs, _ = env.reset(seed=1)
    planner = make_planner(name)
    planner.reset_team(env.context, env.planner_rng, 4)
    total = 0.0
    while not env.done:
        res = env.step(planner.plan_team(obs))
        obs = res.observation
        assert _pairwise_ok(env.poses, env.separation)
        rnd = env.rounds[-1]
        moves = [env.views[i].step_length for i in rnd.views if i >= 0]
        assert rnd.time == max(moves) == res.step_length
        total += rnd.time
        assert rnd.makespan == pytest.approx(total, abs=1e-12)
    ep = env.episode(planner)
    assert ep.team is not None and ep.team.makespan == pytest.approx(total, abs=1e-12)
    assert sorted(i for t in ep.team.tracks for i in t) == list(range(len(ep.views)))


def test_the_same_seed_gives_the_same_team_episode() -> None:
    scene = _s4()
    runs = [explore_team(scene, make_planner("joint-anneal", {"steps": 2000}), robots=3,
                         starts="random", max_views=4, seed=7) for _ in range(2)]
    a, b = (strip_timing(ep.to_dict()) for ep in runs)
    assert a == b
    assert a["team"]["start_rule"] == "random"
    other = explore_team(scene, make_planner("joint-anneal", {"steps": 2000}), robots=3,
                         starts="random", max_views=4, seed=8)
    assert strip_timing(other.to_dict())["team"]["starts"] != a["team"]["starts"]


# -- every team planner ------------------------------------------------------------------------
@pytest.mark.parametrize("k", [2, 4])
@pytest.mark.parametrize("name", TEAM_PLANNERS)
def test_every_team_planner_explores_s4(name: str, k: int) -> None:
    ep = explore_team(_s4(), make_planner(name), robots=k, max_views=6, seed=0)
    assert ep.terminated_by == "max_views" and ep.team is not None
    assert len(ep.team.rounds) == 6 and len(ep.views) == 6 * k
    # six views of one greedy robot reach 25.2 %; the teams measured 34.9-38.7 % (K = 2)
    # and 52.7-64.0 % (K = 4)
    assert ep.final_coverage > (0.33 if k == 2 else 0.5)
    for rnd in ep.team.rounds[1:]:
        d = rnd.diagnostics
        # the true union is at least the pairwise estimate (inclusion-exclusion)
        assert d["union_gain"] >= d["pairwise_gain"] >= 0
    m = ep.to_dict()["team"]["metrics"]
    assert m["overlap_rate"] == pytest.approx(sum(m["robot_coverage"]) - ep.final_coverage)
    assert m["total_path"] == pytest.approx(ep.total_path_length)
    assert m["coverage_spread"] == pytest.approx(float(np.std(m["robot_coverage"])))


def test_joint_exact_reports_the_brute_force_optimum() -> None:
    planner = JointExactPlanner(JointExactOptions(position_bits=2, heading_bits=1))
    env = TeamExplorationEnv(_s4(), robots=2, max_views=3)
    obs, _ = env.reset(seed=0)
    planner.reset_team(env.context, env.planner_rng, 2)
    plan: TeamPlan = planner.plan_team(obs)
    cost = planner.last_problem.cost  # type: ignore[union-attr]
    best = min(float(cost.evaluate(a)) for a in itertools.product(range(8), repeat=2))
    d = plan.diagnostics
    assert d["cost"] == pytest.approx(best, abs=1e-12)
    assert d["reference"] == "exact" and d["gap"] == 0.0 and d["optimal"]
    assert float(cost.evaluate(d["assignment"])) == pytest.approx(best, abs=1e-12)


# -- the record --------------------------------------------------------------------------------
def test_a_team_episode_round_trips_and_is_checked_when_read(tmp_path: Path) -> None:
    ep = explore_team(_s4(), make_planner("coordinated"), robots=2, max_views=4, seed=0)
    d = ep.to_dict()
    assert d["team"]["schema"] == TEAM_SCHEMA and d["settings"]["robots"] == 2
    assert set(d["team"]["metrics"]["makespan_to"]) == {"0.9", "0.95"}
    back = episode_from_record(json.loads(json.dumps(d)), source="mem")
    assert strip_timing(back.to_dict()) == strip_timing(d)
    bad = json.loads(json.dumps(d))
    bad["team"]["schema"] = 99
    with pytest.raises(ConfigError, match="schema"):
        episode_from_record(bad, source="mem")
    bad = json.loads(json.dumps(d))
    bad["team"]["tracks"][1].append(999)
    with pytest.raises(ConfigError, match="track 1"):
        episode_from_record(bad, source="mem")
    single = explore(_s4(), make_planner("greedy"), max_views=2, seed=0).to_dict()
    assert episode_from_record(single, source="mem").team is None


# -- the command line --------------------------------------------------------------------------
def test_hqcnbv_run_with_robots_writes_the_team_episode(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from hqcnbv.cli.main import main

    args = ["run", "--scene", "S4", "--resolution", "0.5", "--planner", "coordinated",
            "--robots", "2", "--max-views", "4", "--starts", "10,20,0;12,20,1.5"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    stdout = capsys.readouterr().out
    ep = Episode.load(tmp_path / "a" / "episode.json")
    assert ep.team is not None and ep.team.start_rule == "given"
    assert ep.team.starts == ((10.0, 20.0, 0.0), (12.0, 20.0, 1.5))
    assert len(ep.team.rounds) == 4 and len(ep.views) == 8
    m = ep.to_dict()["team"]["metrics"]
    for row in ("robots", "rounds", "makespan to 90 %", "makespan to 95 %", "total path",
                "overlap rate", "coverage spread"):
        assert row in stdout
    assert f"{m['makespan']:.3f} units" in stdout
    same = explore_team(load_scene("S4", resolution=0.5), make_planner("coordinated"),
                        robots=2, max_views=4, seed=0,
                        starts=[Pose(10.0, 20.0, 0.0), Pose(12.0, 20.0, 1.5)])
    assert _views(same) == _views(ep)
    # a single-robot planner, starts too close, a malformed start: one line, nothing written
    for bad, flag in ((["--planner", "greedy"], "--planner"),
                      (["--starts", "10,20,0;10.1,20,0"], "--starts"),
                      (["--starts", "10,20"], "--starts")):
        assert main([*args, *bad, "--out", str(tmp_path / "b")]) == 2
        assert f"hqcnbv: {flag}:" in capsys.readouterr().err
        assert not (tmp_path / "b").exists()


def test_episode_png_draws_every_robot_in_its_own_colour() -> None:
    from hqcnbv.plotting import plot_episode
    from hqcnbv.plotting._base import TEAM_COLOURS

    scene = _s4()
    ep = explore_team(scene, make_planner("coordinated"), robots=3, max_views=3, seed=0)
    ax = plot_episode(scene, ep)[0].axes
    assert ax is not None
    starts = [ln for ln in ax.get_lines() if ln.get_marker() == "s"]
    assert [ln.get_color() for ln in starts] == list(TEAM_COLOURS[:3])
    assert [(ln.get_xdata()[0], ln.get_ydata()[0]) for ln in starts] == [
        (s[0], s[1]) for s in ep.team.starts]  # type: ignore[union-attr]


def test_the_circuit_team_planner_runs_the_loop_with_its_controls() -> None:
    from hqcnbv.planners import planner_names
    from hqcnbv.planners.team.hqcteam import TeamCircuitOptions, TeamCircuitPlanner

    assert "team-hqc" not in planner_names()  # hqc reaches it as formulation "team"
    planner = TeamCircuitPlanner(TeamCircuitOptions(iterations=10, shots=256))
    ep = explore_team(_s4(), planner, robots=2, max_views=3, seed=0)
    assert ep.team is not None and len(ep.team.rounds) == 3
    for rnd in ep.team.rounds[1:]:
        d = rnd.diagnostics
        assert d["solver"] == "cvar-vqe" and d["n_qubits"] == 10 and d["reference"] == "exact"
        assert d["cost"] >= d["reference_cost"] - 1e-12 and d["gap"] >= 0.0
        ctrl = d["solver_diagnostics"]
        assert ctrl["random_equal_samples"]["samples"] == 256
        assert ctrl["random_equal_cost_evaluations"]["samples"] == ctrl["cost_evaluations"]


def test_the_viewer_payload_names_each_views_robot() -> None:
    from hqcnbv.plotting.viewer import viewer_payload

    scene = _s4()
    ep = explore_team(scene, make_planner("coordinated"), robots=2, max_views=3, seed=0)
    team = viewer_payload(scene, ep)["team"]
    assert team["n_robots"] == 2 and team["robot"] == [0, 1, 0, 1, 0, 1]
    assert team["start"] == [True, True, False, False, False, False]
    single = explore(scene, make_planner("greedy"), max_views=2, seed=0)
    assert viewer_payload(scene, single)["team"] is None
