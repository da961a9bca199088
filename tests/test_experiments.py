"""Tests of hqcnbv.experiments: tasks, seeds, sweep (resume, failures, Dask), claims, verdicts."""

from __future__ import annotations

import json
import math
import os
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from hqcnbv.experiments import (
    Arm,
    Check,
    Experiment,
    Results,
    RunSeries,
    SuiteConfig,
    build_report,
    build_tasks,
    config_hash,
    default_suite,
    evaluate_claims,
    execute_task,
    open_executor,
    quick_suite,
    run_sweep,
    seed_sequence,
    strip_timing,
    verdict,
)
from hqcnbv.experiments.claims import exceeds, within
from hqcnbv.experiments.directory import save_suite, save_tasks
from hqcnbv.experiments.runner import load_record, run_path
from hqcnbv.experiments.stats import smooth, trace_gaps, trace_metrics
from hqcnbv.planners.random import RandomPlanner


def tiny_suite(arms: tuple[Arm, ...] | None = None, *, seeds: int = 2, views: int = 4,
               scenes: tuple[str, ...] = ("S2",)) -> SuiteConfig:
    arms = arms or (Arm("A", "random", {"max_step": 2.0}), Arm("B", "random", {"max_step": 3.0}))
    exp = Experiment("E5", "tiny", "", scenes, arms)
    return SuiteConfig((exp,), seeds=seeds, max_views={"*": views}, resolution=0.5)


# ---------------------------------------------------------------- tasks and seeds

def test_seed_derivation_is_spawn_key_based_and_recorded() -> None:
    ss = seed_sequence(7, 3)
    ref = np.random.SeedSequence(entropy=7, spawn_key=(3,))
    assert np.array_equal(ss.generate_state(4), ref.generate_state(4))
    # not "seed + i": differs from SeedSequence(7 + 3)
    assert not np.array_equal(ss.generate_state(4), np.random.SeedSequence(10).generate_state(4))
    tasks = build_tasks(tiny_suite(seeds=3))
    assert sorted(t.config["seed"]["spawn_key"][0] for t in tasks if t.memberships[0][1] == "A") \
        == [0, 1, 2]
    assert all(t.config["seed"]["entropy"] == 2025 for t in tasks)


def test_seed_of_a_run_does_not_depend_on_other_runs() -> None:
    few = {t.config["seed_index"]: t.id for t in build_tasks(tiny_suite(seeds=2))
           if ("E5", "A") in t.memberships}
    many = {t.config["seed_index"]: t.id for t in build_tasks(tiny_suite(seeds=5))
            if ("E5", "A") in t.memberships}
    assert few[0] == many[0] and few[1] == many[1]


def test_config_hash_is_canonical_and_sensitive() -> None:
    a = {"x": 1, "y": {"b": 2.0, "a": [1, 2]}}
    b = {"y": {"a": [1, 2], "b": 2.0}, "x": 1}
    assert config_hash(a) == config_hash(b)
    assert config_hash(a) != config_hash({**a, "x": 2})
    t1 = build_tasks(tiny_suite(arms=(Arm("A", "random", {"max_step": 2.0}),)))
    t2 = build_tasks(tiny_suite(arms=(Arm("A", "random", {"max_step": 2.5}),)))
    assert {t.id for t in t1}.isdisjoint({t.id for t in t2})


def test_options_are_resolved_with_defaults() -> None:
    (t, *_) = build_tasks(tiny_suite(arms=(Arm("A", "random", {"max_step": 2.0}),)))
    assert t.config["options"] == {"min_step": 0.5, "max_step": 2.0, "tries": 50}


