"""Tuning apart from evaluation (experiments.splits) and the Optuna tuning (experiments.tuning,
hqcnbv tune)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path
from typing import Any

import pytest

from hqcnbv.cli.main import main
from hqcnbv.errors import ConfigError
from hqcnbv.experiments.scenes import parse_generated
from hqcnbv.experiments.splits import (
    HELD_OUT_SEEDS,
    SEED_SPLITS,
    TUNING_SCENE_HASHES,
    TUNING_SEEDS,
    check_tuning_config,
    tuning_scene_dir,
    tuning_scene_refs,
)
from hqcnbv.experiments.tuning import load_tuning_config, parse_tuning_config, run_tuning
from hqcnbv.foundation.yamlio import load_yaml_file
from hqcnbv.world.generate import generate_scene, write_scene_yaml
from hqcnbv.world.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = sorted((ROOT / "benchmarks" / "tuning").glob("*.yaml"))
PAPER = re.compile(r"(?<![A-Za-z0-9])s[1-4](?![0-9])", re.IGNORECASE)

pytest.importorskip("optuna")


def _values(obj: Any) -> list[Any]:
    if isinstance(obj, dict):
        return [x for k, v in obj.items() for x in (k, *_values(v))]
    if isinstance(obj, list):
        return [x for v in obj for x in _values(v)]
    return [obj]


# -- the split -----------------------------------------------------------------------------

def test_seed_ranges_are_disjoint_for_every_kind() -> None:
    assert set(SEED_SPLITS) == {"rooms", "maze", "clutter"}
    for tuning, held in SEED_SPLITS.values():
        assert tuning.stop <= held.start and tuning.step == held.step == 1
    assert TUNING_SEEDS == range(0, 10_000) and HELD_OUT_SEEDS.start == 1_000_000


def test_the_held_out_experiment_draws_held_out_seeds() -> None:
    from hqcnbv.experiments.experiment_table import heldout_scenes

    gen = [parse_generated(r) for r in heldout_scenes() if r.startswith("gen:")]
    assert len(gen) == 36  # 12 per kind
    assert all(seed in HELD_OUT_SEEDS for _, seed, _ in gen)


def test_tuning_scene_hashes_pin_the_files() -> None:
    for name, digest in TUNING_SCENE_HASHES.items():
        assert load_scene(tuning_scene_dir() / f"{name}.yaml").geometry_hash == digest
    refs = tuning_scene_refs(2)
    assert len(refs) == 3 + 2 * 3
    check_tuning_config({"scenes": list(refs)})


@pytest.mark.parametrize("path", CONFIGS, ids=[p.name for p in CONFIGS])
def test_repo_tuning_configs_name_no_evaluation_scene_or_seed(path: Path) -> None:
    """Read independently of the validator: no S1-S4, no map, no held-out seed anywhere."""
    data = load_yaml_file(path)
    for v in _values(data):
        if isinstance(v, str):
            assert not PAPER.search(v), f"{path.name} names {v!r}"
            assert not v.startswith("map:") and "data/maps" not in v
            if v.startswith("gen:"):
                assert parse_generated(v)[1] in TUNING_SEEDS
        elif isinstance(v, int) and not isinstance(v, bool):
            assert v not in HELD_OUT_SEEDS, f"{path.name} names the held-out seed {v}"
    check_tuning_config(data, source=str(path))
    config = load_tuning_config(path)
    assert config.scenes and config.space


def test_the_repo_has_tuning_configs() -> None:
    assert {p.name for p in CONFIGS} >= {"greedy.yaml"}


@pytest.fixture
def copies(tmp_path: Path) -> Path:
    """Copies of a paper scene and a tuning scene under neutral names, and a generated file."""
    shutil.copy(ROOT / "src" / "hqcnbv" / "world" / "scenes" / "S3.yaml", tmp_path / "a.yaml")
    shutil.copy(tuning_scene_dir() / "T2.yaml", tmp_path / "b.yaml")
    write_scene_yaml(generate_scene("maze", 4, size=(8.0, 8.0)), tmp_path / "c.yaml")
    return tmp_path


@pytest.mark.parametrize(("config", "field", "needle"), [
    ({"scenes": ["S1"]}, "scenes[0]", "paper scene S1"),
    ({"scenes": ["gen:rooms:3", "s2"]}, "scenes[1]", "paper scene S2"),
    ({"scenes": ["src/hqcnbv/world/scenes/S4.yaml"]}, "scenes[0]", "S4"),
    ({"scenes": ["a.yaml"]}, "scenes[0]", "geometry of the paper scene S3"),
    ({"scenes": ["gen:rooms:1000000"]}, "scenes[0]", "held-out seed 1000000"),
    ({"scenes": ["gen:maze:1234567:10x10"]}, "scenes[0]", "held-out seed"),
    ({"scenes": ["gen:clutter:10000"]}, "scenes[0]", "outside the tuning range"),
    ({"scenes": ["gen:cave:1"]}, "scenes[0]", "unknown kind"),
    ({"scenes": ["map:depot"]}, "scenes[0]", "real map"),
    ({"scenes": ["tests/data/maps/tb3_sandbox.yaml"]}, "scenes[0]", "real map"),
    ({"scenes": ["c.yaml"]}, "scenes[0]", "not a tuning scene"),
    ({"scenes": ["gen:rooms:1"], "seeds": [0, 1_000_003]}, "seeds[1]", "held-out seed"),
    ({"scenes": ["gen:rooms:1"], "fixed": {"note": "S3"}}, "fixed.note", "S3"),
    ({"scenes": ["gen:rooms:1"], "extra": ["gen:maze:2000000"]}, "extra[0]", "held-out"),
    ({"scenes": "gen:rooms:1"}, "scenes", "list"),
])
def test_the_validator_refuses_evaluation_scenes_and_seeds(
        config: dict[str, Any], field: str, needle: str, copies: Path) -> None:
    with pytest.raises(ConfigError) as err:
        # repository paths relative to the checkout, the copies relative to their folder
        check_tuning_config(config, source=str(copies / "cfg.yaml"), base=ROOT if any(
            "/" in str(s) for s in config.get("scenes", [])) else copies)
    assert err.value.field == field
    assert needle in err.value.message


def test_the_validator_accepts_tuning_scenes(copies: Path) -> None:
    check_tuning_config({"scenes": [str(tuning_scene_dir() / "T1.yaml"), "b.yaml",
                                    "gen:rooms:0", "gen:maze:9999:12x10"],
                         "seeds": [0, 999_999], "note": "tuned on T1-T3, not S1-S4"},
                        source=str(copies / "cfg.yaml"))


# -- the configuration ---------------------------------------------------------------------

def _config(**over: Any) -> dict[str, Any]:
    base: dict[str, Any] = {
        "study": "tiny", "planner": "greedy", "scenes": ["gen:clutter:0:8x8"], "seeds": [0],
        "max_views": 4, "objective": {"metric": "coverage", "views": 4},
        "fixed": {"n_candidates": 8, "n_headings": 8},
        "space": {"distance_weight": {"float": [0.05, 2.0], "log": True},
                  "utility": {"choice": ["difference", "exponential"]}},
        "sampler": {"seed": 3, "startup_trials": 2}}
    base.update(over)
    return base


@pytest.mark.parametrize(("over", "field"), [
    ({"planner": "nope"}, "planner"),
    ({"colour": 1}, "colour"),
    ({"space": {}}, "space"),
    ({"space": {"distance_weight": {"float": [1.0, 0.5]}}}, "space.distance_weight.float"),
    ({"space": {"distance_weight": {"float": [0.0, 1.0], "log": True}}},
     "space.distance_weight.float"),
    ({"space": {"n_candidates": {"int": [1, 8], "step": 0}}}, "space.n_candidates.step"),
    ({"space": {"x": {"float": [0, 1], "int": [0, 1]}}}, "space.x"),
    ({"space": {"x": {"choice": []}}}, "space.x.choice"),
    ({"objective": {"metric": "speed"}}, "objective.metric"),
    ({"objective": {"metric": "coverage", "views": 5}}, "objective.views"),
    ({"objective": {"metric": "views_to", "level": 1.5}}, "objective.level"),
    ({"fixed": {"n_candidates": -1}}, "fixed"),
    ({"seeds": []}, "seeds"),
    ({"loop": {"clearance": -1}}, "loop.clearance"),
])
def test_bad_configurations(over: dict[str, Any], field: str) -> None:
    with pytest.raises(ConfigError) as err:
        parse_tuning_config(_config(**over), source="cfg.yaml")
    assert err.value.field == field


# -- the study -----------------------------------------------------------------------------

def test_a_study_resumes_and_is_deterministic(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    import optuna

    config = parse_tuning_config(_config(), source=str(tmp_path / "tiny.yaml"))
    db = tmp_path / "studies" / "tune.db"
    first = run_tuning(config, db, trials=2)
    assert (first.n_trials, first.n_new, first.n_complete) == (2, 2, 2)
    study = optuna.load_study(study_name="tiny", storage=f"sqlite:///{db}")
    before = [(t.params, t.value, t.user_attrs["runs"]) for t in study.trials]
    assert set(before[0][2]) == {"clutter-0 (8x8)/0"}
    assert before[0][1] == pytest.approx(before[0][2]["clutter-0 (8x8)/0"])
    # the command line continues the study
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(
        "study: tiny\nplanner: greedy\nscenes: ['gen:clutter:0:8x8']\nseeds: [0]\n"
        "max_views: 4\nobjective: {metric: coverage, views: 4}\n"
        "fixed: {n_candidates: 8, n_headings: 8}\n"
        "space:\n  distance_weight: {float: [0.05, 2.0], log: true}\n"
        "  utility: {choice: [difference, exponential]}\n"
        "sampler: {seed: 3, startup_trials: 2}\n")
    assert main(["tune", "--config", str(cfg), "--study", str(db), "--trials", "2"]) == 0
    out = capsys.readouterr().out
    assert "4 trials (2 new, 4 complete)" in out
    study = optuna.load_study(study_name="tiny", storage=f"sqlite:///{db}")
    assert len(study.trials) == 4
    assert [(t.params, t.value, t.user_attrs["runs"]) for t in study.trials[:2]] == before
    assert study.trials[2].params != study.trials[0].params  # not a replay of the start
    # a fresh study of the same configuration makes the same first trials
    again = tmp_path / "again.db"
    run_tuning(config, again, trials=2)
    other = optuna.load_study(study_name="tiny", storage=f"sqlite:///{again}")
    assert [(t.params, t.value) for t in other.trials] == [(p, v) for p, v, _ in before]


def test_a_study_of_another_configuration_is_refused(tmp_path: Path) -> None:
    db = tmp_path / "tune.db"
    run_tuning(parse_tuning_config(_config(), source="a.yaml"), db, trials=0)
    changed = parse_tuning_config(_config(max_views=5), source="a.yaml")
    with pytest.raises(ConfigError) as err:
        run_tuning(changed, db, trials=1)
    assert err.value.field == "--study" and "another configuration" in err.value.message


def test_the_cli_refuses_a_bad_configuration_before_anything(tmp_path: Path,
                                                             capsys) -> None:  # type: ignore[no-untyped-def]
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("planner: greedy\nscenes: [S2]\nspace: {distance_weight: {float: [0, 1]}}\n")
    db = tmp_path / "tune.db"
    assert main(["tune", "--config", str(cfg), "--study", str(db), "--trials", "1"]) == 2
    err = capsys.readouterr().err
    assert "scenes[0]" in err and "paper scene S2" in err and err.count("\n") == 1
    assert not db.exists()


def test_defaults_first_starts_from_the_planners_values(tmp_path: Path) -> None:
    import optuna

    sampler = {"seed": 3, "startup_trials": 2, "defaults_first": True}
    config = parse_tuning_config(_config(sampler=sampler), source="d.yaml")
    result = run_tuning(config, tmp_path / "d.db", trials=1)
    assert result.n_trials == 1
    first = optuna.load_study(study_name="tiny", storage=f"sqlite:///{tmp_path / 'd.db'}")
    assert first.trials[0].params == {"distance_weight": 0.5, "utility": "difference"}
    assert result.reference_value == first.trials[0].value == result.best_value
    with pytest.raises(ConfigError) as err:  # a default outside the range: refused at once
        parse_tuning_config(_config(sampler=sampler, space={
            "distance_weight": {"float": [1.0, 2.0]}}), source="d.yaml")
    assert err.value.field == "space.distance_weight"
    with pytest.raises(ConfigError) as err:
        parse_tuning_config(_config(sampler=sampler, space={"nope": {"int": [1, 2]}}),
                            source="d.yaml")
    assert "no option 'nope'" in err.value.message
