"""The scene generator (hqcnbv.world.generate), its reach rules and the coverage ceiling."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hqcnbv.cli.main import main
from hqcnbv.errors import ConfigError
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.geometry import traversable_mask
from hqcnbv.sensor.camera import Camera, visible_cells
from hqcnbv.sensor.ceiling import ceiling, coverage_ceiling, reachable_from_start
from hqcnbv.world import Pose, Rect, Scene, load_scene, rasterise
from hqcnbv.world.generate import generate, generate_scene, scene_yaml, write_scene_yaml
from hqcnbv.world.generate.core import repair
from hqcnbv.world.generate.layout import Draft, Grid, mask_rects
from hqcnbv.world.generate.maze import maze_spans
from hqcnbv.world.generate.reach import reach_defects, standable_cells
from hqcnbv.world.geometry import Polygon
from hqcnbv.world.grid import cell_of

KINDS = ("rooms", "maze", "clutter")
SEEDS = st.integers(min_value=0, max_value=2**40)
# small areas keep the tests fast; whole cells at 0.25
SIZES = st.tuples(st.integers(24, 48), st.integers(24, 48)).map(
    lambda s: (s[0] * 0.25, s[1] * 0.25))


def _start_cell(scene: Scene) -> tuple[int, int]:
    return cell_of(scene.start.x, scene.start.y, scene.resolution)


def _check_connected(scene: Scene, clearance: float = 0.25) -> None:
    d = reach_defects(scene.occupancy, _start_cell(scene), scene.resolution, clearance)
    assert d.reachable[_start_cell(scene)]
    assert not d.stranded.any(), f"{int(d.stranded.sum())} standable cells not reachable"
    assert not d.untouched.any(), f"{int(d.untouched.sum())} free cells not touched"


def _check_round_trip(scene: Scene, tmp: Path) -> None:
    path = tmp / f"{scene.name}.yaml"
    write_scene_yaml(scene, path)
    back = load_scene(path)
    assert back.geometry_hash == scene.geometry_hash
    assert back.obstacles == scene.obstacles
    assert (back.name, back.description, tuple(back.start)) == (
        scene.name, scene.description, tuple(scene.start))
    assert scene_yaml(back) == scene_yaml(scene)


@pytest.mark.parametrize("kind", KINDS)
def test_generated_scenes_are_connected_and_load_back(kind: str, tmp_path: Path) -> None:
    @settings(max_examples=30, deadline=None)
    @given(seed=SEEDS, size=SIZES)
    def prop(seed: int, size: tuple[float, float]) -> None:
        scene = generate_scene(kind, seed, size=size)
        assert (scene.width, scene.height) == size
        assert scene.name == f"{kind}-{seed}"
        _check_connected(scene)
        _check_round_trip(scene, tmp_path)

    prop()


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("clearance", [0.0, 0.4])
def test_connected_at_other_clearances(kind: str, clearance: float) -> None:
    for seed in range(4):
        scene = generate_scene(kind, seed, size=(12.0, 10.0), clearance=clearance)
        _check_connected(scene, clearance)


def test_connected_at_the_default_size() -> None:
    for kind in KINDS:
        for seed in (0, 1_000_000):
            _check_connected(generate_scene(kind, seed))


@pytest.mark.parametrize("kind", KINDS)
def test_deterministic(kind: str) -> None:
    texts = [scene_yaml(generate_scene(kind, s, size=(10.0, 8.0))) for s in (5, 5, 6, 7)]
    assert texts[0] == texts[1]
    assert len(set(texts[1:])) == 3  # other seeds, other scenes
    other = scene_yaml(generate_scene(kind, 5, size=(10.0, 9.0)))
    assert other != texts[0]


def test_standable_is_the_planners_traversable_rule() -> None:
    """The world layer's copy of the standing rule equals planners.geometry's, cell for cell."""
    for kind, seed in (("clutter", 3), ("rooms", 4), ("maze", 5)):
        scene = generate_scene(kind, seed, size=(10.0, 8.0))
        known = np.where(scene.occupancy, 100, 0).astype(np.int8)
        for clearance in (0.0, 0.2, 0.25, 0.4, 0.6):
            motion = MotionModel(scene.width, scene.height, scene.resolution, clearance)
            np.testing.assert_array_equal(
                standable_cells(scene.occupancy, scene.resolution, clearance),
                traversable_mask(known, motion))


def test_reachable_axis_steps_are_valid_moves() -> None:
    """Every 4-neighbour step between reachable cells is a valid move of the motion model."""
    scene = generate_scene("clutter", 11, size=(8.0, 7.0))
    d = reach_defects(scene.occupancy, _start_cell(scene), scene.resolution, 0.25)
    known = np.where(scene.occupancy, 100, 0).astype(np.int8)
    motion = MotionModel(scene.width, scene.height, scene.resolution, 0.25)
    reach = d.reachable
    res = scene.resolution
    steps = 0
    for r, c in zip(*np.nonzero(reach[:, :-1] & reach[:, 1:]), strict=True):
        a, b = ((c + 0.5) * res, (r + 0.5) * res), ((c + 1.5) * res, (r + 0.5) * res)
        assert motion.segment_is_valid(known, a, b)
        steps += 1
    for r, c in zip(*np.nonzero(reach[:-1, :] & reach[1:, :]), strict=True):
        a, b = ((c + 0.5) * res, (r + 0.5) * res), ((c + 0.5) * res, (r + 1.5) * res)
        assert motion.segment_is_valid(known, a, b)
        steps += 1
    assert steps > 100


# -- each kind has its character ---------------------------------------------------------

@settings(max_examples=30, deadline=None)
@given(seed=SEEDS, size=SIZES)
def test_rooms_have_doors(seed: int, size: tuple[float, float]) -> None:
    g = generate("rooms", seed, size=size)
    occ = g.scene.occupancy
    doors = g.features["doors"]
    assert doors and g.features["rooms"]
    closed = occ.copy()
    for d in doors:
        r0, c0, r1, c1 = d["box"]
        assert not occ[r0:r1, c0:c1].any(), "a door is open"
        # a door is a gap in a wall: wall cells at both of its ends
        if d["along"] == "col":
            assert occ[r0:r1, c0 - 1].all() and occ[r0:r1, c1].all()
        else:
            assert occ[r0 - 1, c0:c1].all() and occ[r1, c0:c1].all()
        assert 0.75 <= d["width"] <= 2.0
        closed[r0:r1, c0:c1] = True
    # the doors matter: with every door shut, some room is cut off
    shut = reach_defects(closed, _start_cell(g.scene), g.scene.resolution, 0.25)
    assert shut.stranded.any()


def _maze_links(g: object) -> set[tuple[int, int, int, int]]:
    """The open links of a maze, read from the raster."""
    f = g.features  # type: ignore[attr-defined]
    occ = g.scene.occupancy  # type: ignore[attr-defined]
    nx, ny = f["lattice"]
    wall, pitch = f["wall_cells"], f["pitch_cells"]
    width = pitch - wall
    xs = maze_spans(occ.shape[1], nx, pitch, width)
    ys = maze_spans(occ.shape[0], ny, pitch, width)
    links = set()
    for i in range(nx):
        for j in range(ny):
            if i + 1 < nx:
                seg = occ[ys[j][0]:ys[j][1], xs[i + 1][0] - wall:xs[i + 1][0]]
                assert seg.all() or not seg.any()
                if not seg.any():
                    links.add((i, j, i + 1, j))
            if j + 1 < ny:
                seg = occ[ys[j + 1][0] - wall:ys[j + 1][0], xs[i][0]:xs[i][1]]
                assert seg.all() or not seg.any()
                if not seg.any():
                    links.add((i, j, i, j + 1))
    return links


@settings(max_examples=30, deadline=None)
@given(seed=SEEDS, size=SIZES)
def test_mazes_have_dead_ends_and_loops(seed: int, size: tuple[float, float]) -> None:
    g = generate("maze", seed, size=size)
    links = _maze_links(g)
    assert links == {tuple(lk) for lk in g.features["links"]}
    nx, ny = g.features["lattice"]
    degree = np.zeros((nx, ny), dtype=int)
    for i, j, k, m in links:
        degree[i, j] += 1
        degree[k, m] += 1
    assert (degree == 1).sum() == g.features["dead_ends"] >= 1
    assert len(links) - nx * ny + 1 == g.features["loops"] >= 1  # the lattice is connected
    assert (degree >= 1).all()


@settings(max_examples=30, deadline=None)
@given(seed=SEEDS, size=SIZES)
def test_clutter_has_rectangles_and_polygons(seed: int, size: tuple[float, float]) -> None:
    g = generate("clutter", seed, size=size)
    shapes = [type(o) for o in g.scene.obstacles]
    filled = g.repairs["filled_cells"]
    assert shapes.count(Polygon) == g.features["polygons"] >= 1
    assert shapes.count(Rect) >= g.features["rects"] >= 1
    assert shapes.count(Rect) - g.features["rects"] <= filled  # fills are rectangles


# -- repair --------------------------------------------------------------------------------

def _ring(r0: int, c0: int, r1: int, c1: int, res: float) -> list[Rect]:
    """Four wall rectangles closing the cells [r0, r1) x [c0, c1) off (one cell thick)."""
    from hqcnbv.world.generate.layout import cell_rect

    return [cell_rect(r0 - 1, c0 - 1, r0, c1 + 1, res), cell_rect(r1, c0 - 1, r1 + 1, c1 + 1, res),
            cell_rect(r0, c0 - 1, r1, c0, res), cell_rect(r0, c1, r1, c1 + 1, res)]


def test_repair_removes_the_latest_blocker_and_fills_slivers() -> None:
    grid = Grid(32, 32, 0.25, 0.25)
    ring = _ring(20, 4, 28, 12, 0.25)  # closes off 8 x 8 cells
    # a notch two cells wide (columns 20, 21) and twelve deep, narrower than the robot
    notch = [Rect(4.0, 0.0, 5.0, 3.0), Rect(5.5, 0.0, 6.0, 3.0)]
    obstacles = [*notch, *ring]
    draft = Draft(list(obstacles), (3, 3), 0.0, removable=set(range(len(obstacles))))
    out = repair(draft, grid)
    assert out is not None
    kept, counts, index = out
    assert index == [0, 1, 2, 3, 4]  # the latest piece of the ring went
    assert counts["removed"] == 1 and kept[:5] == obstacles[:5]
    occ = rasterise(tuple(kept), (32, 32), 0.25)
    assert reach_defects(occ, (3, 3), 0.25, 0.25).connected
    # the robot stands in row 12 at the notch's mouth, covers row 11, touches row 10
    assert counts["filled_cells"] == 20
    assert occ[0:10, 20:22].all() and not occ[10:12, 20:22].any()
    # walls (not removable) that close a region off: the draft is redrawn
    assert repair(Draft(list(ring), (3, 3), 0.0), grid) is None
    # a start where the robot cannot stand: redrawn
    assert repair(Draft([], (0, 0), 0.0), grid) is None


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(st.booleans(), min_size=7, max_size=7), min_size=5, max_size=5))
def test_mask_rects_cover_exactly_the_mask(rows: list[list[bool]]) -> None:
    mask = np.array(rows, dtype=bool)
    rects = mask_rects(mask, 0.25)
    np.testing.assert_array_equal(rasterise(tuple(rects), mask.shape, 0.25), mask)
    total = sum(round((r.xmax - r.xmin) * (r.ymax - r.ymin) / 0.0625) for r in rects)
    assert total == mask.sum()  # no overlaps


# -- the coverage ceiling ------------------------------------------------------------------

def _brute_ceiling(scene: Scene, clearance: float = 0.25) -> np.ndarray:
    reach = reachable_from_start(scene, MotionModel(scene.width, scene.height,
                                                    scene.resolution, clearance))
    full = Camera(fov=2.0 * math.pi, range=8.0)
    seen = np.zeros_like(reach)
    res = scene.resolution
    poses = [scene.start] + [Pose((c + 0.5) * res, (r + 0.5) * res, 0.0)
                             for r, c in zip(*np.nonzero(reach), strict=True)]
    for p in poses:
        rr, cc = visible_cells(scene.occupancy, p, full, res)
        seen[rr, cc] = True
    return seen & ~scene.occupancy


def test_ceiling_of_an_empty_hall_is_one() -> None:
    hall = Scene("hall", 12.0, 9.0, Pose(6.0, 4.5, 0.0))
    assert coverage_ceiling(hall) == 1.0
    assert coverage_ceiling(hall, Camera(range=2.0), clearance=0.6) == 1.0


def test_ceiling_of_a_closed_box() -> None:
    """The free cells inside a closed box are neither reachable nor visible."""
    res = 0.25
    ring = _ring(16, 16, 24, 28, res)
    scene = Scene("box", 12.0, 12.0, Pose(2.0, 2.0, 0.0), tuple(ring), res)
    c = ceiling(scene)
    inside = 8 * 12
    assert c.n_free == scene.n_free
    assert c.n_visible == scene.n_free - inside
    assert c.ceiling == pytest.approx((scene.n_free - inside) / scene.n_free)
    assert not c.visible[16:24, 16:28].any()


def test_ceiling_equals_the_brute_force_union() -> None:
    """Both passes together give the union over every reachable cell, cell for cell; a slit
    narrower than the robot with cells visible only from its mouth exercises the second."""
    res = 0.25
    slit = (Rect(4.0, 0.0, 4.25, 5.0), Rect(4.5, 0.0, 4.75, 5.0))  # column 17, open at the top
    cases = [Scene("slit", 6.0, 6.0, Pose(1.0, 1.0, 0.0), slit, res),
             load_scene("tests/data/maps/tb3_sandbox.yaml"),
             generate_scene("maze", 8, size=(6.0, 6.0)),
             generate_scene("clutter", 9, size=(6.0, 6.0))]
    checked = 0
    for scene in cases:
        brute = _brute_ceiling(scene)
        for stride in (None, 50):
            c = ceiling(scene, stride=stride)
            np.testing.assert_array_equal(c.visible, brute)
            checked += c.n_checked
            assert 0.0 < c.ceiling <= 1.0
    assert checked > 0
    assert ceiling(cases[1]).ceiling < 0.9  # the sandbox's arena hides some of itself


@settings(max_examples=10, deadline=None)
@given(kind=st.sampled_from(KINDS), seed=SEEDS)
def test_ceiling_of_generated_scenes_in_range(kind: str, seed: int) -> None:
    c = ceiling(generate_scene(kind, seed, size=(8.0, 7.0)))
    assert 0.0 < c.ceiling <= 1.0 and c.n_reachable > 0


# -- errors and the command line -----------------------------------------------------------

@pytest.mark.parametrize(("kwargs", "field"), [
    ({"kind": "castle"}, "kind"),
    ({"seed": -1}, "seed"),
    ({"seed": 1.5}, "seed"),
    ({"size": (2.0, 2.0)}, "size"),
    ({"size": (10.1, 10.0)}, "size[0]"),
    ({"size": (10.0, -1.0)}, "size[1]"),
    ({"size": (10.0,)}, "size"),
    ({"resolution": 0.0}, "resolution"),
    ({"clearance": -0.1}, "clearance"),
    ({"clearance": 1e6}, "clearance"),
    ({"size": (1e5, 1e5)}, "size"),
    ({"kind": "rooms", "size": (10.0, 10.0), "clearance": 3.0}, "size"),
])
def test_bad_arguments(kwargs: dict[str, object], field: str) -> None:
    args: dict[str, object] = {"kind": "maze", "seed": 1, "size": (10.0, 8.0), **kwargs}
    with pytest.raises(ConfigError) as err:
        generate(args.pop("kind"), args.pop("seed"), **args)  # type: ignore[arg-type]
    assert err.value.field == field


def test_cli_generate_writes_a_scene_that_loads(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "sub" / "m.yaml"
    code = main(["scenes", "--generate", "maze", "--seed", "3", "--size", "10,8",
                 "--out", str(out)])
    assert code == 0
    text = capsys.readouterr().out
    assert "coverage ceiling 100.00 %" in text.replace("\n", " ")
    want = generate_scene("maze", 3, size=(10.0, 8.0))
    assert load_scene(out).geometry_hash == want.geometry_hash
    assert out.read_text() == scene_yaml(want)


@pytest.mark.parametrize(("argv", "needle"), [
    (["--generate", "maze", "--out", "X.yaml"], "--seed"),
    (["--generate", "maze", "--seed", "1"], "--out"),
    (["--generate", "maze", "--seed", "1", "--out", "X.png"], ".yaml"),
    (["--generate", "maze", "--seed", "1", "--size", "3", "--out", "X.yaml"], "--size"),
    (["--generate", "maze", "--seed", "1", "--size", "1,1", "--out", "X.yaml"], "too small"),
    (["--generate", "cave", "--seed", "1", "--out", "X.yaml"], "--generate"),
    (["--seed", "1"], "needs --generate"),
])
def test_cli_generate_errors(argv: list[str], needle: str, tmp_path: Path,
                             capsys) -> None:  # type: ignore[no-untyped-def]
    argv = [str(tmp_path / a) if a.startswith("X.") else a for a in argv]
    assert main(["scenes", *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1
    assert not list(tmp_path.iterdir())


def test_generated_geometry_is_pinned() -> None:
    """The held-out experiment names scenes by (kind, seed): a change to the generator that
    moves any of these must be deliberate (rerun the stored reproduction, update the pins)."""
    pins = {"rooms": ("18dfbd94792d8575", "18889daf8479a80b"),
            "maze": ("da4d91c12fba125f", "a9f0d3e00ccb75c4"),
            "clutter": ("15b2b736b4dab1b8", "14497c6dc48f60c5")}
    for kind, want in pins.items():
        got = tuple(generate_scene(kind, s).geometry_hash for s in (0, 1_000_000))
        assert got == want, kind