def test_default_suite_shares_runs_between_experiments() -> None:
    suite = default_suite(seeds=2)
    tasks = build_tasks(suite)
    ids = [t.id for t in tasks]
    assert len(ids) == len(set(ids))
    shared = [t for t in tasks if ("E1", "FA") in t.memberships and t.scene == "S1"]
    assert len(shared) == 2
    for t in shared:  # FA/CH on S1 is E1's FA, E2's CH, E3's CH, E4's and E5's HQC-NBV
        assert {("E2", "CH"), ("E3", "CH"), ("E4", "HQC-NBV"), ("E5", "HQC-NBV"),
                ("E6", "HQC-NBV")} <= set(t.memberships)
    assert {t.config["max_views"] for t in tasks if t.scene == "S4"
            and t.config["kind"] == "episode"} == {80}
    # one oracle bound per scene, seedless: S1-S4 (E4, E5) and every held-out scene (H)
    bounds = [t for t in tasks if t.config["kind"] == "bound"]
    held_out = next(e for e in suite.experiments if e.id == "H").scenes
    assert sorted(t.scene for t in bounds) == sorted(["S1", "S2", "S3", "S4", *held_out])
    assert len(bounds) == 4 + 38
    # the timing table's own budget
    timing = [t for t in tasks if t.memberships[0][0] == "T"]
    assert {t.config["max_views"] for t in timing} == {6}


def test_only_selects_experiments_and_rejects_unknown() -> None:
    tasks = build_tasks(default_suite(seeds=1, only=("E4",)))
    assert {m[0] for t in tasks for m in t.memberships} >= {"E4"}
    assert all(any(m[0] == "E4" for m in t.memberships) for t in tasks)
    with pytest.raises(Exception, match="E9"):
        default_suite(only=("E9",))


def test_suite_roundtrip() -> None:
    s = quick_suite(seeds=3, only=("E1",))
    assert SuiteConfig.from_dict(json.loads(json.dumps(s.to_dict()))) == s


# ---------------------------------------------------------------- convergence metrics

def test_trace_metrics_reference_values() -> None:
    trace = [10.0, 6.0, 4.0, 2.0, 1.0, 1.0]
    gaps = trace_gaps(trace, 0.0)
    assert gaps is not None
    np.testing.assert_allclose(gaps, [1.0, 0.6, 0.4, 0.2, 0.1, 0.1])
    np.testing.assert_allclose(smooth([1.0, 3.0, 5.0, 7.0], 2), [1.0, 2.0, 4.0, 6.0])
    m = trace_metrics(trace, 0.5, 0.0, tol=0.25, window=2)
    assert m["final_gap"] == pytest.approx(0.05)
    # smoothed gaps (window 2): 1, .8, .5, .3, .15 -> first <= .25 at iteration 5
    assert m["iters_to_tol"] == 5.0
    assert m["iterations"] == 6.0
    # shifted Hamiltonian: same normalised metrics
    m2 = trace_metrics([v - 3.0 for v in trace], 0.5 - 3.0, -3.0, tol=0.25, window=2)
    assert m2["final_gap"] == pytest.approx(m["final_gap"])
    assert m2["iters_to_tol"] == m["iters_to_tol"]
    assert trace_gaps([1.0, 0.5], 1.0) is None  # already at the ground energy


# ---------------------------------------------------------------- verdict rules

def test_verdict_rules() -> None:
    p, f, n = Check("p", True), Check("f", False), Check("n", None)
    assert verdict([p, p]) == "holds"
    assert verdict([p, f]) == "partly"
    assert verdict([f, f]) == "does not hold"
    assert verdict([p, n]) == "partly"
    assert verdict([f, n]) == "does not hold"
    assert verdict([n, n]) == "no data"


