"""The command line end to end: run, scenes, help, option mapping (small random runs)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest
from PIL import Image

from hqcnbv.cli.main import build_parser, main
from hqcnbv.cli.run import HQC_FLAGS, planner_options
from hqcnbv.errors import ConfigError
from hqcnbv.loop import Episode

MAPS = Path(__file__).parent / "data" / "maps"


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def test_run_writes_valid_episode_png_and_gif(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "run"
    code = main(["run", "--scene", "s2", "--planner", "random", "--seed", "3", "--max-views",
                 "4", "--coverage", "0.9", "--out", str(out), "--gif", "--fov", "1.5",
                 "--range", "7", "--option", "max_step=2.5", "--stall-views", "none"])
    assert code == 0
    ep = Episode.load(out / "episode.json")
    assert ep.planner["name"] == "random" and ep.planner["options"]["max_step"] == 2.5
    assert ep.seed == 3 and ep.max_views == 4 and len(ep.views) == 4
    assert ep.coverage_target == 0.9 and ep.settings["camera"] == {"fov": 1.5, "range": 7.0}
    assert ep.settings["stall_views"] is None
    data = json.loads((out / "episode.json").read_text())
    assert data["n_views"] == 4
    with Image.open(out / "episode.png") as im:
        assert im.format == "PNG"
    with Image.open(out / "episode.gif") as im:
        assert im.n_frames == 4
    assert sorted(p.name for p in out.iterdir()) == ["episode.gif", "episode.json",
                                                     "episode.png"]
    stdout = capsys.readouterr().out
    for row in ("views", "coverage", "path length", "efficiency", "views to 90 %",
                "views to 95 %", "terminated by", "max_views", "time"):
        assert row in stdout
    assert f"{100 * ep.final_coverage:.2f} %" in stdout


def test_run_is_deterministic_and_start_flag_is_used(tmp_path: Path) -> None:
    args = ["run", "--scene", "S1", "--planner", "random", "--max-views", "3", "--start",
            "6,6,0.5"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    a, b = (Episode.load(tmp_path / d / "episode.json") for d in "ab")
    assert (a.views[0].x, a.views[0].y, a.views[0].theta) == (6.0, 6.0, 0.5)
    assert [(v.x, v.y) for v in a.views] == [(v.x, v.y) for v in b.views]
    assert not (tmp_path / "a" / "episode.gif").exists()


def test_run_on_a_ros_map_with_map_frame_start(tmp_path: Path) -> None:
    out = tmp_path / "tb3"
    assert main(["run", "--scene", str(MAPS / "tb3_sandbox.yaml"), "--planner", "random",
                 "--max-views", "2", "--resolution", "0.25", "--start=-1,-0.5,0",
                 "--out", str(out)]) == 0
    ep = Episode.load(out / "episode.json")
    assert ep.scene["name"] == "tb3_sandbox"
    assert (ep.views[0].x, ep.views[0].y) == pytest.approx((9.0, 9.5))  # origin (-10, -10)


def test_scenes_list_and_show(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    for name in ("S1", "S2", "S3", "S4"):
        assert name in out
    assert "5576" in out  # S1's free cells
    png = tmp_path / "s3.png"
    assert main(["scenes", "--show", "s3", "--out", str(png)]) == 0
    with Image.open(png) as im:
        assert im.format == "PNG"
    assert main(["scenes", "--show", str(MAPS / "depot.yaml"), "--resolution", "0.25",
                 "--out", str(tmp_path / "depot.png")]) == 0
    assert (tmp_path / "depot.png").stat().st_size > 1000


def test_help_for_every_subcommand_and_every_option_explained(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["--help"]) == 0
    top = capsys.readouterr().out
    subs = _subparsers(build_parser())
    assert {"run", "scenes"} <= set(subs)
    for name in subs:
        assert name in top
        assert main([name, "--help"]) == 0
        assert "usage: hqcnbv " + name in capsys.readouterr().out
    for name in ("run", "scenes"):
        for action in subs[name]._actions:
            assert action.help, f"{name} {action.option_strings} has no help"
    run_help = subs["run"].format_help()
    for flag in [*HQC_FLAGS, "--scene", "--planner", "--seed", "--max-views", "--coverage",
                 "--out", "--gif", "--start", "--resolution", "--fov", "--range",
                 "--clearance", "--stall-views", "--option", "--options"]:
        assert flag in run_help


def test_version_and_no_command(capsys) -> None:  # type: ignore[no-untyped-def]
    from hqcnbv import __version__

    assert main(["--version"]) == 0
    assert __version__ in capsys.readouterr().out
    assert main([]) == 2


def _args(*argv: str) -> argparse.Namespace:
    return build_parser().parse_args(["run", "--scene", "S1", "--out", "x", *argv])


def test_hqc_flags_map_onto_planner_options_only_when_given(tmp_path: Path) -> None:
    opts = planner_options(_args("--planner", "hqc", "--ansatz", "NE", "--shots", "64",
                                 "--engine", "statevector"))
    assert opts == {"ansatz": "NE", "shots": 64, "engine": "statevector"}
    assert planner_options(_args("--planner", "hqc")) == {}
    every = planner_options(_args("--planner", "hqc", "--ansatz", "FA", "--hamiltonian", "SQX",
                                  "--engine", "aer", "--optimizer", "cobyla", "--iterations",
                                  "7", "--shots", "9", "--noise", "depolarizing"))
    assert every == {"ansatz": "FA", "hamiltonian": "SQX", "engine": "aer",
                     "optimizer": "cobyla", "iterations": 7, "shots": 9,
                     "engine_options": {"noise": "depolarizing"}}
    merged = planner_options(_args("--planner", "hqc", "--option", "engine_options={seed: 3}",
                                   "--noise", "p1=0.01"))
    assert merged == {"engine_options": {"seed": 3, "noise": "p1=0.01"}}
    with pytest.raises(ConfigError) as exc:
        planner_options(_args("--planner", "random", "--iterations", "3"))
    assert exc.value.source == "--iterations"


def test_option_values_are_yaml_and_override_the_options_file(tmp_path: Path) -> None:
    f = tmp_path / "opts.yaml"
    f.write_text("max_step: 3.0\ntries: 10\n")
    opts = planner_options(_args("--planner", "random", "--options", str(f), "--option",
                                 "tries=20", "--option", "via=[[1, 2], [3, 4]]", "--option",
                                 "flag=true", "--option", "name=abc"))
    assert opts == {"max_step": 3.0, "tries": 20, "via": [[1, 2], [3, 4]], "flag": True,
                    "name": "abc"}


def test_run_hqc_with_quantum_flags(tmp_path: Path) -> None:
    out = tmp_path / "hqc"
    code = main(["run", "--scene", "S1", "--planner", "hqc", "--ansatz", "IG", "--hamiltonian",
                 "SQX", "--engine", "aer", "--optimizer", "spsa", "--iterations", "5",
                 "--shots", "64", "--max-views", "3", "--out", str(out)])
    assert code == 0
    ep = Episode.load(out / "episode.json")
    opts = ep.planner["options"]
    assert (opts["ansatz"], opts["hamiltonian"], opts["engine"], opts["optimizer"],
            opts["iterations"], opts["shots"]) == ("IG", "SQX", "aer", "spsa", 5, 64)
    assert len(ep.views) == 3 and ep.views[-1].coverage > ep.views[0].coverage
    assert ep.views[1].diagnostics["engine"] == "aer"
    assert (out / "episode.png").stat().st_size > 1000
