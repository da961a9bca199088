"""Hostile inputs: every limit is checked before the allocation it bounds, and every breach is
one line on stderr naming the file or option, the size asked for and the limit, with exit
code 2, no traceback and nothing written. Also: strict YAML, strict polygons, the output
format of ``scenes --out``, a compiled kernel that runs from a read-only install, and plain bad
input (a malformed scene, map, start, camera, planner option or loop setting: one line naming
the file and field)."""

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
    # checked before the progress bar starts: one line, naming the flag
    _one_line(capsys, _run(tmp_path, "--scene", "S1", "--clearance", "1e9"),
              "hqcnbv: --clearance: 1e+09 [units] is 4e+09 cells at resolution 0.25, above the "
              "limit of 1000 cells (Limits.max_clearance_cells)", out=tmp_path / "out")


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


# --------------------------------------------------------------------------- option limits


@pytest.mark.parametrize("planner,option,needle", [
    ("random", "tries=2.5", "planner random: tries: must be an integer >= 1, got 2.5"),
    ("random", "tries=1e12", "planner random: tries: must be an integer >= 1, got 1000000000000.0"),
    ("random", "tries=1000000", "planner random: tries: 1000000 is above the limit of 100000 "
                                "(Limits.max_count)"),
    ("greedy", "n_headings=1000000000000", "planner greedy: n_headings: ~1.0e+12 is above the "
                                            "limit of 100000 (Limits.max_count)"),
    ("hqc", "q_p=1000", "planner hqc: q_p: 2998 qubits, above the limit of 20 "
                        "(Limits.max_qubits)"),
    ("hqc", "q_p=1" + "0" * 80, "planner hqc: q_p: ~3.0e+80 qubits, above the limit of 20"),
    ("hqc", "layers=100000", "planner hqc: layers: 100000 is above the limit of 10000 "
                             "(Limits.max_circuit_size)"),
    ("hqc", "layers=1001", "layers: 10 qubits x 1001 layers = 10010 qubit-layers, above the "
                           "limit of 10000 (Limits.max_circuit_size)"),
    ("hqc", "shots=1000000000000", "planner hqc: shots: ~1.0e+12 is above the limit of 1000000 "
                                   "(Limits.max_shots)"),
    ("hqc", "iterations=10000000000", "planner hqc: iterations: 10000000000 is above the limit "
                                      "of 100000 (Limits.max_iterations)"),
    ("hqc", "optimizer_options={iterations: 1000000}", "iterations: 1000000 is above the limit "
                                                       "of 100000 (Limits.max_iterations)"),
    ("hqc", "engine_options={max_batch: 1000000}", "engine_options.max_batch: engine "
                                                   "'statevector': 1000000 is above the limit"),
    ("hqc", "engine=[1]", "planner hqc: engine: expected an engine name, got [1]"),
    ("random", "tries=" + "9" * 5000, "--option: tries: an integer of 5000 characters at line 1 "
                                      "(at most 100 are read)"),
    ("random", "tries=[1, 2", "--option: tries: line 1: malformed YAML"),
    ("random", "tries={a: 1, a: 2}", "--option: tries.a: duplicate key 'a'"),
])
def test_option_values_are_bounded(capsys, tmp_path: Path, planner: str, option: str,  # type: ignore[no-untyped-def]
                                   needle: str) -> None:
    line = _one_line(capsys, ["run", "--scene", "S1", "--planner", planner, "--max-views", "2",
                              "--out", str(tmp_path / "out"), "--option", option], needle,
                     out=tmp_path / "out")
    assert len(line) < 400 and not any(len(w) > 40 for w in line.split()), line


def test_count_limits_are_raised_knowingly() -> None:
    from hqcnbv.foundation.limits import check_count, show_number, use_limits
    from hqcnbv.planners.hqc import HQCOptions
    from hqcnbv.planners.random import RandomOptions

    with pytest.raises(ConfigError, match="Limits.max_count"):
        RandomOptions(tries=200_000)
    with use_limits(Limits(max_count=10**6, max_circuit_size=20_000)):
        assert RandomOptions(tries=200_000).tries == 200_000
        assert HQCOptions(layers=1500).layers == 1500
    with pytest.raises(ConfigError, match="Limits.max_circuit_size"):
        HQCOptions(layers=1500)  # the block is over
    with pytest.raises(ValueError, match="unknown count limit"):
        check_count(1, "x", limit="max_nothing")
    assert [show_number(v) for v in (12, 10**12 - 1, 10**12, -(10**20), "x" * 70)] == [
        "12", "999999999999", "~1.0e+12", "-~1.0e+20", "'" + "x" * 56 + "..."]


# --------------------------------------------------------------------------- validated up front


@pytest.mark.parametrize("extra,needle", [
    (("--planner", "hqc", "--engine", "bogus"),
     "hqcnbv: --engine: unknown engine 'bogus' (known: aer,"),
    (("--planner", "hqc", "--noise", "p1=0.1"),
     "hqcnbv: --noise: engine 'statevector': unknown option(s) noise"),
    (("--planner", "hqc", "--engine", "aer", "--noise", "garbage"),
     "hqcnbv: --noise: engine 'aer': expected key=value, got 'garbage'"),
    (("--planner", "hqc", "--optimizer", "bogus"), "unknown optimizer 'bogus'"),
    (("--planner", "random", "--max-views", "100000"),
     "--max-views: 100000 is above the limit of 10000 (Limits.max_views)"),
    (("--planner", "random", "--stall-views", "100000"), "--stall-views: 100000 is above"),
    (("--planner", "random", "--fov", "7"), "--fov: must be a finite number in (0.0, 6.28"),
])
def test_run_checks_everything_before_the_progress_bar(capsys, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                       extra: tuple[str, ...], needle: str) -> None:
    _one_line(capsys, ["run", "--scene", "S1", "--max-views", "2", "--out",
                       str(tmp_path / "out"), *extra], needle, out=tmp_path / "out")


