"""The team experiment (TEAM) of the reproduction: its tasks run the team loop, its rows are
rounds, K = 1 is the single-robot loop, and its claims read makespans with the cluster rule."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hqcnbv.experiments.claims import CLAIMS, evaluate_claims
from hqcnbv.experiments.experiment_table import (
    COORDINATED,
    HELD_OUT,
    INDEPENDENT,
    TEAM_ID,
    Arm,
    Experiment,
    default_experiments,
    stand_in_experiments,
    team_label,
)
from hqcnbv.experiments.results import Results, RunSeries
from hqcnbv.experiments.rows import results_rows
from hqcnbv.experiments.runner import execute_task
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec, build_tasks, quick_suite
from hqcnbv.experiments.team import makespan_difference, team_lines
from hqcnbv.loop.teamrecord import TeamRecord


@pytest.fixture(scope="module")
def quick_tasks() -> list[TaskSpec]:
    return build_tasks(quick_suite(only=(TEAM_ID, HELD_OUT)))


def _task(tasks: list[TaskSpec], exp: str, arm: str, seed: int = 0) -> TaskSpec:
    return next(t for t in tasks if (exp, arm) in t.memberships and t.seed_index == seed)


def test_team_experiment_covers_every_team_planner_at_each_size() -> None:
    team = next(e for e in default_experiments() if e.id == TEAM_ID)
    assert team.kind == "team" and team.coverage_target == 0.95
    sizes = {(a.planner, a.robots) for a in team.arms}
    for planner in ("independent", "coordinated", "joint-exact", "joint-anneal", "hqc"):
        assert {(planner, k) for k in (1, 2, 4)} <= sizes, planner
    assert {k for p, k in sizes if k == 8} == {8}
    assert ("hqc", 8) not in sizes and ("joint-exact", 8) not in sizes
    tasks = build_tasks(SuiteConfig((team,), seeds=3))
    assert all(t.config["robots"] >= 1 and t.config["start"] == "random" for t in tasks)
    assert {t.config["coverage_target"] for t in tasks} == {0.95}


def test_arm_and_experiment_round_trip_with_robots_and_target() -> None:
    arm = Arm("C-K4", "coordinated", {}, robots=4)
    assert Arm.from_dict(arm.to_dict()) == arm
    assert "robots" not in Arm("G", "greedy").to_dict()  # single-robot arms keep their form
    exp = Experiment("X", "t", "", ("S1",), (arm,), kind="team", coverage_target=0.9)
    assert Experiment.from_dict(exp.to_dict()) == exp
    assert "coverage_target" not in replace(exp, coverage_target=None).to_dict()


def test_team_task_with_one_robot_is_the_single_robot_episode(quick_tasks: list[TaskSpec]
                                                               ) -> None:
    """Independent greedy with K = 1 in TEAM takes exactly greedy's views in H, from the same
    random start (the team experiment stops at 95 %, H runs to its budget)."""
    single = _task(quick_tasks, HELD_OUT, "Greedy")
    team = _task(quick_tasks, TEAM_ID, team_label(INDEPENDENT, 1))
    assert team.scene == single.scene and "robots" not in single.config
    a = execute_task(single.id, single.config)["episode"]
    b = execute_task(team.id, team.config)["episode"]
    n = min(len(a["views"]), len(b["views"]))
    assert n >= 2
    for va, vb in zip(a["views"][:n], b["views"][:n], strict=True):
        assert (va["x"], va["y"], va["theta"], va["coverage"]) == \
            (vb["x"], vb["y"], vb["theta"], vb["coverage"])


def test_team_rows_are_rounds_with_the_records_makespans(quick_tasks: list[TaskSpec]) -> None:
    task = _task(quick_tasks, TEAM_ID, team_label(COORDINATED, 2))
    record = execute_task(task.id, task.config)
    assert record["status"] == "ok", record["error"]
    rows = results_rows([task], {task.id: record})
    team = TeamRecord.from_dict(record["episode"]["team"])
    assert len(rows) == len(team.rounds)
    assert [float(r["makespan"]) for r in rows] == [r.makespan for r in team.rounds]
    assert {r["robots"] for r in rows} == {"2"}
    run = Results.from_rows(rows).runs[0]
    assert run.robots == 2
    for level in (0.05, 0.1, 0.2, 0.5, 0.99):
        assert run.makespan_to(level) == team.makespan_to(level)
    total = sum(float(v["step_length"]) for v in record["episode"]["views"])
    assert run.path_length[-1] == pytest.approx(total)
    overlap = sum(team.rounds[-1].robot_coverage) - team.rounds[-1].coverage
    assert run.overlap is not None and run.overlap[-1] == pytest.approx(overlap)


def _run(label: str, scene: str, seed: int, makespan_95: float) -> RunSeries:
    cov = np.array([0.2, 0.6, 0.96])
    span = np.array([0.0, makespan_95 / 2, makespan_95])
    nan = np.full(3, np.nan)
    return RunSeries(f"{label}-{scene}-{seed}", scene, "x", "", "{}", seed, 40, "coverage",
                     ((TEAM_ID, label),), cov, span, nan, nan, nan, nan, robots=2,
                     makespan=span, overlap=np.zeros(3))


def _synthetic(faster: float, scenes: tuple[str, ...]) -> Results:
    rng = np.random.default_rng(0)
    runs = []
    for s in scenes:
        for seed in range(3):
            base = 100.0 + 20.0 * rng.random()
            runs.append(_run(team_label(INDEPENDENT, 2), s, seed, base))
            runs.append(_run(team_label(COORDINATED, 2), s, seed,
                             base - faster + rng.normal(0.0, 1.0)))
    return Results(runs, [], [])


@pytest.mark.parametrize(("faster", "verdict"), [(10.0, "holds"), (-10.0, "does not hold")])
def test_team_claim_reads_the_cluster_interval_of_makespans(faster: float, verdict: str) -> None:
    scenes = ("a", "b", "c", "d")
    spec = replace(next(c for c in CLAIMS if c.number == 25), scenes=scenes,
                   arms=(team_label(COORDINATED, 2), team_label(INDEPENDENT, 2)))
    results = _synthetic(faster, scenes)
    (claim,) = evaluate_claims(results, claims=[spec])
    assert claim.verdict == verdict
    iv = makespan_difference(results, TEAM_ID, team_label(COORDINATED, 2),
                             team_label(INDEPENDENT, 2), scenes, 0.95)
    assert iv is not None and iv.n == 4 and abs(iv.estimate + faster) < 2.0
    exp = Experiment(TEAM_ID, "t", "", scenes,
                     (Arm(team_label(INDEPENDENT, 2), "independent", robots=2),
                      Arm(team_label(COORDINATED, 2), "coordinated", robots=2)), kind="team")
    text = "\n".join(team_lines(results, exp))
    assert "| Coordinated | 2 | 12 | 12/12 |" in text and "Coordinated - Independent | 2" in text


def test_team_claim_has_no_data_without_pairs_that_reach_the_level() -> None:
    spec = replace(next(c for c in CLAIMS if c.number == 26), scenes=("a", "b"))
    (claim,) = evaluate_claims(Results([], [], []), claims=[spec])
    assert claim.verdict == "no data"


def test_stand_in_team_arms_run_the_stand_in_on_every_robot() -> None:
    team = next(e for e in stand_in_experiments("random") if e.id == TEAM_ID)
    assert {a.planner for a in team.arms} == {"independent"}
    assert {a.options["planner"] for a in team.arms} == {"random"}
    assert {a.robots for a in team.arms} == {1, 2, 4, 8}