def test_exceeds_is_a_paired_interval_above_zero() -> None:
    # paired by seed: a constant difference of 1 exceeds however large the spread over seeds
    # (under the former unpaired one-standard-error rule, [0, 3, 6] vs [-1, 2, 5] did not)
    assert exceeds([10, 11, 12], [5, 6, 7]) is True
    assert exceeds([2, 3, 4], [1, 2, 3]) is True
    assert exceeds([0, 3, 6], [-1, 2, 5]) is True
    # the same means, but the differences change sign across seeds -> not
    assert exceeds([1, 4, 4], [2, 3, 2]) is False
    # a zero difference in every seed never exceeds
    assert exceeds([1, 2, 3], [1, 2, 3]) is False
    assert exceeds([1.0], []) is None
    assert exceeds([1.0], [0.0]) is None  # one pair: no interval
    # pairs are matched by seed index, not by position
    assert exceeds({0: 5.0, 3: 6.0}, {3: 1.0, 0: 2.0}) is True
    assert exceeds({0: 5.0, 3: 6.0}, {1: 1.0, 2: 2.0}) is None
    assert within(5.0, 4.0, 6.0) is True and within(7.0, 4.0, 6.0) is False
    assert within(None, 0, 1) is None


def _run(rid: str, scene: str, members: list[tuple[str, str]], coverage: list[float],
         path: list[float] | None = None, *, seed: int = 0, max_views: int = 40,
         terminated: str = "max_views", gap: float = math.nan, its: float = math.nan
         ) -> RunSeries:
    n = len(coverage)
    path = path if path is not None else [float(i) for i in range(n)]
    return RunSeries(rid, scene, "x", "", "{}", seed, max_views, terminated, tuple(members),
                     np.asarray(coverage, float), np.asarray(path, float), np.zeros(n),
                     np.full(n, gap), np.full(n, its), np.full(n, 150.0))


def _reach(v90: int, n: int = 20) -> list[float]:
    """Coverage that first reaches 0.9 at view ``v90``."""
    return [min(0.89, 0.1 * k) if k < v90 else 0.9 + 0.001 * k for k in range(1, n + 1)]


def test_claim1_holds_partly_and_fails_on_synthetic_results() -> None:
    def results(ne_s1: list[int], ne_s2: list[int]) -> Results:
        runs = []
        for s, ne in (("S1", ne_s1), ("S2", ne_s2)):
            for i, (fa, n) in enumerate(zip([10, 9, 11], ne, strict=True)):
                runs.append(_run(f"fa{s}{i}", s, [("E1", "FA")], _reach(fa), seed=i))
                runs.append(_run(f"ne{s}{i}", s, [("E1", "NE")], _reach(n), seed=i))
        return Results(runs, [], [])

    # FA mean 10; NE 13.158 (+31.58 %) on S1, 15.263 (+52.63 %) on S2 -> holds
    good = evaluate_claims(results([13, 13, 14], [15, 15, 16]))[0]
    assert good.verdict == "holds", good.checks
    assert good.values["S1"]["extra_pct"] == pytest.approx(100 * (40 / 3 / 10 - 1))
    # S2: NE needs more views, but only +10 % -> partly
    part = evaluate_claims(results([13, 13, 14], [11, 11, 11]))[0]
    assert part.verdict == "partly"
    # NE needs fewer views on both scenes -> does not hold
    bad = evaluate_claims(results([8, 8, 8], [8, 8, 8]))[0]
    assert bad.verdict == "does not hold"
    # no E1 data -> no data
    assert evaluate_claims(Results([], [], []))[0].verdict == "no data"


def test_claim9_path_length_rules() -> None:
    def results(h: float, r: float) -> Results:
        runs = []
        for s in ("S1", "S2", "S3"):
            for i in range(3):
                cov = [0.5, 0.8, 0.96]
                runs.append(_run(f"h{s}{i}", s, [("E5", "HQC-NBV")], cov,
                                 [0.0, h / 2, h + 0.1 * i], seed=i))
                runs.append(_run(f"r{s}{i}", s, [("E5", "RH-NBV")], cov,
                                 [0.0, r / 2, r + 0.1 * i], seed=i))
        return Results(runs, [], [])

    c9 = evaluate_claims(results(32.0, 56.0))[8]  # 42.8 % shorter, S2 32 vs 56
    assert c9.verdict == "holds", [(c.description, c.passed) for c in c9.checks]
    assert c9.values["S2"]["reduction_pct"] == pytest.approx(100 * (1 - 32.1 / 56.1))
    assert evaluate_claims(results(56.0, 32.0))[8].verdict == "does not hold"
    assert evaluate_claims(results(50.0, 56.0))[8].verdict == "partly"  # shorter, not by 20 %


