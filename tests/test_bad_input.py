"""Bad input: one line on stderr naming the file and field, exit code 2, no traceback, and
nothing written in --out."""

from __future__ import annotations

from pathlib import Path

import pytest

from hqcnbv.cli.main import main
from tests.test_hostile_inputs import _one_line

MAPS = Path(__file__).parent / "data" / "maps"

SCENE_OK = """name: T
size: [10, 10]
resolution: 0.5
start: [5, 5, 0]
obstacles:
  - rect: [1, 1, 2, 2]
"""


def _fails(capsys, tmp_path: Path, argv: list[str], *needles: str) -> str:  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    return _one_line(capsys, [*argv, "--out", str(out)] if argv[0] == "run" else argv,
                     *needles, out=out)


def _run(*extra: str) -> list[str]:
    return ["run", "--planner", "random", "--max-views", "2", *extra]


def _scene(tmp_path: Path, text: str, name: str = "scene.yaml") -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_valid_scene_file_runs(tmp_path: Path) -> None:  # the fixtures below are one edit away
    assert main(_run("--scene", _scene(tmp_path, SCENE_OK), "--out", str(tmp_path / "o"))) == 0


def test_malformed_yaml(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _scene(tmp_path, "size: [10, 10\nstart: [1, 1, 0]\n")
    line = _fails(capsys, tmp_path, _run("--scene", path), path, "malformed YAML")
    assert "line " in line


def test_unreadable_file(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    folder = tmp_path / "dir.yaml"
    folder.mkdir()
    _fails(capsys, tmp_path, _run("--scene", str(folder)), str(folder), "cannot read")
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(b"\xff\xfe\x00size")
    _fails(capsys, tmp_path, _run("--scene", str(binary)), str(binary), "UTF-8")


def test_unknown_key(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _scene(tmp_path, SCENE_OK + "colour: red\n")
    _fails(capsys, tmp_path, _run("--scene", path), f"{path}: colour: unknown key")


@pytest.mark.parametrize("size,field", [("[0, 10]", "size[0]"), ("[10, -2]", "size[1]"),
                                        ("[10, .nan]", "size[1]")])
def test_non_positive_size(capsys, tmp_path: Path, size: str, field: str) -> None:  # type: ignore[no-untyped-def]
    path = _scene(tmp_path, SCENE_OK.replace("[10, 10]", size))
    _fails(capsys, tmp_path, _run("--scene", path), f"{path}: {field}:")


def test_obstacle_outside_the_area(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _scene(tmp_path, SCENE_OK.replace("[1, 1, 2, 2]", "[8, 8, 12, 9]"))
    _fails(capsys, tmp_path, _run("--scene", path), f"{path}: obstacles[0]: outside")


def test_start_inside_an_obstacle(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _scene(tmp_path, SCENE_OK.replace("[5, 5, 0]", "[1.5, 1.5, 0]"))
    _fails(capsys, tmp_path, _run("--scene", path), f"{path}: start:", "inside an obstacle")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--start", "3,3,0"), "S1: start:",
           "inside an obstacle")


def test_start_outside_the_area(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _run("--scene", "S1", "--start", "30,3,0"), "S1: start:",
           "outside")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--start", "1,2"), "--start:")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--start", "1,nan,0"), "--start:")


@pytest.mark.parametrize("flag", ["--fov", "--range", "--resolution"])
@pytest.mark.parametrize("value", ["nan", "-1", "0", "inf"])
def test_nan_or_negative_camera_and_resolution(capsys, tmp_path: Path, flag: str,  # type: ignore[no-untyped-def]
                                               value: str) -> None:
    _fails(capsys, tmp_path, _run("--scene", "S1", f"{flag}={value}"), f"hqcnbv: {flag}: must")


def test_fov_above_two_pi_and_negative_clearance(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _run("--scene", "S1", "--fov", "7"), "--fov:")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--clearance=-0.5"), "--clearance:")


def test_resolution_in_a_scene_file(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _scene(tmp_path, SCENE_OK.replace("resolution: 0.5", "resolution: -0.5"))
    _fails(capsys, tmp_path, _run("--scene", path), f"{path}: resolution:")


def test_unknown_scene_and_planner(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _run("--scene", "S9"), "scene:", "'S9'", "S1, S2, S3, S4")
    _fails(capsys, tmp_path, ["run", "--scene", "S1", "--planner", "teleport"], "planner:",
           "'teleport'", "random")


def test_malformed_pgm(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "m.pgm").write_bytes(b"P5\n4 4\n255\n\x00\x00\x00")
    yaml_text = ("image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    path = _scene(tmp_path, yaml_text, "m.yaml")
    _fails(capsys, tmp_path, _run("--scene", path), f"{tmp_path / 'm.pgm'}: pixels: truncated")
    (tmp_path / "m.pgm").write_bytes(b"P2\n2 1\n255\n0 x\n")
    _fails(capsys, tmp_path, _run("--scene", path), f"{tmp_path / 'm.pgm'}: pixels:")
    path = _scene(tmp_path, yaml_text.replace("0.5", ".nan"), "m.yaml")
    _fails(capsys, tmp_path, _run("--scene", path), f"{path}: resolution:")
    path = _scene(tmp_path, yaml_text.replace("m.pgm", "gone.pgm"), "m.yaml")
    _fails(capsys, tmp_path, _run("--scene", path), f"{path}: image:", "does not exist")


def test_ros_map_start_in_unknown_space(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = str(MAPS / "tb3_sandbox.yaml")
    _fails(capsys, tmp_path, _run("--scene", path, "--start=-9,-9,0"), f"{path}: start:")


def test_bad_planner_options(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _run("--scene", "S1", "--option", "tries=0"), "tries:")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--option", "warp=9"), "warp:", "unknown")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--option", "novalue"), "--option:")
    bad = _scene(tmp_path, "tries: [1\n", "opts.yaml")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--options", bad), f"{bad}: line")
    bad = _scene(tmp_path, "- 1\n- 2\n", "opts.yaml")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--options", bad), bad, "mapping")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--ansatz", "FA"), "--ansatz:", "hqc")


def test_bad_loop_settings(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _run("--scene", "S1", "--coverage", "1.5"), "--coverage:")
    _fails(capsys, tmp_path, ["run", "--scene", "S1", "--planner", "random", "--max-views",
                              "0"], "--max-views:")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--stall-views", "0"), "--stall-views:")
    _fails(capsys, tmp_path, _run("--scene", "S1", "--seed=-1"), "--seed:")


def test_out_is_an_existing_file(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    target = tmp_path / "taken"
    target.write_text("keep me")
    code = main(_run("--scene", "S1", "--out", str(target)))
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and f"{target}: --out:" in err
    assert target.read_text() == "keep me"


def test_scenes_bad_input(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, ["scenes", "--show", "S7", "--out", str(tmp_path / "x.png")],
           "scene:", "'S7'")
    _fails(capsys, tmp_path, ["scenes", "--out", str(tmp_path / "x.png")], "--out:")
    _fails(capsys, tmp_path, ["scenes", "--show", "S1"], "--out:")
    assert not (tmp_path / "x.png").exists()


def test_argparse_errors_exit_2_without_traceback(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    for argv in (["run", "--scene", "S1", "--max-views", "ten", "--out", str(tmp_path / "o")],
                 ["run", "--out", str(tmp_path / "o")], ["nonsense"],
                 ["run", "--scene", "S1", "--ansatz", "XX", "--out", str(tmp_path / "o")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "error:" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
