"""Hostile inputs: every limit is checked before the allocation it bounds, and every breach is
one line on stderr naming the file or option, the size asked for and the limit, with exit
code 2, no traceback and nothing written. Also: strict YAML, strict polygons, the output
format of ``scenes --out``, and a compiled kernel that runs from a read-only install."""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

from hqcnbv.cli.main import main
from hqcnbv.errors import ConfigError, MapError, SceneError
from hqcnbv.foundation.limits import Limits
from hqcnbv.foundation.yamlio import load_yaml_file, load_yaml_text
from hqcnbv.motion.model import MotionModel
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.geometry import Polygon
from hqcnbv.world.rosmap import read_pgm
from hqcnbv.world.scene import load_scene

MAPS = Path(__file__).parent / "data" / "maps"
SRC = Path(__file__).resolve().parents[1] / "src" / "hqcnbv"

SCENE = """name: T
size: [10, 10]
resolution: 0.5
start: [5, 5, 0]
obstacles:
  - rect: [1, 1, 2, 2]
"""
MAP = """image: {image}
resolution: 0.05
origin: [0, 0, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
"""


def _one_line(capsys, argv: list[str], *needles: str, out: Path | None = None) -> str:  # type: ignore[no-untyped-def]
    """Run the CLI; assert exit 2, one stderr line holding ``needles``, no traceback, and
    nothing at ``out``."""
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("hqcnbv: ")
    for needle in needles:
        assert needle in lines[0], lines[0]
    if out is not None:
        assert not out.exists()
    return lines[0]


def _run(tmp_path: Path, *extra: str) -> list[str]:
    return ["run", "--planner", "random", "--max-views", "2", "--out", str(tmp_path / "out"),
            *extra]


