"""End-to-end tests of ``hqcnbv reproduce`` and ``hqcnbv report``."""

from __future__ import annotations

import argparse
import csv
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hqcnbv.cli import report as report_cli
from hqcnbv.cli import reproduce as reproduce_cli
from hqcnbv.errors import HqcnbvError
from hqcnbv.experiments import experiment_table as table_mod
from hqcnbv.experiments import tasks as tasks_mod
from hqcnbv.experiments.claims import VERDICTS
from hqcnbv.planners.random import RandomPlanner


def _cli(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="hqcnbv")
    sub = parser.add_subparsers()
    reproduce_cli.register(sub)
    report_cli.register(sub)
    args = parser.parse_args(list(argv))
    return int(args.func(args))


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _per_run(rows: list[dict[str, str]], member: str, scene: str) -> dict[str, list[dict]]:
    out: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        if r["kind"] == "episode" and r["status"] == "ok" and r["scene"] == scene \
                and member in r["memberships"].split():
            out.setdefault(r["run_id"], []).append(r)
    for v in out.values():
        v.sort(key=lambda r: int(r["view"]))
    return out


@pytest.mark.slow
def test_quick_sweep_end_to_end_with_the_real_planners(quick_sweep: Path) -> None:
    """The real --quick configuration (hqc with every ansatz and Hamiltonian, rhnbv, frontier,
    greedy, the exact control and the engine timing, on a 2-process pool): its figures, its
    report and the report's numbers recomputed from results.csv alone."""
    out = quick_sweep
    for name in ("fig2_entanglement.png", "fig3_coherence.png", "fig4_convergence.png",
                 "fig4_scaling.png", "fig6_comparison.png", "fig7_metrics.png",
                 "fig5_samples_S1.png", "fig5_samples_S2.png", "fig5_samples_S3.png",
                 "fig_team.png"):
        assert (out / name).stat().st_size > 1000, name
    text = (out / "REPORT.md").read_text()
    for needle in ("CPUs", "Packages:", "master seed 2025", "Wall time:", "## Claims",
                   "## How to read this report", "## Planning time per view", "SeedSequence",
                   "Produced by commit", "### TEAM", "| arm | K | runs | reached 90 % |",
                   "| Coordinated-greedy-K2 - Independent-K2", "CPU time of the "):
        assert needle in text, needle
    # the rules are written once, at the top (they were a "Verdict rules" section under the
    # claims before the held-out issue)
    assert text.index("## How to read this report") < text.index("## Setup")
    assert text.count("percentile-bootstrap interval") == 2 and "### Verdict rules" not in text
    claims = json.loads((out / "claims.json").read_text())["claims"]
    assert [c["number"] for c in claims] == list(range(1, 27))  # the paper's 11, E7, E8, H, TEAM
    assert all(c["verdict"] in VERDICTS for c in claims)
    for c in claims:
        assert f"| {c['number']} | {c['figure']} |" in text and f"**{c['verdict']}**" in text

    # recompute numbers from results.csv alone and compare with the report's
    rows = _rows(out / "results.csv")
    views = {rid: [float(r["coverage"]) for r in rs]
             for rid, rs in _per_run(rows, "E5:HQC-NBV", "S1").items()}
    cov16 = [cv[min(16, len(cv)) - 1] for cv in views.values()]
    c6 = claims[5]["values"]["HQC-NBV"]
    assert c6["n"] == 2 and c6["mean"] == pytest.approx(float(np.mean(cov16)), abs=1e-12)
    assert f"HQC-NBV {100 * np.mean(cov16):.1f} ± {100 * np.std(cov16, ddof=1):.1f} %" \
        in claims[5]["ours"]
    assert claims[5]["ours"].replace("|", "\\|") in text

    def views_to_90(member: str, scene: str) -> list[int]:
        out_ = []
        for rs in _per_run(rows, member, scene).values():
            hit = [int(r["view"]) for r in rs if float(r["coverage"]) >= 0.9 - 1e-12]
            out_.append(hit[0] if hit else int(rs[0]["max_views"]))
        return out_

    fa, ne = views_to_90("E1:FA", "S1"), views_to_90("E1:NE", "S1")
    extra = 100 * (np.mean(ne) / np.mean(fa) - 1)
    assert claims[0]["values"]["S1"]["extra_pct"] == pytest.approx(extra, abs=1e-9)

    gaps = []
    for rs in _per_run(rows, "E3:CH", "S2").values():
        g = [float(r["final_gap"]) for r in rs if r["final_gap"]]
        gaps.append(np.mean(g))
    assert len(gaps) == 2
    assert claims[3]["values"]["S2"]["final_gap"]["CH"]["mean"] == pytest.approx(np.mean(gaps))
    assert claims[3]["verdict"] != "no data"


