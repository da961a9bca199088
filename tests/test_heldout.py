"""The held-out experiment H: its scenes and arms, the scene references, the quick slice, and a
tiny held-out sweep through the report (per scene and pooled, with intervals)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from hqcnbv.errors import ConfigError, HqcnbvError, SceneError
from hqcnbv.experiments import build_report, build_tasks, quick_suite, resolve_scene, run_sweep
from hqcnbv.experiments.compare import POOLED
from hqcnbv.experiments.directory import save_suite, save_tasks
from hqcnbv.experiments.experiment_table import (
    EXPERIMENTS,
    GREEDY,
    HELD_OUT,
    HELD_OUT_ARMS,
    HELD_OUT_SKIPPED,
    Arm,
    Experiment,
    arm_title,
    heldout_arms,
)
from hqcnbv.experiments.readme import readme_block, readme_table_from
from hqcnbv.experiments.scenes import generated_ref, map_dirs, parse_generated, scene_label
from hqcnbv.experiments.splits import HELD_OUT_SEEDS, check_scene_ref
from hqcnbv.experiments.tasks import SuiteConfig
from hqcnbv.world.generate import generate_scene

ROOT = Path(__file__).resolve().parents[1]


def _heldout() -> Experiment:
    return next(e for e in EXPERIMENTS if e.id == HELD_OUT)


def test_heldout_scenes_are_thirty_six_generated_and_the_two_maps() -> None:
    h = _heldout()
    scenes = h.scenes
    gen = [parse_generated(s) for s in scenes if s.startswith("gen:")]
    assert [k for k, _, _ in gen] == ["rooms"] * 12 + ["maze"] * 12 + ["clutter"] * 12
    seeds = [s for _, s, _ in gen]
    assert len(set(seeds)) == 36 and all(s in HELD_OUT_SEEDS for s in seeds)
    assert scenes[36:] == ("map:depot", "map:tb3_sandbox")
    assert h.seeds == 1 and h.start == "random"  # the scene is the unit: one start each
    # every one of them is refused as a tuning scene: tuning and evaluation stay apart
    for ref in scenes:
        with pytest.raises(ConfigError):
            check_scene_ref(ref)


def test_heldout_arms_are_every_planner_arm_of_the_comparisons() -> None:
    h = _heldout()
    e5 = next(e for e in EXPERIMENTS if e.id == "E5")
    online = [a for a in e5.arms if a.planner != "oracle" and a.label not in HELD_OUT_SKIPPED]
    assert list(h.arms[:len(online)]) == online  # E5's arms first, greedy in
    assert GREEDY in [a.label for a in h.arms] and arm_title(GREEDY) == "Greedy (ours)"
    assert [a.label for a in h.arms if a.planner == "oracle"] == [h.arms[-1].label]  # last
    labels = [a.label for a in h.arms]
    assert "LA-inter" in labels and not set(HELD_OUT_SKIPPED) & set(labels)
    assert h.arms == HELD_OUT_ARMS and len(labels) == len(set(labels))
    # a later comparison's arms join; a repeat of an earlier planner+options does not
    extra = Experiment("E9", "x", "", ("S1",), (Arm("dup", "greedy"), Arm("new", "frontier",
                                                                           {"n_headings": 8})))
    labels = [a.label for a in heldout_arms((*EXPERIMENTS, extra))]
    assert "new" in labels and "dup" not in labels


def test_scene_references_resolve() -> None:
    ref = generated_ref("maze", 1000004, (12.0, 10.0))
    assert ref == "gen:maze:1000004:12x10"
    assert parse_generated(ref) == ("maze", 1000004, (12.0, 10.0))
    s = resolve_scene(ref, 0.5)
    assert s.geometry_hash == generate_scene("maze", 1000004, size=(12.0, 10.0),
                                             resolution=0.5).geometry_hash
    assert resolve_scene("map:depot", 0.5).name == "depot"
    assert resolve_scene("S2").shape == (80, 80)
    assert scene_label("gen:rooms:1000003") == "rooms-1000003" and scene_label("map:x") == "x"
    assert map_dirs()[-2] == ROOT / "tests" / "data" / "maps"
    with pytest.raises(SceneError, match="gen:KIND:SEED"):
        resolve_scene("gen:rooms")
    with pytest.raises(SceneError, match="no map nowhere.yaml"):
        resolve_scene("map:nowhere")
    with pytest.raises(HqcnbvError):
        resolve_scene("gen:volcano:1000000")


def test_quick_suite_runs_a_slice_of_the_heldout_experiment() -> None:
    h = next(e for e in quick_suite().experiments if e.id == HELD_OUT)
    assert h.scenes == ("gen:rooms:1000000", "gen:maze:1000012", "gen:clutter:1000024",
                        "map:depot")
    assert h.arms == tuple(a for a in _heldout().arms if a.planner != "oracle")


def test_tiny_heldout_sweep_reports_per_scene_and_pooled(tmp_path: Path) -> None:
    scenes = (generated_ref("rooms", 1000000, (12.0, 12.0)), "map:tb3_sandbox")
    exp = replace(_heldout(), scenes=scenes, seeds=3,  # seeds nested in scenes
                  arms=(Arm("A", "random", {"max_step": 2.0}), Arm(GREEDY, "random",
                                                                    {"max_step": 3.0})))
    suite = SuiteConfig((exp,), seeds=3, max_views={"*": 4}, resolution=0.5)
    tasks = build_tasks(suite)
    assert len(tasks) == 2 * 2 * 3 and all(t.config["scene_hash"] for t in tasks)
    save_suite(tmp_path, suite)
    save_tasks(tmp_path, tasks)
    assert run_sweep(tasks, tmp_path).failed == 0
    rep = build_report(tmp_path)
    assert rep.n_ok == 12
    text = (tmp_path / "REPORT.md").read_text()
    # the suite's time against its budget, from the runs' CPU times, by experiment
    assert "- CPU time by experiment [s]: H " in text
    assert "- The suite without TEAM: " in text and "within its budget of 15 min" in text
    assert "The suite with TEAM" not in text  # no team experiment in this suite
    section = text[text.index("### H:"):text.index("## Planning time")]
    assert "| rooms-1000000 (12x12) | A | 3 |" in section
    assert "| tb3_sandbox | Greedy (ours) | 3 |" in section
    assert "| pooled | A | 6 |" in section and "Paired differences to A" in section
    import json

    comp = json.loads((tmp_path / "claims.json").read_text())["comparisons"][HELD_OUT]
    rows = {(r["arm"], r["scene"]): r for r in comp["rows"]}
    pooled = rows[(GREEDY, POOLED)]
    # the pooled interval is a cluster bootstrap: its n counts scenes, not (scene, seed) pairs
    assert pooled["runs"] == 6 and pooled["diffs"]["cov20"]["n"] == 2
    mean = pooled["means"]["final"]
    assert mean["low"] <= mean["estimate"] <= mean["high"]
    assert set(comp["levels"]) == set(scenes)
    # the summary table reads the held-out columns from claims.json
    table = readme_table_from(tmp_path)
    assert "| A | – |" in table and "(reference)" in table


def test_readme_summary_matches_the_stored_report() -> None:
    block = readme_block((ROOT / "README.md").read_text(encoding="utf-8"))
    assert block is not None, "README.md lacks the reproduction summary block"
    assert block == readme_table_from(ROOT / "docs" / "reproduction"), (
        "README's summary table differs from the stored report; regenerate it with "
        "`hqcnbv report --readme-table docs/reproduction/`")


def test_summary_rows_and_paper_columns_from_synthetic_comparisons() -> None:
    from hqcnbv.experiments.readme import summary_lines

    def row(arm: str, est: float) -> dict[str, object]:
        iv = {"estimate": est, "low": est - 1.0, "high": est + 1.0, "n": 4}
        return {"arm": arm, "scene": "pooled", "runs": 4,
                "means": {"views90": iv, "cov20": iv, "cov40": iv, "path": iv},
                "diffs": {"views90": {**iv, "estimate": -3.0, "low": -4.0, "high": -2.0}}}

    comps = {
        "E5": {"scenes": ["S1", "S2", "S3", "S4"], "arms": ["A", "B"], "reference": "A",
               "rows": [row("A", 20.0), row("B", 17.0)]},
        "E8": {"scenes": ["S1", "S2", "S3"], "arms": ["C"], "reference": "C",
               "rows": [row("C", 15.0)]},
        HELD_OUT: {"scenes": ["g1", "g2"], "arms": ["A", "C"], "reference": "A",
                   "rows": [row("A", 30.0), row("C", 28.0)]},
    }
    lines = summary_lines({"claims": [], "comparisons": comps})
    body = {ln.split(" | ")[0].lstrip("| "): ln for ln in lines[2:] if ln.startswith("| ")}
    assert list(body) == ["A", "C", "B"]  # held-out arms, then E5's left out of it
    # C's only paper-scene comparison covers S1-S3, not S1-S4: no S1-S4 cells
    assert body["C"].split(" | ")[2:5] == ["–", "–", "–"]
    assert body["B"].split(" | ")[2] == "17.0 (better)" and body["B"].split(" | ")[5] == "–"