def test_claim5_views_need_runs_that_reach_the_level() -> None:
    def results(reach: bool, budget: int) -> Results:
        runs = []
        for s, v in (("S1", 12), ("S2", 10), ("S3", 14), ("S4", 50)):
            n = 80 if s == "S4" else budget
            for i in range(2):
                cov = _reach(v, n) if reach else [0.5] * n
                runs.append(_run(f"{s}{i}", s, [("E4", "HQC-NBV")], cov, seed=i, max_views=n))
        return Results(runs, [], [])

    assert evaluate_claims(results(True, 40))[4].verdict == "holds"
    # never reaching 90 % within a budget of 6 must not pass "within 15 views"
    c5 = evaluate_claims(results(False, 6))[4]
    assert c5.verdict == "does not hold", [(c.description, c.passed) for c in c5.checks]


def test_claim4_uses_normalised_gaps() -> None:
    runs = []
    for s in ("S1", "S2"):
        for i in range(3):
            runs.append(_run(f"ch{s}{i}", s, [("E3", "CH")], [0.5], gap=0.01 + 0.001 * i,
                             its=20 + i, seed=i))
            for a in ("NC", "SQX"):
                runs.append(_run(f"{a}{s}{i}", s, [("E3", a)], [0.5], gap=0.2 + 0.001 * i,
                                 its=90 + i, seed=i))
    c4 = evaluate_claims(Results(runs, [], []))[3]
    assert c4.verdict == "holds"
    assert c4.values["S1"]["final_gap"]["CH"]["mean"] == pytest.approx(0.011)


# ---------------------------------------------------------------- sweeps

def _records(out: Path) -> dict[str, object]:
    return {p.stem: strip_timing(json.loads(p.read_text())) for p in (out / "runs").glob("*.json")}


def test_execute_task_matches_explore_and_records_seed() -> None:
    from hqcnbv.loop import explore
    from hqcnbv.planners import make_planner
    from hqcnbv.world import load_scene

    (t, *_) = build_tasks(tiny_suite(seeds=1))
    rec = execute_task(t.id, t.config)
    assert rec["status"] == "ok" and rec["id"] == t.id
    assert rec["config"]["seed"] == {"entropy": 2025, "spawn_key": [0]}
    from hqcnbv.loop.starts import random_start

    assert t.config["start"] == "random"
    scene = load_scene("S2", resolution=0.5)
    scene = scene.with_start(random_start(scene, master_seed=2025, seed_index=0))
    ep = explore(scene, make_planner("random", {"max_step": 2.0}),
                 coverage_target=1.0, max_views=4, seed=np.random.SeedSequence(2025,
                                                                                spawn_key=(0,)))
    assert strip_timing(rec["episode"]) == strip_timing(ep.to_dict())


def test_interrupted_sweep_resumes_to_the_same_results(tmp_path: Path) -> None:
    suite = tiny_suite(seeds=3)
    tasks = build_tasks(suite)
    full = tmp_path / "full"
    s_full = run_sweep(tasks, full)
    assert (s_full.ran, s_full.skipped, s_full.failed) == (len(tasks), 0, 0)

    part = tmp_path / "part"
    s1 = run_sweep(tasks, part, max_tasks=2)
    assert (s1.ran, s1.remaining) == (2, len(tasks) - 2)
    first = {p.name: p.stat().st_mtime_ns for p in (part / "runs").glob("*.json")}
    assert len(first) == 2
    seen: list[str] = []
    s2 = run_sweep(tasks, part, on_record=lambda r: seen.append(r["id"]))
    assert (s2.skipped, s2.ran) == (2, len(tasks) - 2)
    assert not set(seen) & {Path(n).stem for n in first}       # finished runs not recomputed
    assert {p.name: p.stat().st_mtime_ns for p in (part / "runs").glob("*.json")
            if p.name in first} == first
    assert _records(part) == _records(full)
    s3 = run_sweep(tasks, part)
    assert (s3.ran, s3.skipped) == (0, len(tasks))