@pytest.mark.slow
def test_quick_sweep_report_step_and_rerun(quick_sweep: Path, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """On a copy of the quick sweep: the report step alone rebuilds the same numbers, and a
    rerun recomputes nothing."""
    out = tmp_path / "q"
    shutil.copytree(quick_sweep, out)
    claims = json.loads((out / "claims.json").read_text())["claims"]
    before = (out / "results.csv").read_text()
    assert _cli("report", str(out)) == 0
    assert (out / "results.csv").read_text() == before
    assert json.loads((out / "claims.json").read_text())["claims"] == claims
    capsys.readouterr()
    mtimes = {p.name: p.stat().st_mtime_ns for p in (out / "runs").iterdir()}
    assert _cli("reproduce", "--quick", "--out", str(out), "--workers", "2",
                "--no-progress", "--no-report") == 0
    assert "0 run" in capsys.readouterr().out
    assert {p.name: p.stat().st_mtime_ns for p in (out / "runs").iterdir()} == mtimes
    sessions = json.loads((out / "sweep.json").read_text())["sessions"]
    assert [s["ran"] for s in sessions] == [len(mtimes), 0]


class _CrashPlanner(RandomPlanner):
    """A planner whose every plan raises (a run that fails after validation)."""

    name = "test-crash"

    def plan(self, obs):  # type: ignore[no-untyped-def]
        raise RuntimeError("test-crash cannot plan")


def _with_arm(monkeypatch, arm: table_mod.Arm) -> None:  # type: ignore[no-untyped-def]
    table = tuple(
        table_mod.Experiment(e.id, e.title, e.figure, e.scenes[:1], (*e.arms[:1], arm),
                             e.kind, 1, 3)
        for e in table_mod.stand_in_experiments() if e.id in ("E1", "E5"))
    monkeypatch.setattr(tasks_mod, "default_experiments", lambda: table)


def test_failed_runs_exit_1_and_are_reported(tmp_path: Path, monkeypatch,  # type: ignore[no-untyped-def]
                                             temp_planner) -> None:
    temp_planner(_CrashPlanner)
    _with_arm(monkeypatch, table_mod.Arm("Crash", "test-crash"))
    out = tmp_path / "f"
    assert _cli("reproduce", "--quick", "--out", str(out), "--workers", "1",
                "--no-progress") == 1
    text = (out / "REPORT.md").read_text()
    assert "test-crash cannot plan" in text and "RuntimeError" in text


def test_unknown_planner_is_an_input_error_before_any_run(tmp_path: Path, monkeypatch  # type: ignore[no-untyped-def]
                                                         ) -> None:
    _with_arm(monkeypatch, table_mod.Arm("Ghost", "no-such-planner"))
    out = tmp_path / "f"
    with pytest.raises(HqcnbvError, match=r"E1:Ghost, E5:Ghost \(planner no-such-planner\): "
                                          "unknown planner 'no-such-planner'"):
        _cli("reproduce", "--quick", "--out", str(out), "--workers", "1", "--no-progress")
    assert not out.exists()


def test_report_needs_a_sweep_directory(tmp_path: Path) -> None:
    with pytest.raises(HqcnbvError, match="suite.json"):
        _cli("report", str(tmp_path))


def test_only_rejects_unknown_experiment(tmp_path: Path) -> None:
    with pytest.raises(HqcnbvError, match="E42"):
        _cli("reproduce", "--quick", "--only", "E42", "--out", str(tmp_path))


@pytest.mark.slow
def test_real_planners_timing_table(tmp_path: Path) -> None:
    """The real (registered) hqc planner on the quick timing experiment, all three engines."""
    out = tmp_path / "t"
    code = _cli("reproduce", "--quick", "--only", "T", "--seeds", "1", "--out", str(out),
                "--workers", "1", "--no-progress")
    assert code in (0, 1)
    recs = [json.loads(p.read_text()) for p in (out / "runs").glob("*.json")]
    assert len(recs) == 3
    for r in recs:
        assert r["status"] in ("ok", "failed")
        if r["status"] == "failed":
            assert r["error"]["traceback"]
        else:
            assert len(r["episode"]["views"]) == 3
    assert "## Planning time per view" in (out / "REPORT.md").read_text()


def _stand_in_table(monkeypatch, ids: tuple[str, ...]) -> None:  # type: ignore[no-untyped-def]
    # E1 on S1, E5 on S2: the grown suite has tasks of its own
    table = tuple(
        table_mod.Experiment(e.id, e.title, e.figure, e.scenes[i:i + 1], e.arms[:2], e.kind, 1,
                             3)
        for i, e in enumerate(e for e in table_mod.stand_in_experiments() if e.id in ids))
    monkeypatch.setattr(tasks_mod, "default_experiments", lambda: table)


def test_base_extends_an_earlier_sweep_running_only_the_new_tasks(  # type: ignore[no-untyped-def]
        tmp_path: Path, monkeypatch, capsys) -> None:
    """A suite grown by an experiment, with --base the earlier results.parquet: the earlier
    runs are taken, not rerun; the report has every run, and the earlier rows unchanged."""
    from hqcnbv.experiments.store import read_parquet, table_to_rows

    _stand_in_table(monkeypatch, ("E1",))
    first = tmp_path / "a"
    assert _cli("reproduce", "--quick", "--out", str(first), "--workers", "1",
                "--no-progress") == 0
    old_table, old = read_parquet(first / "results.parquet")
    n_old = len(old.tasks)
    _stand_in_table(monkeypatch, ("E1", "E5"))
    grown = tmp_path / "b"
    capsys.readouterr()
    assert _cli("reproduce", "--quick", "--out", str(grown), "--workers", "1", "--no-progress",
                "--base", str(first / "results.parquet")) == 0
    out = capsys.readouterr().out
    assert f"{n_old} already done" in out
    runs = {p.stem for p in (grown / "runs").iterdir()}
    assert runs and not runs & {t.id for t in old.tasks}
    table, stored = read_parquet(grown / "results.parquet")
    assert len(stored.tasks) > n_old and len(stored.sessions) == 2
    rows = table_to_rows(table)
    assert {r["run_id"] for r in rows} == {t.id for t in stored.tasks}
    strip = [{k: v for k, v in r.items() if k != "memberships"} for r in table_to_rows(old_table)]
    kept = [{k: v for k, v in r.items() if k != "memberships" and k in strip[0]}
            for r in rows if r["run_id"] in {t.id for t in old.tasks}]
    assert kept == strip
    # the report step alone rebuilds the same table from the folder and its base
    before = (grown / "results.csv").read_text()
    assert _cli("report", str(grown)) == 0
    assert (grown / "results.csv").read_text() == before
    with pytest.raises(HqcnbvError, match="holds another base table"):
        _cli("reproduce", "--quick", "--out", str(grown), "--workers", "1", "--no-progress",
             "--base", str(grown / "results.parquet"))
    with pytest.raises(HqcnbvError, match="no such file"):
        _cli("reproduce", "--quick", "--out", str(tmp_path / "c"), "--workers", "1",
             "--base", str(tmp_path / "missing.parquet"))