def test_output_folder_is_checked_before_any_work(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    afile = tmp_path / "afile"
    afile.write_text("keep")
    for out, needle in (("", "hqcnbv: --out: must not be empty"),
                        (str(afile), f"{afile}: --out: exists and is not a directory"),
                        (str(afile / "x"), f"{afile}/x: --out: cannot create or write in "
                                           f"'{afile}' (not a folder)"),
                        ("/proc/hqcnbv-test/x", "--out: cannot create or write in '/proc'")):
        for argv in (["run", "--scene", "S1", "--planner", "random", "--out", out],
                     ["reproduce", "--quick", "--only", "E1", "--out", out]):
            _one_line(capsys, argv, needle)
    assert afile.read_text() == "keep" and sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
    for argv, needle in ((["bound", "--scene", "S1", "--json", ""], "--json: must not be empty"),
                         (["circuit", "--out", ""], "--out: must not be empty"),
                         (["bound", "--scene", "S1", "--json", str(afile / "b.json")],
                          "--json: cannot create or write in")):
        _one_line(capsys, argv, needle)


@pytest.mark.parametrize("extra,needle", [
    (("--clearance", "1e9"), "hqcnbv: --clearance: 1e+09 [units] is 4e+09 cells"),
    (("--range", "1e308"), "hqcnbv: --range: 1e+308 [units] is above the limit of 1e+06"),
    (("--spacing", "0.001"), "hqcnbv: --spacing: 400000000 positions at spacing 0.001 x 16 "
                             "headings = 6400000000 candidates, above the limit of 1000000 "
                             "(Limits.max_candidates)"),
    (("--headings", "1000000"), "hqcnbv: --headings: 1000000 is above the limit of 100000"),
    (("--fov", "400"), "hqcnbv: --fov: must be a finite number in (0.0, 360.0]"),
])
def test_bound_checks_before_solving(capsys, tmp_path: Path, extra: tuple[str, ...],  # type: ignore[no-untyped-def]
                                     needle: str) -> None:
    _one_line(capsys, ["bound", "--scene", "S1", "--json", str(tmp_path / "b.json"), *extra],
              needle, out=tmp_path / "b.json")


@pytest.mark.parametrize("extra,needle", [
    (("--engine", "bogus"), "hqcnbv: --engine: unknown engine 'bogus'"),
    (("--iterations", "1000000"), "hqcnbv: --iterations: 1000000 is above the limit of 100000"),
    (("--seeds", "1000000"), "hqcnbv: --seeds: 1000000 is above the 5 seeds"),
    (("--workers", "1000"), "hqcnbv: --workers: 1000 is above the limit of 64"),
])
def test_reproduce_checks_every_task_before_any_run(capsys, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                    extra: tuple[str, ...], needle: str) -> None:
    _one_line(capsys, ["reproduce", "--quick", "--only", "E1", "--out", str(tmp_path / "sw"),
                       *extra], needle, out=tmp_path / "sw")


# --------------------------------------------------------------------------- a tiny sweep


def _tiny_table() -> tuple:  # type: ignore[type-arg]
    """E1 and E2 on S1 only, every arm on the random planner: a few fast runs."""
    from dataclasses import replace

    from hqcnbv.experiments import experiment_table as table_mod

    return tuple(replace(e, scenes=e.scenes[:1])
                 for e in table_mod.stand_in_experiments("random")
                 if e.id in ("E1", "E2"))


TINY = ["--quick", "--seeds", "2", "--workers", "1", "--no-progress"]
FAULT = ["--seeds", "2", "--workers", "1", "--no-progress"]  # 10 runs of up to 40 views


@pytest.fixture
def tiny(monkeypatch: pytest.MonkeyPatch) -> None:
    from hqcnbv.experiments import tasks as tasks_mod

    monkeypatch.setattr(tasks_mod, "default_experiments", _tiny_table)


def _records(runs: Path) -> dict[str, object]:
    import json

    from hqcnbv.foundation.io import strip_timing

    return {p.name: strip_timing(json.loads(p.read_text())) for p in sorted(runs.iterdir())}


def test_malformed_records_are_named_and_rerun(capsys, tmp_path: Path, tiny) -> None:  # type: ignore[no-untyped-def]
    import json

    out = tmp_path / "sw"
    assert main(["reproduce", *TINY, "--out", str(out), "--no-report"]) == 0
    reference = _records(out / "runs")
    files = sorted((out / "runs").iterdir())
    assert len(files) >= 9
    edits = {  # valid JSON with bad content
        "episode: expected a mapping, got null": lambda d: d.update(episode=None),
        "episode.views: expected a non-empty list of views, got str 'abc'":
            lambda d: d["episode"].update(views="abc"),
        "episode.views[1].coverage: must be a finite number, got 'abc'":
            lambda d: d["episode"]["views"][1].update(coverage="abc"),
        "episode.terminated_by: expected a string, got null":
            lambda d: d["episode"].pop("terminated_by"),
        "config.seed_index: must be an integer >= 0, got 1.5":
            lambda d: d["config"].update(seed_index=1.5),
        "config: does not hash to the run id": lambda d: d["config"].update(max_views=7),
    }
    expected = []
    for path, (why, edit) in zip(files, edits.items(), strict=False):
        data = json.loads(path.read_text())
        edit(data)
        path.write_text(json.dumps(data))
        expected.append(f"{path}: {why}")
    rest = files[len(edits):]
    rest[0].write_text("")
    rest[1].write_text(rest[1].read_text()[:200])
    rest[2].unlink()
    rest[2].mkdir()
    expected += [f"{rest[0]}: empty file",
                 f"{rest[1]}: not valid JSON, truncated or garbage (",
                 f"{rest[2]}: a directory, not a record file"]
    capsys.readouterr()
    assert main(["report", str(out)]) == 0
    cap = capsys.readouterr()
    n = len(expected)
    assert f"{n} not run, {n} of them with an unreadable record" in cap.out
    warnings = cap.err.strip().splitlines()
    assert len(warnings) == n and "Traceback" not in cap.err
    for want in expected:
        assert sum(w.startswith(f"hqcnbv: warning: {want}") for w in warnings) == 1, want
    report = (out / "REPORT.md").read_text()
    assert f"## Unreadable run records\n\n{n} run record(s)" in report
    # reproduce reruns exactly these (never trusting their status) and restores them
    assert main(["reproduce", *TINY, "--out", str(out), "--no-report"]) == 0
    cap = capsys.readouterr()
    assert f"{len(files) - n} already done, {n} run (0 failed)" in cap.out
    assert f"{n} unreadable run record(s) were rerun" in cap.out
    assert _records(out / "runs") == reference


def test_check_record_in_process(tmp_path: Path) -> None:
    from hqcnbv.experiments.records import check_record, read_record

    assert read_record(tmp_path / "none.json").missing
    (tmp_path / "x.json").write_bytes(b"\xff\xfe{")
    assert read_record(tmp_path / "x.json").problem.message == "not UTF-8 text"  # type: ignore[union-attr]
    with pytest.raises(ConfigError, match="expected a mapping, got list"):
        check_record([], "x")
    with pytest.raises(ConfigError, match="expected 'hqcnbv.run/1', got None") as exc:
        check_record({}, "x")
    assert exc.value.field == "schema"
    with pytest.raises(ConfigError, match="expected the run id 'x', got 'y'"):
        check_record({"schema": "hqcnbv.run/1", "id": "y"}, "x")


# --------------------------------------------------------------------------- concurrency


def test_a_second_sweep_is_refused_or_waits(capsys, tmp_path: Path, tiny) -> None:  # type: ignore[no-untyped-def]
    import threading

    from hqcnbv.foundation.locks import folder_lock

    out = tmp_path / "sw"
    with folder_lock(out, what="the sweep folder"):  # another sweep, as far as flock knows
        line = _one_line(capsys, ["reproduce", *TINY, "--out", str(out)],
                         f"hqcnbv: {out}: the sweep folder is in use by pid {os.getpid()} on",
                         "; wait for that sweep to finish, or pass --wait-lock to wait for it")
        assert "(hqcnbv" in line  # the holder's command (its arguments depend on the runner)
        assert not (out / "runs").exists()
    held = threading.Event()

    def hold() -> None:
        with folder_lock(out):
            held.set()
            threading.Event().wait(0.5)

    t = threading.Thread(target=hold)
    t.start()
    held.wait()
    assert main(["reproduce", *TINY, "--out", str(out), "--no-report", "--wait-lock"]) == 0
    t.join()
    err = capsys.readouterr().err
    assert f"hqcnbv: reproduce: {out} is in use by pid {os.getpid()}" in err
    assert "waiting (--wait-lock)" in err and (out / "runs").is_dir()


def test_atomic_writes_never_share_a_temporary_name(tmp_path: Path) -> None:
    import re
    import threading

    from hqcnbv.foundation.io import remove_stale_temporaries, write_text_atomic

    errors: list[BaseException] = []

    def write(i: int) -> None:
        try:
            for _ in range(20):
                write_text_atomic(tmp_path / "REPORT.md", f"writer {i}\n" * 1000)
        except BaseException as exc:  # noqa: BLE001 - collected for the assertion
            errors.append(exc)

    threads = [threading.Thread(target=write, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [] and sorted(p.name for p in tmp_path.iterdir()) == ["REPORT.md"]
    text = (tmp_path / "REPORT.md").read_text()
    assert text == text.splitlines()[0] + "\n" + "\n".join(text.splitlines()[1:]) + "\n"
    assert len(set(text.splitlines())) == 1  # one writer's whole file, never a mix
    # no fixed temporary name anywhere in the package: every atomic write goes through
    # foundation.io.atomic_path (mkstemp)
    fixed = re.compile(r"""["'][^"'\n]*\.(tmp|part|partial)["']|with_suffix\(["']\.tmp""")
    hits = [f"{p}:{i}" for p in SRC.rglob("*.py") if p.name != "io.py"
            for i, line in enumerate(p.read_text().splitlines(), 1) if fixed.search(line)]
    assert hits == []
    stale = [".episode.gif.abcd1234.gif", ".episode.json.x_y9ABCD.json", ".lock",
             ".a.b.abcdefgh.png", "episode.gif"]
    for name in stale:
        (tmp_path / name).write_text("")
    removed = remove_stale_temporaries(tmp_path, ["episode.gif", "episode.json"])
    assert sorted(p.name for p in removed) == stale[:2]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [".a.b.abcdefgh.png", ".lock", "REPORT.md", "episode.gif"])


# --------------------------------------------------------------------------- signals


def _interrupt_during(monkeypatch, target: str, signum: int, *, after: int = 1) -> None:  # type: ignore[no-untyped-def]
    """Make the ``after``-th call of ``target`` (module:attr) send ``signum`` to this
    process, as ``kill`` or Ctrl-C would, then carry on."""
    import importlib

    module, attr = target.split(":")
    mod = importlib.import_module(module)
    original = getattr(mod, attr)
    calls = [0]

    def wrapped(*args, **kwargs):  # type: ignore[no-untyped-def]
        calls[0] += 1
        if calls[0] == after:
            os.kill(os.getpid(), signum)  # the handler runs before the next line
        return original(*args, **kwargs)

    monkeypatch.setattr(mod, attr, wrapped)


def _interrupted(capsys, argv: list[str], out: Path) -> None:  # type: ignore[no-untyped-def]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 130, err
    assert "Traceback" not in err and "Exception ignored" not in err
    assert err.strip().splitlines()[-1] == "hqcnbv: interrupted"
    hidden = [p.name for p in out.iterdir() if p.name.startswith(".")] if out.exists() else []
    assert hidden == []  # no temporary left behind


@pytest.mark.parametrize("target,signum,after", [
    ("hqcnbv.plotting.animation:draw_episode", "SIGTERM", 2),   # while rendering GIF frames
    ("hqcnbv.plotting.animation:draw_episode", "SIGINT", 3),
    ("hqcnbv.plotting._base:atomic_path", "SIGTERM", 1),        # while saving episode.png
])
def test_an_interrupted_run_exits_130_with_one_line(capsys, tmp_path: Path, monkeypatch,  # type: ignore[no-untyped-def]
                                                    target: str, signum: str,
                                                    after: int) -> None:
    import signal

    _interrupt_during(monkeypatch, target, getattr(signal, signum), after=after)
    out = tmp_path / "out"
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    _interrupted(capsys, _run(tmp_path, "--scene", "S1", "--max-views", "4", "--gif"), out)
    assert not (out / "episode.gif").exists()
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before


def test_an_interrupt_while_the_gif_is_written_leaves_no_temporary(  # type: ignore[no-untyped-def]
        capsys, tmp_path: Path, monkeypatch) -> None:
    from PIL import Image

    original = Image.Image.save

    def save(self, fp, *args, **kwargs):  # type: ignore[no-untyped-def]
        original(self, fp, *args, **kwargs)
        if str(fp).endswith(".gif"):  # the temporary is written in full ...
            assert Path(fp).name.startswith(".episode.gif.") and Path(fp).exists()
            raise KeyboardInterrupt  # ... and the signal lands before the rename

    monkeypatch.setattr(Image.Image, "save", save)
    out = tmp_path / "out"
    _interrupted(capsys, _run(tmp_path, "--scene", "S1", "--max-views", "3", "--gif"), out)
    assert sorted(p.name for p in out.iterdir()) == ["episode.json", "episode.png"]


def test_an_interrupt_lost_in_a_destructor_still_exits_130(capsys, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                           monkeypatch) -> None:
    import gc

    import hqcnbv.cli.run as run_cli

    class Finalizer:  # what matplotlib's and Pillow's finalizers do with a signal
        def __del__(self) -> None:
            raise KeyboardInterrupt

    original = run_cli.summary_rows

    def rows(episode):  # type: ignore[no-untyped-def]
        Finalizer()
        gc.collect()
        return original(episode)

    monkeypatch.setattr(run_cli, "summary_rows", rows)
    _interrupted(capsys, _run(tmp_path, "--scene", "S1"), tmp_path / "out")


# --------------------------------------------------------------------------- fault test

_SWEEP = """
import sys
from dataclasses import replace
from hqcnbv.experiments import experiment_table, tasks
tasks.default_experiments = lambda: tuple(
    replace(e, scenes=e.scenes[:1]) for e in experiment_table.stand_in_experiments("random")
    if e.id in ("E1", "E2"))
from hqcnbv.cli.main import main
sys.exit(main(["reproduce", *{tiny!r}, "--out", sys.argv[1], "--no-report"]))
"""


def test_a_killed_sweep_resumes_with_identical_records(capsys, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                       tiny) -> None:
    """Kill a real ``hqcnbv reproduce`` (SIGKILL or SIGTERM) at random points of its runs,
    resume it each time, and compare every record with an uninterrupted sweep's."""
    import signal
    import time

    import numpy as np

    reference = tmp_path / "reference"
    assert main(["reproduce", *FAULT, "--out", str(reference), "--no-report"]) == 0
    want = _records(reference / "runs")
    out = tmp_path / "killed"
    rng = np.random.default_rng(15)
    code = _SWEEP.format(tiny=FAULT)
    env = {**os.environ, "PYTHONPATH": str(SRC.parent)}

    def done() -> int:
        return len(list((out / "runs").glob("*.json"))) if (out / "runs").exists() else 0

    outcomes = []
    for sig in (signal.SIGKILL, signal.SIGTERM, signal.SIGKILL):
        wait_for = done() + int(rng.integers(1, 4))
        proc = subprocess.Popen([sys.executable, "-c", code, str(out)], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None and done() < wait_for:
            time.sleep(0.002)  # a random number of this session's records ...
        time.sleep(float(rng.uniform(0.0, 0.03)))  # ... then a random delay
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
        outcomes.append(proc.returncode)
        if proc.returncode == 130:
            # mid-sweep: the resume hint; after the sweep's last run (a fast sweep): one line
            assert ("interrupted; finished runs are in" in err
                    or (err == "hqcnbv: interrupted\n" and done() == len(want))), err
            assert "Traceback" not in err
        else:  # killed outright, or finished before the signal
            assert proc.returncode in (-signal.SIGKILL, 0), err
    assert sum(c != 0 for c in outcomes) >= 2, outcomes  # the kills landed mid-sweep
    (out / "runs" / ".0123456789abcdef.json.k1ll3d_x.json").write_text('{"sch')  # SIGKILL
    assert main(["reproduce", *FAULT, "--out", str(out), "--no-report"]) == 0
    assert "Traceback" not in capsys.readouterr().err
    assert _records(out / "runs") == want, outcomes
    assert [p.name for p in (out / "runs").iterdir() if p.name.startswith(".")] == []
    # two reports of one folder at once: both succeed, one whole REPORT.md remains
    procs = [subprocess.Popen([sys.executable, "-m", "hqcnbv.cli.main", "report", str(out)],
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for _ in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    assert (out / "REPORT.md").read_text().startswith("# ")
    assert [p.name for p in out.iterdir() if p.name.startswith(".") and p.name != ".lock"] == []


# --------------------------------------------------------------------------- episode records


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> dict:  # type: ignore[type-arg]
    """A 3-view episode record of S1 (as JSON)."""
    import json

    out = tmp_path_factory.mktemp("recorded") / "ep"
    assert main(["run", "--scene", "S1", "--planner", "random", "--max-views", "3",
                 "--out", str(out)]) == 0
    return json.loads((out / "episode.json").read_text())  # type: ignore[no-any-return]


def _record(tmp_path: Path, data: object, name: str = "episode.json") -> Path:
    import json

    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def _edited(recorded: dict, edit: str, value: object) -> dict:  # type: ignore[type-arg]
    """``recorded`` with the value at the dotted path ``edit`` (``views.1.x``) replaced."""
    import copy

    data = copy.deepcopy(recorded)
    *head, last = edit.split(".")
    node = data
    for key in head:
        node = node[int(key)] if isinstance(node, list) else node[key]
    node[int(last) if isinstance(node, list) else last] = value
    return data


@pytest.mark.parametrize("edit,value,needle", [
    ("views.1.x", "3.5", "views[1].x: must be a finite number"),
    ("views.1.y", None, "views[1].y: must be a finite number"),
    ("views.0.theta", [1, 2], "views[0].theta: must be a finite number"),
    ("scene", [], "scene: expected a mapping, got list"),
    ("planner", "random", "planner: expected a mapping"),
    ("settings.resolution", "0.25", "settings.resolution: must be positive"),
    ("views.1.path", {"a": 1}, "views[1].path: expected a list of (x, y) points"),
    ("views.1.path", [[1, "2"]], "views[1].path[0]: expected 2 components"),
    ("views.1.new_cells", "12", "views[1].new_cells: must be an integer"),
    ("views.1.fallback", "no", "views[1].fallback: must be true or false"),
    ("views.1.planned", [1, 2], "views[1].planned: expected 3 components"),
    ("views.2.coverage", 2.5, "views[2].coverage: must be a finite number in [0.0, 1.0]"),
    ("views", [], "views: the episode has no views"),
])
def test_view_checks_every_field_of_the_record(capsys, tmp_path: Path, recorded,  # type: ignore[no-untyped-def]
                                               edit: str, value: object, needle: str) -> None:
    path = _record(tmp_path, _edited(recorded, edit, value))
    _one_line(capsys, ["view", str(path)], f"{path}: {needle}", out=tmp_path / "episode.html")


def test_view_refuses_nan_deep_nesting_and_long_strings(capsys, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                        recorded) -> None:
    import json

    text = json.dumps(recorded).replace('"x": ', '"x": NaN, "_": ', 1)
    path = _record(tmp_path, text)
    _one_line(capsys, ["view", str(path)], str(path), "NaN is not a JSON value",
              out=tmp_path / "episode.html")
    deep = _edited(recorded, "views.1.diagnostics", {"a": "[" * 100_000 + "]" * 100_000})
    path = _record(tmp_path, json.dumps(deep).replace('"[[[', "[[[", 1).replace(']]]"', "]]]"))
    _one_line(capsys, ["view", str(path)], str(path), "levels deep (Limits.max_json_depth)",
              out=tmp_path / "episode.html")
    shallow = {"a": 1}
    for _ in range(80):
        shallow = {"a": shallow}
    path = _record(tmp_path, _edited(recorded, "views.1.diagnostics", shallow))
    _one_line(capsys, ["view", str(path)], f"{path}: views[1].diagnostics.a.a.",
              "Limits.max_json_depth", out=tmp_path / "episode.html")
    path = _record(tmp_path, _edited(recorded, "planner.name", "p" * 200_000))
    _one_line(capsys, ["view", str(path)], f"{path}: planner.name: a string of 200000",
              "Limits.max_string_chars", out=tmp_path / "episode.html")


def test_view_out_is_checked_like_run_out(capsys, tmp_path: Path, recorded) -> None:  # type: ignore[no-untyped-def]
    path = _record(tmp_path, recorded)
    before = path.read_bytes()
    _one_line(capsys, ["view", str(path), "--out", ""], "--out: must not be empty")
    _one_line(capsys, ["view", str(path), "--out", "/proc/x.html"],
              "/proc/x.html: --out: cannot create or write in '/proc'")
    for same in (str(path), str(tmp_path / "." / "episode.json")):
        _one_line(capsys, ["view", str(path), "--out", same], "--out: is the input",
                  str(path))
    assert path.read_bytes() == before  # the record is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["episode.json"]
    assert main(["view", str(path), "--out", str(tmp_path)]) == 0  # a folder: FOLDER/episode.html
    assert (tmp_path / "episode.html").is_file()


def test_fifos_are_refused_at_once(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    fifo = tmp_path / "episode.json"
    os.mkfifo(fifo)
    _one_line(capsys, ["view", str(fifo)], f"{fifo}: cannot read: is a FIFO")
    for name in ("map.mcap", "scene.yaml"):
        os.mkfifo(tmp_path / name)
        _one_line(capsys, _run(tmp_path, "--scene", str(tmp_path / name)),
                  f"{tmp_path / name}", "is a FIFO", out=tmp_path / "out")
    _one_line(capsys, ["report", "--results", str(fifo), str(tmp_path / "rep")],
              f"{fifo}", "is a FIFO", out=tmp_path / "rep")


# --------------------------------------------------------------------------- ROS 2 bags

GRID = "nav_msgs/msg/OccupancyGrid"
_BASE_TYPES = {
    "builtin_interfaces/msg/Time": "int32 sec\nuint32 nanosec",
    "std_msgs/msg/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "geometry_msgs/msg/Point": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/msg/Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w",
    "geometry_msgs/msg/Pose": "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
}


def _grid_bag(tmp_path: Path, *, data: str = "int8", width: str = "uint32",
              resolution: str = "float32", info: bool = True, values: object = None,
              meta: dict | None = None, compress: bool = False) -> str:  # type: ignore[type-arg]
    """An .mcap bag with one /map message of an OccupancyGrid whose definition is the bag's
    own: ``data``, ``width`` and ``resolution`` of the given types, or no ``info`` at all."""
    import numpy as np

    pytest.importorskip("rosbags")
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.EMPTY)
    defs = dict(_BASE_TYPES)
    defs["nav_msgs/msg/MapMetaData"] = (f"builtin_interfaces/Time map_load_time\n{resolution} "
                                        f"resolution\n{width} width\nuint32 height\n"
                                        "geometry_msgs/Pose origin")
    defs[GRID] = ("std_msgs/Header header\n" + ("nav_msgs/MapMetaData info\n" if info else "")
                  + f"{data}[] data")
    for name, text in defs.items():
        store.register(get_types_from_msg(text, name))
    t = store.types
    stamp = t["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
    header = t["std_msgs/msg/Header"](stamp=stamp, frame_id="map")
    fields = {"header": header}
    cells = np.asarray(values if values is not None else np.zeros(4), dtype=data)
    if info:
        pose = t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))
        m = {"map_load_time": stamp, "resolution": 0.5, "width": 2, "height": 2,
             "origin": pose, **(meta or {})}
        fields["info"] = t["nav_msgs/msg/MapMetaData"](**m)
    msg = t[GRID](**fields, data=cells)
    folder = tmp_path / "bag"
    writer = Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP)
    if compress:
        from rosbags.rosbag2 import CompressionFormat, CompressionMode

        writer.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
    with writer:
        conn = writer.add_connection("/map", GRID, typestore=store)
        writer.write(conn, 1_700_000_000 * 10**9, store.serialize_cdr(msg, GRID))
    return str(folder)


@pytest.mark.parametrize("kwargs,needle", [
    ({"info": False}, "info.width: the bag's nav_msgs/msg/OccupancyGrid definition has no "
                      "field 'info.width'"),
    ({"data": "int16", "values": [356, -255, 0, 0]}, "data: expected int8 cells"),
    ({"data": "float32", "values": [float("nan"), 0, 0, 0]}, "data: expected int8 cells"),
    ({"width": "float32", "meta": {"width": float("nan")}}, "info.width: expected an integer"),
    ({"resolution": "string", "meta": {"resolution": "0.5"}},
     "info.resolution: expected a number, got str"),
])
def test_bags_own_message_definition_is_checked(capsys, tmp_path: Path, kwargs: dict,  # type: ignore[no-untyped-def, type-arg]
                                                needle: str) -> None:
    bag = _grid_bag(tmp_path, **kwargs)
    _one_line(capsys, _run(tmp_path, "--scene", bag), f"{bag}: {needle}", out=tmp_path / "out")
    _one_line(capsys, ["scenes", "--show", bag, "--out", str(tmp_path / "s.png")],
              f"{bag}: {needle}", out=tmp_path / "s.png")


def test_bag_env_refuses_a_bad_definition(tmp_path: Path) -> None:
    pytest.importorskip("gymnasium")
    from hqcnbv.envs import ExplorationGymEnv

    bag = _grid_bag(tmp_path, info=False)
    with pytest.raises(MapError, match="has no field 'info.width'"):
        ExplorationGymEnv(bag)


def test_bag_time_past_the_end_reads_the_last_message(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from hqcnbv.world.rosbag import read_bag_map

    bag = _grid_bag(tmp_path)
    for t in (1e300, 1e10):
        assert read_bag_map(bag, time=t).index == 1
    _one_line(capsys, _run(tmp_path, "--scene", bag, "--time", "inf"), "--time",
              out=tmp_path / "out")


#: ``hqcnbv`` in a process whose address space may grow by 1.5 GB once the CLI and its readers
#: are imported (their mappings alone are about 1.8 GB of address space, little of it used).
_BOUNDED_MAIN = """
import resource, sys
import pyarrow.parquet
from hqcnbv.cli.main import build_parser, main
build_parser()
size = next(int(line.split()[1]) for line in open("/proc/self/status")
            if line.startswith("VmSize")) * 1024
room = size + (3 << 29)
resource.setrlimit(resource.RLIMIT_AS, (room, room))
sys.exit(main(sys.argv[1:]))
"""


def _bomb_bag(tmp_path: Path, inflated: int) -> str:
    """A bag whose one /map message is stored zstd-compressed (rosbag2's message mode) and
    inflates to ``inflated`` zero bytes: a few KB on disk."""
    pytest.importorskip("rosbags")
    import yaml as pyyaml
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    try:
        from compression import zstd  # type: ignore[import-not-found]
    except ImportError:
        from backports import zstd  # type: ignore[import-not-found, no-redef]

    frame = zstd.compress(bytes(1 << 24))
    blob = frame * (inflated >> 24)  # concatenated frames inflate to their sum
    folder = tmp_path / "bomb"
    with Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/map", GRID, typestore=get_typestore(Stores.ROS2_HUMBLE))
        writer.write(conn, 1_700_000_000 * 10**9, blob)
    meta = pyyaml.safe_load((folder / "metadata.yaml").read_text())
    meta["rosbag2_bagfile_information"].update(compression_mode="message",
                                               compression_format="zstd")
    (folder / "metadata.yaml").write_text(pyyaml.safe_dump(meta))
    return str(folder)


def test_bag_inflation_is_bounded_in_process(tmp_path: Path) -> None:
    from hqcnbv.world.rosbag import read_bag_map

    bag = _bomb_bag(tmp_path, 1 << 24)
    with pytest.raises(MapError, match="inflates to more than 1000000 bytes"):
        read_bag_map(bag, limits=Limits(max_image_pixels=1000, max_record_bytes=1_000_000))


def test_bag_inflating_to_1_5_gb_is_refused_in_bounded_memory(tmp_path: Path) -> None:
    bag = _bomb_bag(tmp_path, 1536 << 20)
    assert sum(p.stat().st_size for p in Path(bag).iterdir()) < 200_000
    code = _BOUNDED_MAIN
    proc = subprocess.run([sys.executable, "-c", code, "scenes", "--show", bag, "--out",
                           str(tmp_path / "x.png")], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"hqcnbv: {bag}: data: a compressed message or chunk inflates to more than "
        "100000000 bytes (Limits.max_record_bytes)"]
    assert not (tmp_path / "x.png").exists()


# --------------------------------------------------------------------------- report --results


def _results(tmp_path: Path, *, columns: dict | None = None, meta: bytes | None = None,  # type: ignore[type-arg]
             episodes: dict | None = None, edit_rows=None) -> Path:  # type: ignore[no-untyped-def, type-arg]
    """A small results.parquet (the rows of tests/test_parquet.py), with ``columns``
    replaced by arrow arrays, ``edit_rows`` applied to its rows, or raw ``meta``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from hqcnbv.experiments import quick_suite
    from hqcnbv.experiments.store import Stored, rows_to_table, write_parquet
    from tests.test_parquet import _rows

    rows = _rows()
    if edit_rows is not None:
        edit_rows(rows)
    table = rows_to_table(rows)
    for name, array in (columns or {}).items():
        table = table.set_column(table.column_names.index(name), name, array)
    path = tmp_path / "results.parquet"
    if meta is None:
        write_parquet(path, table, Stored(quick_suite(only=("E5",)), (), (), episodes or {}))
    else:
        pq.write_table(table.replace_schema_metadata({b"hqcnbv": meta}), path)
    assert pa is not None
    return path


def _report(capsys, path: Path, *needles: str) -> None:  # type: ignore[no-untyped-def]
    out = path.parent / "rebuilt"
    _one_line(capsys, ["report", "--results", str(path), str(out)], str(path), *needles,
              out=out)


def _meta(data: object) -> bytes:
    import base64
    import json

    text = data if isinstance(data, str) else json.dumps(data)
    return base64.b64encode(zlib.compress(text.encode()))


@pytest.mark.parametrize("case,needle", [
    ("coverage-str", "coverage: expected a column of numbers, got string"),
    ("seed-str", "seed_index: expected a column of integers, got string"),
    ("gap-str", "gap_curve: expected a column of lists of numbers, got string"),
    ("view-empty", "row 1: view: expected an integer in [1, inf], got ''"),
    ("coverage-nan", "row 0: coverage: expected a finite number in [0, 1], got ''"),
    ("status-null", "row 0: status: expected 'ok' or 'failed', got None"),
    ("members-odd", "row 0: memberships: expected 'experiment:arm' items"),
])
def test_report_results_checks_the_table(capsys, tmp_path: Path, case: str,  # type: ignore[no-untyped-def]
                                         needle: str) -> None:
    import pyarrow as pa

    n = 4
    columns = {"coverage-str": {"coverage": pa.array(["x"] * n)},
               "seed-str": {"seed_index": pa.array(["3"] * n)},
               "gap-str": {"gap_curve": pa.array(["1,2"] * n)},
               "coverage-nan": {"coverage": pa.array([None] * n, type=pa.float64())}}.get(case)

    def edit(rows: list) -> None:  # type: ignore[type-arg]
        if case == "view-empty":
            rows[1]["view"] = ""
        elif case == "status-null":
            rows[0]["status"] = ""
        elif case == "members-odd":
            rows[0]["memberships"] = "E5 :arm"

    _report(capsys, _results(tmp_path, columns=columns, edit_rows=edit), needle)


def test_report_results_bounds_metadata_and_strings(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import pyarrow as pa

    _report(capsys, _results(tmp_path, meta=_meta([1, 2])),
            "hqcnbv: malformed metadata (expected a JSON object, got list)")
    _report(capsys, _results(tmp_path, meta=_meta("[" * 50_000 + "]" * 50_000)),
            "hqcnbv: nested more than 64 levels deep (Limits.max_json_depth)")
    _report(capsys, _results(tmp_path, columns={"error": pa.array(["e" * 200_000] * 4)
                                                .dictionary_encode()}),
            "error: a string of 200000 characters", "Limits.max_string_chars")
    _report(capsys, _results(tmp_path, episodes={"r1": {"views": "x"}}),
            "hqcnbv.episodes.r1.scene: not an episode record (no 'scene')")


def test_report_results_zlib_bomb_in_bounded_memory(tmp_path: Path) -> None:
    import base64

    comp = zlib.compressobj(9)
    block = b" " * (1 << 24)
    packed = b"".join(comp.compress(block) for _ in range(7)) + comp.compress(b"{}")
    path = _results(tmp_path, meta=base64.b64encode(packed + comp.flush()))
    assert path.stat().st_size < 2_000_000
    code = _BOUNDED_MAIN
    out = tmp_path / "rebuilt"
    proc = subprocess.run([sys.executable, "-c", code, "report", "--results", str(path),
                           str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"hqcnbv: {path}: hqcnbv: inflates to more than 100000000 bytes "
        "(Limits.max_record_bytes)"]
    assert not out.exists()


def test_report_dir_and_claims_are_checked(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import json

    path = _results(tmp_path)
    afile = tmp_path / "file"
    afile.write_text("x")
    _one_line(capsys, ["report", "--results", str(path), str(afile)],
              f"{afile}: DIR: exists and is not a directory")
    _one_line(capsys, ["report", "--results", str(path), "/proc/x"],
              "/proc/x: DIR: cannot create or write in '/proc'")
    claims = tmp_path / "claims.json"
    for data, needle in (([], "expected a JSON object, got list"),
                         ({"claims": {"a": 1}}, "claims: expected a list, got dict"),
                         ({"claims": [1]}, "claims[0]: expected a mapping, got int"),
                         ({"comparisons": {"H": {"rows": [{"means": [1]}]}}},
                          "comparisons.H.rows[0].means: expected a mapping of intervals")):
        claims.write_text(json.dumps(data))
        _one_line(capsys, ["report", "--readme-table", str(tmp_path)], f"{claims}", needle)


# --------------------------------------------------------------------------- tune

TUNE = """study: tiny
planner: greedy
scenes: ['{scene}']
seeds: [0]
max_views: {max_views}
objective: {{metric: coverage, views: 2}}
fixed: {{n_candidates: 8, n_headings: 8}}
space:
  distance_weight: {{float: [0.05, 2.0], log: true}}
sampler: {{seed: 3, startup_trials: 2}}
"""


def _tune_config(tmp_path: Path, scene: str = "gen:clutter:0:8x8", max_views: int = 2) -> str:
    return _file(tmp_path, TUNE.format(scene=scene, max_views=max_views), "tune.yaml")


def _tune(config: str, study: Path | str, trials: int = 0) -> list[str]:
    return ["tune", "--config", config, "--study", str(study), "--trials", str(trials)]


def test_tune_checks_every_trial_before_the_study(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("optuna")
    db = tmp_path / "s" / "tune.db"
    cfg = _tune_config(tmp_path, scene="gen:maze:0:1200x1200")
    _one_line(capsys, _tune(cfg, db, 1), f"{cfg}: scenes[0]:", "Limits.max_generated_cells",
              out=db.parent)
    cfg = _tune_config(tmp_path, max_views=100_000)
    _one_line(capsys, _tune(cfg, db, 1), "max_views: 100000 is above the limit of 10000",
              out=db.parent)


def test_tune_storage_errors_name_the_study(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import sqlite3

    pytest.importorskip("optuna")
    cfg = _tune_config(tmp_path)
    _one_line(capsys, _tune(cfg, "/proc/x/tune.db"), "/proc/x/tune.db: --study: cannot create")
    afile = tmp_path / "afile"
    afile.write_text("x")
    _one_line(capsys, _tune(cfg, afile / "tune.db"), "--study: cannot create or write in",
              "(not a folder)")
    garbage = tmp_path / "garbage.db"
    garbage.write_bytes(b"\x00garbage" * 100)
    _one_line(capsys, _tune(cfg, garbage), f"{garbage}: --study: not an SQLite file")
    other = tmp_path / "other.db"
    with sqlite3.connect(other) as db:
        db.execute("CREATE TABLE accounts (id INTEGER)")
    before = other.read_bytes()
    _one_line(capsys, _tune(cfg, other), f"{other}: --study: an SQLite file of another "
              "program (tables accounts)")
    assert other.read_bytes() == before
    fifo = tmp_path / "fifo.db"
    os.mkfifo(fifo)
    _one_line(capsys, _tune(cfg, fifo), f"{fifo}: --study:", "exists and is not a regular file")


def test_tune_full_disk_is_one_line(capsys, tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    optuna = pytest.importorskip("optuna")
    import sqlite3

    from sqlalchemy.exc import OperationalError

    def full(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise OperationalError("INSERT", {}, sqlite3.OperationalError("database or disk is full"))

    monkeypatch.setattr(optuna, "create_study", full)
    db = tmp_path / "tune.db"
    _one_line(capsys, _tune(_tune_config(tmp_path), db),
              f"{db}: --study: cannot use the study file (database or disk is full)")


def test_tune_study_path_is_escaped_and_creation_is_safe(tmp_path: Path) -> None:
    import threading

    pytest.importorskip("optuna")
    from hqcnbv.experiments.tuning import load_tuning_config, run_tuning

    config = load_tuning_config(_tune_config(tmp_path))
    db = tmp_path / "out" / "x?mode=ro.db"
    run_tuning(config, db, trials=0)
    assert db.is_file() and not (tmp_path / "out" / "x").exists()
    errors: list[BaseException] = []

    def start() -> None:
        try:
            run_tuning(config, tmp_path / "both.db", trials=0)
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=start) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []


def test_tune_interrupt_is_one_line(tmp_path: Path) -> None:
    pytest.importorskip("optuna")
    code = """
import os, signal, sys
import hqcnbv.experiments.tuning.study as study
from hqcnbv.cli.main import main
def interrupted(*args, **kwargs):
    os.kill(os.getpid(), signal.SIGINT)
    raise AssertionError("not interrupted")
study._run_value = interrupted
sys.exit(main(sys.argv[1:]))
"""
    proc = subprocess.run([sys.executable, "-c", code,
                           *_tune(_tune_config(tmp_path), tmp_path / "tune.db", 2)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip().splitlines() == ["hqcnbv: interrupted"]


# ------------------------------------------------------------- generate, circuit, markup


def test_generate_is_bounded_and_names_the_given_flag(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "g.yaml"
    gen = ["scenes", "--generate", "maze", "--seed", "1", "--out", str(out)]
    for kind in ("rooms", "maze", "clutter"):
        _one_line(capsys, [*gen[:2], kind, *gen[3:], "--size", "1200,1200"],
                  "hqcnbv: --size: 1200 x 1200 [units] at resolution 0.25 is 23040000 cells",
                  "Limits.max_generated_cells", out=out)
    _one_line(capsys, [*gen, "--resolution", "1e-9"], "hqcnbv: --resolution: 20 x 20 [units] "
              "at resolution 1e-09", "Limits.max_cells", out=out)
    _one_line(capsys, [*gen, "--resolution", "1e-4", "--size", "2,2"],
              "hqcnbv: --size: 2 x 2 [units] at resolution 0.0001", out=out)


def test_circuit_flags_are_named(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "c.txt"
    _one_line(capsys, ["circuit", "--qp", "9", "--out", str(out)],
              "hqcnbv: --qp: 25 qubits, above the limit of 20", out=out)
    _one_line(capsys, ["circuit", "--out", str(tmp_path / "x.xyz")],
              "--out: suffix '.xyz' is not one of the formats txt, ", out=tmp_path / "x.xyz")
    _one_line(capsys, ["circuit", "--backend", "fake_torino", "--seed-transpiler",
                       str(2**64), "--out", str(out)],
              "hqcnbv: --seed-transpiler: must be an integer in [0, 4294967231]", out=out)


def test_markup_in_user_text_is_printed_as_text(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    odd = tmp_path / "out[/]:smile:[bold"
    assert main(["run", "--scene", "S1", "--planner", "random", "--max-views", "2", "--out",
                 str(odd)]) == 0
    captured = capsys.readouterr()
    assert f"wrote {odd}/episode.json" in captured.out and "Traceback" not in captured.err
    (tmp_path / "s[").mkdir()
    scene = _file(tmp_path, SCENE.replace("name: T", "name: '[/]T[bold'"), "s[/].yaml")
    assert main(["scenes", "--show", scene, "--out", str(tmp_path / "s[/].png")]) == 0
    assert f"wrote {tmp_path / 's[/].png'}" in capsys.readouterr().out
    assert main(["run", "--scene", scene, "--planner", "random", "--max-views", "2", "--out",
                 str(tmp_path / "o2")]) == 0
    assert "Traceback" not in capsys.readouterr().err
    pytest.importorskip("optuna")
    study = tmp_path / "st[/]" / "t[/].db"
    assert main(_tune(_tune_config(tmp_path), study, 0)) == 0
    assert f"in {study}: 0 trials" in capsys.readouterr().out


def test_viewer_extremes_of_long_lists_do_not_spread(tmp_path: Path) -> None:
    """The page's extremes of a 300,000-value trace, by its own function, in Node."""
    node = shutil.which("node")
    js = (SRC / "plotting" / "viewer" / "viewer-data.js").read_text()
    for name in ("viewer-data.js", "viewer-map.js", "viewer-app.js"):
        text = (SRC / "plotting" / "viewer" / name).read_text()
        assert ".apply(" not in text and "(..." not in text, name
    if node is None:
        pytest.skip("node is not installed")
    start = js.index("function extent(")
    body = js[start:js.index("\n}\n", start) + 3]
    script = tmp_path / "extent.js"
    script.write_text(body + "var v = [];\nfor (var i = 0; i < 300000; i++) v.push(i % 977 - 5);"
                      "\nconsole.log(JSON.stringify(extent(v)));\n")
    proc = subprocess.run([node, str(script)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[-5,971]"


def test_disk_full_names_the_file(capsys, tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import errno

    from hqcnbv.foundation import io as io_mod

    def full(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full)
    out = tmp_path / "out"
    assert main(_run(tmp_path, "--scene", "S1")) == 2
    err = capsys.readouterr().err  # the progress bar, then the line
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1] == (f"hqcnbv: {out / 'episode.json'}: No space left "
                                            "on device")
    assert io_mod is not None
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


# --------------------------------------------------------------------------- Gymnasium env


VECTOR = "^{}: expected 3 components, each a finite real number"


@pytest.mark.parametrize("action", ["abc", {"x": 1}, [1j, 0.0, 0.0], [0.1, "0.2", 0.3],
                                    [True, 0.0, 0.0], [[0.1, 0.2, 0.3]]])
def test_env_actions_are_config_errors_naming_the_argument(action: object) -> None:
    pytest.importorskip("gymnasium")
    import numpy as np

    from hqcnbv.envs import ExplorationGymEnv

    env = ExplorationGymEnv("S1")
    env.reset(seed=0)
    with pytest.raises(ConfigError, match=VECTOR.format("action")):
        env.step(action)
    with pytest.raises(ConfigError, match=VECTOR.format("action")):
        env.step(np.array([1 + 1j, 0, 0]))
    env.step(np.zeros(3, np.float32))  # the environment is still usable


def test_env_start_is_a_config_error_naming_the_argument() -> None:
    pytest.importorskip("gymnasium")
    from hqcnbv.envs import ExplorationGymEnv

    with pytest.raises(ConfigError, match=VECTOR.format("start") + ", got 'abc'"):
        ExplorationGymEnv("S1", start="abc")  # type: ignore[arg-type]
    env = ExplorationGymEnv("S1")
    with pytest.raises(ConfigError, match=VECTOR.format("reset: start")):
        env.reset(options={"start": "abc"})


def test_an_interrupt_during_shutdown_is_130_and_one_line(tmp_path: Path, recorded) -> None:  # type: ignore[no-untyped-def]
    """A SIGTERM landing after the command has printed its result, while the process shuts
    down (here: from an exit function), still gives the line and 130, never 143."""
    path = _record(tmp_path, recorded)
    code = """
import atexit, os, signal, sys
atexit.register(lambda: os.kill(os.getpid(), signal.SIGTERM))
from hqcnbv.cli.main import main
sys.argv = ["hqcnbv", *sys.argv[1:]]
main()
"""
    proc = subprocess.run([sys.executable, "-c", code, "view", str(path)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 130, (proc.returncode, proc.stderr)
    assert proc.stdout.startswith(f"wrote {tmp_path / 'episode.html'}")
    assert proc.stderr.strip().splitlines() == ["hqcnbv: interrupted"]


# --------------------------------------------------------------------------- round 1's last two


def test_a_start_just_outside_the_map_is_printed_in_full(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _one_line(capsys, _run(tmp_path, "--scene", str(MAPS / "depot.yaml"),
                           "--start=-1.0000001,0,0"),
              "start: start (-1.0000001, 0.0) (map frame) is outside the map",
              out=tmp_path / "out")


def test_report_on_a_task_list_with_a_bad_seed_index(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import json

    from hqcnbv.experiments import quick_suite, save_suite

    save_suite(tmp_path, quick_suite(only=("E5",)))
    (tmp_path / "runs").mkdir()
    tasks = tmp_path / "tasks.json"
    tasks.write_text(json.dumps([{"id": "t1", "config": {"seed_index": "x"},
                                  "memberships": [["E5", "HQC-NBV"]]}]))
    _one_line(capsys, ["report", str(tmp_path)],
              f"{tasks}: [0].config.seed_index: must be an integer >= 0, got 'x'")


def test_a_missing_ibm_account_is_one_line_before_any_progress(  # type: ignore[no-untyped-def]
        tmp_path, capsys, monkeypatch) -> None:
    qiskit_ibm_runtime = pytest.importorskip("qiskit_ibm_runtime")
    from hqcnbv.quantum.engines.ibm.backends import load_backend

    class NoAccount:
        def __init__(self, *args: object, **kwargs: object) -> None:
            raise qiskit_ibm_runtime.accounts.AccountNotFoundError("no saved account")

    monkeypatch.setattr(qiskit_ibm_runtime, "QiskitRuntimeService", NoAccount)
    getattr(load_backend, "cache_clear", lambda: None)()
    out = tmp_path / "hw"
    line = _one_line(capsys, ["run", "--scene", "S1", "--planner", "hqc", "--backend",
                              "ibm_torino", "--max-views", "2", "--out", str(out)],
                     "account", "save_account", out=out)
    assert "coverage" not in line  # no progress bar came first


# ---------------------------------------------------------------- plain bad input

def _fails(capsys, tmp_path: Path, argv: list[str], *needles: str) -> str:  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    return _one_line(capsys, [*argv, "--out", str(out)] if argv[0] == "run" else argv,
                     *needles, out=out)


def _random_run(*extra: str) -> list[str]:
    return ["run", "--planner", "random", "--max-views", "2", *extra]


def test_valid_scene_file_runs(tmp_path: Path) -> None:  # the fixtures below are one edit away
    assert main(_random_run("--scene", _file(tmp_path, SCENE), "--out", str(tmp_path / "o"))) == 0


def test_malformed_yaml(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _file(tmp_path, "size: [10, 10\nstart: [1, 1, 0]\n")
    line = _fails(capsys, tmp_path, _random_run("--scene", path), path, "malformed YAML")
    assert "line " in line


def test_unreadable_file(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    folder = tmp_path / "dir.yaml"
    folder.mkdir()
    _fails(capsys, tmp_path, _random_run("--scene", str(folder)), str(folder), "cannot read")
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(b"\xff\xfe\x00size")
    _fails(capsys, tmp_path, _random_run("--scene", str(binary)), str(binary), "UTF-8")


def test_unknown_key(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _file(tmp_path, SCENE + "colour: red\n")
    _fails(capsys, tmp_path, _random_run("--scene", path), f"{path}: colour: unknown key")


@pytest.mark.parametrize("size,field", [("[0, 10]", "size[0]"), ("[10, -2]", "size[1]"),
                                        ("[10, .nan]", "size[1]")])
def test_non_positive_size(capsys, tmp_path: Path, size: str, field: str) -> None:  # type: ignore[no-untyped-def]
    path = _file(tmp_path, SCENE.replace("[10, 10]", size))
    _fails(capsys, tmp_path, _random_run("--scene", path), f"{path}: {field}:")


def test_obstacle_outside_the_area(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _file(tmp_path, SCENE.replace("[1, 1, 2, 2]", "[8, 8, 12, 9]"))
    _fails(capsys, tmp_path, _random_run("--scene", path), f"{path}: obstacles[0]: outside")


def test_start_inside_an_obstacle(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _file(tmp_path, SCENE.replace("[5, 5, 0]", "[1.5, 1.5, 0]"))
    _fails(capsys, tmp_path, _random_run("--scene", path), f"{path}: start:", "inside an obstacle")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--start", "3,3,0"), "S1: start:",
           "inside an obstacle")


def test_start_outside_the_area(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--start", "30,3,0"), "S1: start:",
           "outside")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--start", "1,2"), "--start:")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--start", "1,nan,0"), "--start:")


@pytest.mark.parametrize("flag", ["--fov", "--range", "--resolution"])
@pytest.mark.parametrize("value", ["nan", "-1", "0", "inf"])
def test_nan_or_negative_camera_and_resolution(capsys, tmp_path: Path, flag: str,  # type: ignore[no-untyped-def]
                                               value: str) -> None:
    _fails(capsys, tmp_path, _random_run("--scene", "S1", f"{flag}={value}"),
           f"hqcnbv: {flag}: must")


def test_fov_above_two_pi_and_negative_clearance(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--fov", "7"), "--fov:")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--clearance=-0.5"), "--clearance:")


def test_resolution_in_a_scene_file(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = _file(tmp_path, SCENE.replace("resolution: 0.5", "resolution: -0.5"))
    _fails(capsys, tmp_path, _random_run("--scene", path), f"{path}: resolution:")


def test_unknown_scene_and_planner(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _random_run("--scene", "S9"), "scene:", "'S9'", "S1, S2, S3, S4")
    _fails(capsys, tmp_path, ["run", "--scene", "S1", "--planner", "teleport"], "planner:",
           "'teleport'", "random")


def test_malformed_pgm(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "m.pgm").write_bytes(b"P5\n4 4\n255\n\x00\x00\x00")
    yaml_text = ("image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    path = _file(tmp_path, yaml_text, "m.yaml")
    _fails(capsys, tmp_path, _random_run("--scene", path),
           f"{tmp_path / 'm.pgm'}: pixels: truncated")
    (tmp_path / "m.pgm").write_bytes(b"P2\n2 1\n255\n0 x\n")
    _fails(capsys, tmp_path, _random_run("--scene", path), f"{tmp_path / 'm.pgm'}: pixels:")
    path = _file(tmp_path, yaml_text.replace("0.5", ".nan"), "m.yaml")
    _fails(capsys, tmp_path, _random_run("--scene", path), f"{path}: resolution:")
    path = _file(tmp_path, yaml_text.replace("m.pgm", "gone.pgm"), "m.yaml")
    _fails(capsys, tmp_path, _random_run("--scene", path), f"{path}: image:", "does not exist")


def test_ros_map_start_in_unknown_space(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = str(MAPS / "tb3_sandbox.yaml")
    _fails(capsys, tmp_path, _random_run("--scene", path, "--start=-9,-9,0"), f"{path}: start:")


def test_bad_planner_options(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--option", "tries=0"), "tries:")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--option", "warp=9"), "warp:", "unknown")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--option", "novalue"), "--option:")
    bad = _file(tmp_path, "tries: [1\n", "opts.yaml")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--options", bad), f"{bad}: line")
    bad = _file(tmp_path, "- 1\n- 2\n", "opts.yaml")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--options", bad), bad, "mapping")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--ansatz", "FA"), "--ansatz:", "hqc")


def test_bad_loop_settings(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--coverage", "1.5"), "--coverage:")
    _fails(capsys, tmp_path, ["run", "--scene", "S1", "--planner", "random", "--max-views",
                              "0"], "--max-views:")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--stall-views", "0"), "--stall-views:")
    _fails(capsys, tmp_path, _random_run("--scene", "S1", "--seed=-1"), "--seed:")


def test_out_is_an_existing_file(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    target = tmp_path / "taken"
    target.write_text("keep me")
    code = main(_random_run("--scene", "S1", "--out", str(target)))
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