_BOMB = {"armed": True, "resets": 0}


class _Bomb(RandomPlanner):
    """``random``, but the second episode raises KeyboardInterrupt while armed."""

    name = "test-bomb"

    def reset(self, context, rng):  # type: ignore[no-untyped-def]
        _BOMB["resets"] += 1
        if _BOMB["armed"] and _BOMB["resets"] == 2:
            raise KeyboardInterrupt
        super().reset(context, rng)


def test_keyboard_interrupt_stops_and_rerun_resumes(tmp_path: Path, monkeypatch,
                                                    temp_planner) -> None:
    temp_planner(_Bomb)
    monkeypatch.setitem(_BOMB, "armed", True)
    monkeypatch.setitem(_BOMB, "resets", 0)
    tasks = build_tasks(tiny_suite(arms=(Arm("A", "test-bomb", {}),), seeds=3))
    with pytest.raises(KeyboardInterrupt):
        run_sweep(tasks, tmp_path / "x")
    done = sorted(p.stem for p in (tmp_path / "x" / "runs").glob("*.json"))
    assert done == [tasks[0].id]  # seed 0 finished before the interrupt, seed 1 did not
    mtime = run_path(tmp_path / "x", tasks[0].id).stat().st_mtime_ns
    _BOMB["armed"] = False
    s = run_sweep(tasks, tmp_path / "x")
    assert (s.skipped, s.ran) == (1, 2)
    assert run_path(tmp_path / "x", tasks[0].id).stat().st_mtime_ns == mtime
    ref = run_sweep(tasks, tmp_path / "ref")
    assert ref.ran == 3 and _records(tmp_path / "x") == _records(tmp_path / "ref")


def test_failing_run_is_recorded_and_retried(tmp_path: Path) -> None:
    suite = tiny_suite(arms=(Arm("A", "random", {"max_step": 2.0}),
                             Arm("Missing", "no-such-planner", {"x": 1})), seeds=2)
    tasks = build_tasks(suite)
    s = run_sweep(tasks, tmp_path)
    assert (s.ran, s.failed) == (4, 2)
    failed = [t for t in tasks if t.planner == "no-such-planner"]
    rec = load_record(run_path(tmp_path, failed[0].id))
    assert rec is not None and rec["status"] == "failed"
    assert rec["error"]["type"] == "UnknownNameError"
    assert "no-such-planner" in rec["error"]["message"] and "Traceback" in \
        rec["error"]["traceback"]
    ok = [t for t in tasks if t.planner == "random"]
    assert all(load_record(run_path(tmp_path, t.id))["status"] == "ok" for t in ok)
    save_suite(tmp_path, suite)
    save_tasks(tmp_path, tasks)
    rep = build_report(tmp_path)
    assert (rep.n_ok, rep.n_failed) == (2, 2)
    text = rep.report.read_text()
    assert "## Failed runs" in text and failed[0].id in text and "UnknownNameError" in text
    again = run_sweep(tasks, tmp_path)
    assert (again.skipped, again.ran, again.failed) == (2, 2, 2)  # failed ones are retried
    none = run_sweep(tasks, tmp_path, retry_failed=False)
    assert none.ran == 0


def test_process_pool_equals_serial(tmp_path: Path) -> None:
    tasks = build_tasks(tiny_suite(seeds=2, views=3))
    run_sweep(tasks, tmp_path / "serial")
    with open_executor(workers=2) as ex:
        s = run_sweep(tasks, tmp_path / "pool", executor=ex)
    assert s.ran == len(tasks) and s.failed == 0
    assert _records(tmp_path / "pool") == _records(tmp_path / "serial")