def _file(tmp_path: Path, text: str, name: str = "scene.yaml") -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _png_header(width: int, height: int) -> bytes:
    """A PNG whose header claims ``width x height`` gray pixels (the data is a stub): what a
    decompression bomb looks like before it is decoded."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
            + chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b""))


# --------------------------------------------------------------------------- strict YAML


def test_duplicate_keys_are_named_by_key_path(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _file(tmp_path, SCENE + "size: [20, 20]\n")
    _one_line(capsys, _run(tmp_path, "--scene", path), f"{path}: size: duplicate key 'size'",
              "lines 2 and 7", out=tmp_path / "out")
    path = _file(tmp_path, SCENE.replace("rect: [1, 1, 2, 2]",
                                         "rect: [1, 1, 2, 2]\n    rect: [3, 3, 4, 4]"))
    _one_line(capsys, _run(tmp_path, "--scene", path),
              f"{path}: obstacles[0].rect: duplicate key 'rect'", out=tmp_path / "out")
    with pytest.raises(ConfigError, match="duplicate key 'a'") as exc:
        load_yaml_text("{a: 1, a: 2}", source="--option", field="tries")
    assert exc.value.source == "--option" and exc.value.field == "tries.a"


def test_aliases_are_refused(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    laughs = "".join(f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]\n" for i in range(1, 10))
    path = _file(tmp_path, SCENE + "l0: &l0 [lol]\n" + laughs)
    _one_line(capsys, _run(tmp_path, "--scene", path), f"{path}: l1[0]: alias at line 8",
              "Limits.max_yaml_aliases", out=tmp_path / "out")
    path = _file(tmp_path, SCENE.replace("name: T", "name: &n T") + "description: *n\n")
    _one_line(capsys, _run(tmp_path, "--scene", path), f"{path}: description: alias",
              out=tmp_path / "out")


def test_raised_alias_limit_still_bounds_the_expansion() -> None:
    laughs = "l0: &l0 [lol]\n" + "".join(
        f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]\n" for i in range(1, 10))
    assert load_yaml_text("a: &a [1]\nb: *a\n", source="x",
                          limits=Limits(max_yaml_aliases=1)) == {"a": [1], "b": [1]}
    with pytest.raises(ConfigError, match="expand the document to more than 1000000 nodes"):
        load_yaml_text(laughs, source="x", limits=Limits(max_yaml_aliases=100))


def test_deep_nesting_is_refused() -> None:
    with pytest.raises(ConfigError, match="nested 65 levels deep, above the limit of 64"):
        load_yaml_text("a: " + "[" * 200 + "]" * 200, source="x")
    with pytest.raises(ConfigError, match="nested too deeply for the YAML parser"):
        load_yaml_text("[" * 3000 + "]" * 3000, source="x", limits=Limits(max_yaml_depth=10**6))


def test_exponent_numbers_are_floats() -> None:
    got = load_yaml_text("v: [1e9, 1E-3, .5, -2.5e+3, 1.5e9, 12, .inf, '1e9', 1e]", source="x")
    assert got["v"][:6] == [1e9, 1e-3, 0.5, -2500.0, 1.5e9, 12]
    assert isinstance(got["v"][0], float) and isinstance(got["v"][5], int)
    assert got["v"][6] == float("inf") and got["v"][7:] == ["1e9", "1e"]


def test_file_size_is_checked_before_reading(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    big = tmp_path / "big.yaml"
    with open(big, "wb") as fh:  # sparse: 50 MB claimed, nothing written
        fh.truncate(50_000_000)
    _one_line(capsys, _run(tmp_path, "--scene", str(big)),
              f"{big}: 50000000 bytes, above the limit of 1000000 bytes",
              "Limits.max_file_bytes", out=tmp_path / "out")
    with pytest.raises(SceneError, match=f"{len(SCENE)} bytes, above the limit of 50 bytes"):
        load_scene(_file(tmp_path, SCENE), limits=Limits(max_file_bytes=50))
    with pytest.raises(ConfigError, match="200 bytes of YAML, above the limit of 100"):
        load_yaml_text("x" * 200, source="--option", limits=Limits(max_file_bytes=100))
    assert load_yaml_file(tmp_path / "scene.yaml")["size"] == [10, 10]


# --------------------------------------------------------------------------- grid cells


@pytest.mark.parametrize("edit,needle", [
    (("[10, 10]", "[1e9, 1e9]"), "1e+09 x 1e+09 [units] at resolution 0.5 is 2e+09 x 2e+09"),
    (("resolution: 0.5", "resolution: 1e-6"), "10 x 10 [units] at resolution 1e-06"),
    (("[10, 10]", "[10000, 10000]"), "10000 x 10000 [units] at resolution 0.5 is 20000 x 20000"),
])
def test_scene_grid_cells_are_limited(capsys, tmp_path: Path, edit: tuple[str, str],  # type: ignore[no-untyped-def]
                                      needle: str) -> None:
    path = _file(tmp_path, SCENE.replace(*edit))
    line = _one_line(capsys, _run(tmp_path, "--scene", path), f"{path}: size: {needle}",
                     out=tmp_path / "out")
    assert "above the limit of 25000000 cells (Limits.max_cells)" in line


def test_resolution_flag_and_ros_map_are_limited(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _one_line(capsys, _run(tmp_path, "--scene", "S1", "--resolution", "1e-6"),
              "S1: size: 20 x 20 [units] at resolution 1e-06", out=tmp_path / "out")
    depot = str(MAPS / "depot.yaml")
    _one_line(capsys, _run(tmp_path, "--scene", depot, "--resolution", "0.001"),
              f"{depot}: resolution: the 30.2 x 15.35 m map at resolution 0.001 is 30200 x "
              "15350 = 4.6357e+08 cells", "Limits.max_cells", out=tmp_path / "out")
    _one_line(capsys, ["scenes", "--show", depot, "--resolution", "1e-300", "--out",
                       str(tmp_path / "d.png")], "= inf cells", out=tmp_path / "d.png")


def test_limits_can_be_raised_knowingly(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match=r"80 x 80 = 6400 cells, above the limit of 6399"):
        load_scene("S1", limits=Limits(max_cells=6399))
    assert load_scene("S1", limits=Limits(max_cells=6400)).shape == (80, 80)
    with pytest.raises(MapError, match="Limits.max_cells"):
        load_scene(MAPS / "depot.yaml", resolution=0.05, limits=Limits(max_cells=100_000))
    assert load_scene(MAPS / "depot.yaml", resolution=0.05).shape == (307, 604)
    with pytest.raises(ConfigError, match="must be an integer >= 1"):
        Limits(max_cells=0)
    assert Limits.from_dict(Limits(max_range=5.0).to_dict()) == Limits(max_range=5.0)


# --------------------------------------------------------------------------- images


def test_png_decompression_bomb(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "bomb.png").write_bytes(_png_header(15_000, 15_000))  # Pillow refuses it
    (tmp_path / "big.png").write_bytes(_png_header(9_000, 9_000))  # Pillow would decode it
    for image, needle in (("bomb.png", "225000000 pixels, above the limit of 64000000 pixels"),
                          ("big.png", "9000 x 9000 = 81000000 pixels, above the limit")):
        path = _file(tmp_path, MAP.format(image=image), "m.yaml")
        _one_line(capsys, _run(tmp_path, "--scene", path),
                  f"{tmp_path / image}: header: {needle}", "Limits.max_image_pixels",
                  out=tmp_path / "out")


def test_pgm_pixels_are_checked_from_the_header(tmp_path: Path) -> None:
    pgm = tmp_path / "m.pgm"
    pgm.write_bytes(b"P5\n20000 20000\n255\n\x00\x00\x00")
    with pytest.raises(MapError, match="20000 x 20000 = 400000000 pixels, above the limit"):
        read_pgm(pgm)
    pgm.write_bytes(b"P5\n# " + b"x" * 70_000 + b"\n2 2\n255\n\x00\x00\x00\x00")
    with pytest.raises(MapError, match="header longer than 65536 bytes"):
        read_pgm(pgm)
    pgm.write_bytes(b"P2\n2 1\n255\n0 0\n" + b" " * 70_000)
    with pytest.raises(MapError, match="more than 65568 bytes of ASCII pixel data"):
        read_pgm(pgm)
    pgm.write_bytes(b"P5\n3 3\n255\n" + bytes(9))
    with pytest.raises(MapError, match=r"3 x 3 = 9 pixels, above the limit of 8 pixels"):
        read_pgm(pgm, limits=Limits(max_image_pixels=8))
    assert read_pgm(pgm, limits=Limits(max_image_pixels=9))[0].shape == (3, 3)


# --------------------------------------------------------------------------- camera, motion


def test_range_and_clearance_are_bounded(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _one_line(capsys, _run(tmp_path, "--scene", "S1", "--range", "1e308"),
              "range: 1e+308 [units] is above the limit of 1e+06 (Limits.max_range)",
              out=tmp_path / "out")
    # cli/run.py builds the motion model inside explore(), after the progress bar has started
    # (a second stderr line); the error itself is the last line
    code = main(_run(tmp_path, "--scene", "S1", "--clearance", "1e9"))
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and not (tmp_path / "out").exists()
    assert ("clearance: 1e+09 [units] is 4e+09 cells at resolution 0.25, above the limit of "
            "1000 cells (Limits.max_clearance_cells)") in err.strip().splitlines()[-1]


def test_camera_and_motion_limits_in_process() -> None:
    with pytest.raises(ConfigError) as exc:
        Camera(range=2e6)
    assert exc.value.field == "range" and "Limits.max_range" in exc.value.message
    assert Camera(range=2e6, limits=Limits(max_range=1e7)).to_dict() == {
        "fov": Camera().fov, "range": 2e6}
    with pytest.raises(ConfigError) as exc:
        MotionModel(20.0, 20.0, 0.25, 1e9)
    assert exc.value.field == "clearance" and "4e+09 cells" in exc.value.message
    assert MotionModel(20.0, 20.0, 0.25, 300.0, limits=Limits(max_clearance_cells=1200)).radius
    for bad in ({"width": 0.0}, {"resolution": float("nan")}, {"min_move": -1.0}):
        kw = {"width": 20.0, "height": 20.0, "resolution": 0.25, **bad}
        with pytest.raises(ConfigError) as exc:
            MotionModel(**kw)  # type: ignore[arg-type]
        assert exc.value.field == next(iter(bad))


# --------------------------------------------------------------------------- polygons


@pytest.mark.parametrize("points,needle", [
    ("[[1, 1], [3, 3], [3, 1], [1, 3]]",
     "not simple: edge 0 (1, 1)-(3, 3) meets edge 2 (3, 1)-(1, 3)"),
    ("[[1, 1], [2, 2], [3, 3]]", "has zero area"),
    ("[[1, 1], [4, 1], [4, 4], [1, 4], [1, 1]]", "the last point repeats the first (1, 1)"),
    ("[[1, 1], [4, 1], [4, 3], [6, 3], [4, 3], [4, 4], [1, 4]]", "not simple: edge 1"),
])
def test_polygons_must_be_simple_with_area(capsys, tmp_path: Path, points: str,  # type: ignore[no-untyped-def]
                                           needle: str) -> None:
    path = _file(tmp_path, SCENE.replace("rect: [1, 1, 2, 2]", f"polygon: {points}"))
    _one_line(capsys, _run(tmp_path, "--scene", path), f"{path}: obstacles[0].polygon: {needle}",
              out=tmp_path / "out")


def test_a_simple_polygon_scene_runs(tmp_path: Path) -> None:  # the cases above are one edit away
    path = _file(tmp_path, SCENE.replace("rect: [1, 1, 2, 2]",
                                         "polygon: [[1, 1], [4, 1], [4, 3], [1, 4]]"))
    assert main(_run(tmp_path, "--scene", path)) == 0
    with pytest.raises(SceneError, match="not simple"):
        Polygon(((0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0)))


# --------------------------------------------------------------------------- scenes --out


def test_scenes_out_format_is_checked_first(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "x.xyz"
    _one_line(capsys, ["scenes", "--show", "S1", "--out", str(out)],
              f"{out}: --out: suffix '.xyz' is not an image format", "png", out=out)
    blocked = tmp_path / "file"
    blocked.write_text("")
    _one_line(capsys, ["scenes", "--show", "S1", "--out", str(blocked / "x.png")],
              "--out: cannot create or write in", out=blocked / "x.png")
    assert main(["scenes", "--show", "S1", "--out", str(tmp_path / "x.svg")]) == 0
    assert (tmp_path / "x.svg").read_text().lstrip().startswith("<?xml")


# --------------------------------------------------------------------------- read-only install


def _read_only_python(tmp_path: Path, code: str, *, cache: Path | None) -> str:
    """Run ``code`` against a read-only copy of the package, with a read-only home (and
    ``XDG_CACHE_HOME`` = ``cache`` or the read-only home). Root ignores file modes, so as root
    the child drops every capability (``setpriv``) and stays uid 0, which the read-only modes
    then bind; the interpreter itself stays readable."""
    pkg = tmp_path / "site"
    shutil.copytree(SRC, pkg / "hqcnbv", ignore=shutil.ignore_patterns("__pycache__"))
    home = tmp_path / "home"
    home.mkdir()
    for path in (pkg, home):
        for sub in [path, *path.rglob("*")]:
            sub.chmod(sub.stat().st_mode & ~0o222)
    before = sorted(p.name for p in pkg.rglob("*"))
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env.update(HOME=str(home), XDG_CACHE_HOME=str(cache or home), MPLCONFIGDIR=str(home),
               PYTHONPATH=str(pkg), PYTHONDONTWRITEBYTECODE="")
    argv = [sys.executable, "-c", code]
    if os.geteuid() == 0:
        if shutil.which("setpriv") is None:
            pytest.skip("running as root without setpriv: cannot make files read-only")
        argv = ["setpriv", "--bounding-set=-all", "--inh-caps=-all", *argv]
    try:
        done = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=300,
                              check=False)
    finally:
        for sub in [tmp_path, *tmp_path.rglob("*")]:
            sub.chmod(sub.stat().st_mode | 0o200)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in pkg.rglob("*")) == before  # nothing written in the package
    return done.stdout


def test_kernel_runs_from_a_read_only_install_without_cache(tmp_path: Path) -> None:
    out = _read_only_python(tmp_path, (
        "import numpy as np, hqcnbv\n"
        "from hqcnbv.quantum.engines import _kernel\n"
        "from hqcnbv.quantum.ansatz import build_ansatz\n"
        "from hqcnbv.quantum.engines.statevector import simulate\n"
        "a = build_ansatz(layers=1)\n"
        "t = np.linspace(0.0, 1.0, a.n_params)[None, :]\n"
        "same = np.allclose(simulate(a, t, kernel='numba'), simulate(a, t, kernel='numpy'))\n"
        "print(hqcnbv.__file__, _kernel.CACHE_DIR, same)\n"), cache=None)
    file, cache_dir, same = out.split()
    assert file == str(tmp_path / "site" / "hqcnbv" / "__init__.py")
    assert cache_dir == "None" and same == "True"


def test_kernel_caches_in_the_user_cache_directory(tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    cache.mkdir()
    out = _read_only_python(tmp_path, (
        "from hqcnbv.quantum.engines import _kernel\n"
        "print(_kernel.CACHE_DIR, _kernel.states.stats.cache_path)\n"), cache=cache)
    cache_dir, path = out.split()
    assert cache_dir == str(cache / "hqcnbv" / "numba")
    assert path.startswith(cache_dir + os.sep)