@pytest.mark.slow
def test_local_cluster_equals_serial(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    tasks = build_tasks(tiny_suite(seeds=2, views=3))
    run_sweep(tasks, tmp_path / "serial")
    with open_executor(dask_local=2) as ex:
        s = run_sweep(tasks, tmp_path / "dask", executor=ex)
    assert s.ran == len(tasks) and s.failed == 0
    assert _records(tmp_path / "dask") == _records(tmp_path / "serial")


def test_stand_in_table_keeps_ids_and_labels() -> None:
    from hqcnbv.experiments.experiment_table import default_experiments, stand_in_experiments

    for e, s in zip(default_experiments(), stand_in_experiments(), strict=True):
        assert (e.id, e.kind, e.scenes) == (s.id, s.kind, s.scenes)
        assert [a.label for a in e.arms if a.planner != "oracle"] == [a.label for a in s.arms]
        if e.kind == "team":  # every robot runs the stand-in
            assert {(a.planner, a.options["planner"]) for a in s.arms} == {("independent",
                                                                             "random")}
            assert [a.robots for a in e.arms] == [a.robots for a in s.arms]
        else:
            assert {a.planner for a in s.arms} <= {"random"}


def _table_problems(experiments: tuple[Experiment, ...], claims: tuple) -> list[str]:
    """What is inconsistent between an experiment table and a claims table."""
    ids = [e.id for e in experiments]
    problems = [f"duplicate experiment id {i}" for i in sorted(set(ids)) if ids.count(i) > 1]
    by_id = {e.id: e for e in experiments}
    for c in claims:
        exp = by_id.get(c.experiment)
        if exp is None:
            problems.append(f"claim {c.number}: no experiment {c.experiment}")
            continue
        problems += [f"claim {c.number}: {c.experiment} has no arm {a}"
                     for a in c.arms if a not in {arm.label for arm in exp.arms}]
        problems += [f"claim {c.number}: {c.experiment} has no scene {s}"
                     for s in c.scenes if s not in exp.scenes]
    return problems


def test_claims_and_experiment_tables_are_consistent() -> None:
    from hqcnbv.experiments import CLAIMS, EXPERIMENTS
    from hqcnbv.experiments.experiment_table import EXPERIMENT_IDS, FIGURE_NAMES

    assert _table_problems(EXPERIMENTS, CLAIMS) == []
    # the paper's eleven, then the objective formulation's targets (12-18, experiment E7),
    # then the lookahead formulation's (19-22, experiment E8), then the two held-out ones
    # (23-24, experiment H), then the team experiment's (25-26, TEAM)
    assert [c.number for c in CLAIMS] == list(range(1, 27))
    # the paper's experiments first; the held-out one (H) after every single-robot experiment
    # beyond the paper, then the team experiment
    assert EXPERIMENT_IDS[:7] == ("E1", "E2", "E3", "E4", "E5", "E6", "T")
    assert EXPERIMENT_IDS[-2:] == ("H", "TEAM")
    assert {k.removesuffix("-metrics") for k in FIGURE_NAMES} <= set(EXPERIMENT_IDS)
    # the check itself finds a claim reading a missing experiment, arm or scene, and a
    # duplicate id
    broken = (replace(CLAIMS[0], experiment="E9"), replace(CLAIMS[1], arms=("IG", "XX")),
              replace(CLAIMS[5], scenes=("S7",)))
    assert len(_table_problems(EXPERIMENTS, broken)) == 3
    assert _table_problems((*EXPERIMENTS, EXPERIMENTS[0]), ()) == ["duplicate experiment id E1"]
    with pytest.raises(Exception, match="duplicate experiment ids"):
        SuiteConfig((*EXPERIMENTS, EXPERIMENTS[0]))


def test_quick_suite_is_small() -> None:
    q = quick_suite()
    assert q.seeds == 2 and q.resolution == 0.5 and q.quick
    assert max(q.max_views.values()) <= 8
    assert replace(q, quick=False) != q
    assert os.path.basename(__file__) == "test_experiments.py"
