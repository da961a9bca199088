"""ROS map_server maps: PGM parsing, thresholds, orientation, origin, resampling, start."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.ndimage import distance_transform_edt

from hqcnbv.errors import MapError
from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN, Pose, load_scene
from hqcnbv.world.rosmap import (
    classify,
    largest_clearance_start,
    load_ros_map,
    map_to_scene,
    read_pgm,
    read_ros_map,
    resample_occupied,
    scene_to_map,
)

MAPS = Path(__file__).parent / "data" / "maps"
DEPOT = MAPS / "depot.yaml"
TB3 = MAPS / "tb3_sandbox.yaml"

# Image rows (top first) of the tiny test map; thresholds 0.65 / 0.196 as in tb3_sandbox.
TINY = [[0, 255, 205], [254, 0, 128]]
P2_TEXT = b"P2\n# a comment line\n3 2\n# another\n255\n0 255 205 # inline comment\n254 0\n128\n"


def _write_map(tmp_path: Path, data: bytes | None = None, *, name: str = "m.pgm",
               **overrides: object) -> Path:
    if data is not None:
        (tmp_path / name).write_bytes(data)
    fields: dict[str, object] = {"image": name, "resolution": 0.5, "origin": [0.0, 0.0, 0.0],
                                 "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
    fields.update(overrides)
    lines = [f"{k}: {v}" for k, v in fields.items() if v is not None]
    y = tmp_path / "m.yaml"
    y.write_text("\n".join(lines) + "\n")
    return y


def _p5(rows: list[list[int]], maxval: int = 255, comment: bool = False) -> bytes:
    h, w = len(rows), len(rows[0])
    head = b"P5\n" + (b"# made by a test\n" if comment else b"") + f"{w} {h}\n{maxval}\n".encode()
    dtype = np.uint8 if maxval < 256 else np.dtype(">u2")
    return head + np.asarray(rows, dtype=dtype).tobytes()


# ----------------------------------------------------------------------------- real maps


def test_real_maps_sizes_resolution_and_fractions() -> None:
    depot = read_ros_map(DEPOT)
    assert depot.shape == (307, 604) and depot.resolution == 0.05
    counts = {int(v): int(n) for v, n in zip(*np.unique(depot.states, return_counts=True),
                                                strict=True)}
    # 205 grey reads free with depot's free_thresh 0.25: no unknown cells at all.
    assert counts == {FREE: 8894 + 170587, OCCUPIED: 5947}
    tb3 = read_ros_map(TB3)
    assert tb3.shape == (384, 384) and tb3.origin == (-10.0, -10.0, 0.0)
    counts = {int(v): int(n) for v, n in zip(*np.unique(tb3.states, return_counts=True),
                                                strict=True)}
    assert counts == {UNKNOWN: 138683, FREE: 7903, OCCUPIED: 870}
    assert counts[UNKNOWN] / tb3.states.size == pytest.approx(0.9405, abs=1e-4)


def test_real_maps_pixels_match_pillow_flipped() -> None:
    for path in (DEPOT, TB3):
        m = read_ros_map(path)
        img = np.asarray(Image.open(m.image_path))
        assert np.array_equal(m.pixels, img[::-1])


def test_orientation_known_pixel_after_flip() -> None:
    # The first black pixel of depot.pgm (image row 0 = top) is at image (0, 157).
    s = load_scene(DEPOT, resolution=0.05)
    assert s.shape == (307, 604)
    img = np.asarray(Image.open(MAPS / "depot.pgm"))
    assert img[0, 157] == 0 and img[0, 156] != 0
    assert s.occupancy[306, 157] and not s.occupancy[306, 156]
    # tb3: image (132, 178) is black -> our row 384 - 1 - 132 = 251.
    t = load_scene(TB3, resolution=0.05)
    assert t.occupancy[251, 178]
    assert t.occupancy.mean() == pytest.approx(1 - 7903 / 384**2)


def test_scene_fields_and_origin_handling() -> None:
    s = load_scene(TB3, resolution=0.05)
    assert s.name == "tb3_sandbox" and s.source == str(TB3) and s.obstacles == ()
    assert s.width == pytest.approx(19.2) and s.height == pytest.approx(19.2)
    assert s.resolution == 0.05
    assert "map frame (-10, -10)" in s.description
    # A map-frame start is converted by subtracting the origin.
    t = load_ros_map(TB3, resolution=0.05, start=Pose(-1.0, -0.5, 0.3))
    assert t.start == pytest.approx((9.0, 9.5, 0.3))
    with pytest.raises(MapError) as exc:  # the map's centre is the middle pillar
        load_ros_map(TB3, resolution=0.05, start=Pose(0.0, 0.0, 0.0))
    assert exc.value.field == "start" and exc.value.source == str(TB3)
    with pytest.raises(MapError, match="outside") as exc:
        load_ros_map(TB3, resolution=0.05, start=Pose(10.5, 0.0, 0.0))  # scene x = 20.5 > 19.2
    assert exc.value.field == "start"


def test_map_scene_frames_round_trip_with_yaw() -> None:
    origin = (2.0, -1.0, math.pi / 2)
    p = Pose(2.0, 3.0, 0.5)
    q = map_to_scene(p, origin)
    # Rotating the map frame by +90 deg: the map's +y is the scene's +x.
    assert q == pytest.approx((4.0, 0.0, 0.5 - math.pi / 2))
    assert scene_to_map(q, origin) == pytest.approx(tuple(p))


def test_default_start_is_the_largest_clearance_free_cell() -> None:
    for path in (DEPOT, TB3):
        s = load_scene(path, resolution=0.05)
        occ = s.occupancy
        dist = distance_transform_edt(np.pad(~occ, 1))[1:-1, 1:-1]
        row, col = int(s.start.y / s.resolution), int(s.start.x / s.resolution)
        assert not occ[row, col]
        assert dist[row, col] == dist.max()
        assert s.start == load_scene(path, resolution=0.05).start  # deterministic
    assert load_scene(DEPOT, resolution=0.05).start == pytest.approx((4.625, 7.725, 0.0))
    assert load_scene(TB3, resolution=0.05).start == pytest.approx((8.025, 9.975, 0.0))


def test_largest_clearance_ties_broken_by_centre_then_row_then_col() -> None:
    occ = np.zeros((7, 7), dtype=bool)
    assert largest_clearance_start(occ, 1.0) == (3.5, 3.5, 0.0)  # unique centre
    occ = np.zeros((6, 6), dtype=bool)  # four tied cells at the centre: lowest row, col
    assert largest_clearance_start(occ, 0.5) == (1.25, 1.25, 0.0)
    occ = np.ones((3, 5), dtype=bool)
    occ[1, 1] = occ[1, 3] = False  # two free cells, equally far from the centre: lower col
    assert largest_clearance_start(occ, 1.0) == (1.5, 1.5, 0.0)
    with pytest.raises(MapError, match="no free cell"):
        largest_clearance_start(np.ones((2, 2), dtype=bool), 1.0)


@pytest.mark.parametrize("path", [DEPOT, TB3], ids=["depot", "tb3"])
def test_random_planner_explores_a_real_map(path: Path) -> None:
    scene = load_scene(path, resolution=0.25)
    ep = explore(scene, make_planner("random"), max_views=4, seed=0, stall_views=None)
    assert len(ep.views) == 4
    cov = [v.coverage for v in ep.views]
    assert 0.0 < cov[0] and all(b >= a for a, b in zip(cov, cov[1:], strict=False))
    for v in ep.views:  # every viewpoint stands in free space
        assert not scene.occupancy[int(v.y / 0.25), int(v.x / 0.25)]


# ----------------------------------------------------------------------------- PGM and values


def test_p2_with_comments_equals_p5_and_pillow(tmp_path: Path) -> None:
    (tmp_path / "a.pgm").write_bytes(P2_TEXT)
    (tmp_path / "b.pgm").write_bytes(_p5(TINY, comment=True))
    a, ma = read_pgm(tmp_path / "a.pgm")
    b, mb = read_pgm(tmp_path / "b.pgm")
    assert ma == mb == 255
    assert a.tolist() == b.tolist() == TINY
    assert np.asarray(Image.open(tmp_path / "b.pgm")).tolist() == TINY


def test_sixteen_bit_p5(tmp_path: Path) -> None:
    (tmp_path / "c.pgm").write_bytes(_p5([[0, 65535], [40000, 1]], maxval=65535))
    px, maxval = read_pgm(tmp_path / "c.pgm")
    assert maxval == 65535 and px.tolist() == [[0, 65535], [40000, 1]]


def test_trinary_thresholds_and_flip(tmp_path: Path) -> None:
    y = _write_map(tmp_path, P2_TEXT)
    m = read_ros_map(y)
    # 0 -> p=1 occupied; 255 -> free; 205 -> p=0.19608 > 0.196 unknown; 254 -> free;
    # 128 -> p=0.498 unknown. Row 0 is the image's bottom row.
    assert m.states.tolist() == [[FREE, OCCUPIED, UNKNOWN], [OCCUPIED, FREE, UNKNOWN]]
    s = load_ros_map(y)
    assert s.occupancy.tolist() == [[False, True, True], [True, False, True]]
    assert s.width == 1.5 and s.height == 1.0
    # free_thresh 0.25 makes the grey 205 free (as in depot.yaml).
    y = _write_map(tmp_path, None, free_thresh=0.25)
    assert read_ros_map(y).states.tolist() == [[FREE, OCCUPIED, UNKNOWN],
                                               [OCCUPIED, FREE, FREE]]


def test_negate_and_scale_mode(tmp_path: Path) -> None:
    y = _write_map(tmp_path, P2_TEXT, negate=1)
    # p = x / 255: 0 free, 255 occupied, 205 occupied (0.804), 254 occupied, 128 unknown.
    assert read_ros_map(y).states.tolist() == [[OCCUPIED, FREE, UNKNOWN],
                                               [FREE, OCCUPIED, OCCUPIED]]
    y = _write_map(tmp_path, None, mode="scale")
    assert read_ros_map(y).occupied.tolist() == [[False, True, True], [True, False, True]]
    assert classify(np.array([165, 167]), 255, negate=False, occupied_thresh=0.35,
                    free_thresh=0.3).tolist() == [OCCUPIED, UNKNOWN]


def test_png_image_channels_are_averaged(tmp_path: Path) -> None:
    rgb = np.zeros((1, 2, 3), dtype=np.uint8)
    rgb[0, 0] = (255, 255, 255)
    rgb[0, 1] = (0, 0, 60)  # average 20 -> p = 0.92 occupied
    Image.fromarray(rgb).save(tmp_path / "m.png")
    y = _write_map(tmp_path, None, name="m.png")
    assert read_ros_map(y).states.tolist() == [[FREE, OCCUPIED]]


# ----------------------------------------------------------------------------- resampling


def _brute_resample(occ: np.ndarray, src: float, dst: float) -> np.ndarray:
    n_r = math.ceil(occ.shape[0] * src / dst - 1e-9)
    n_c = math.ceil(occ.shape[1] * src / dst - 1e-9)
    out = np.zeros((n_r, n_c), dtype=bool)
    for r in range(n_r):
        for c in range(n_c):
            y0, y1, x0, x1 = r * dst, (r + 1) * dst, c * dst, (c + 1) * dst
            if y1 > occ.shape[0] * src + 1e-9 or x1 > occ.shape[1] * src + 1e-9:
                out[r, c] = True  # reaches beyond the image: unknown
                continue
            for i in range(occ.shape[0]):
                for j in range(occ.shape[1]):
                    overlap = (min(y1, (i + 1) * src) - max(y0, i * src) > 1e-9
                               and min(x1, (j + 1) * src) - max(x0, j * src) > 1e-9)
                    if overlap and occ[i, j]:
                        out[r, c] = True
    return out


@pytest.mark.parametrize("ratio", [2.0, 3.0, 2.5, 0.5, 5.0])
def test_resampling_is_conservative_and_matches_brute_force(ratio: float) -> None:
    rng = np.random.default_rng(int(ratio * 10))
    occ = rng.random((11, 9)) < 0.08
    got = resample_occupied(occ, 0.05, 0.05 * ratio)
    assert np.array_equal(got, _brute_resample(occ, 0.05, 0.05 * ratio))


def test_resampled_real_map() -> None:
    fine = load_scene(DEPOT, resolution=0.05)
    coarse = load_scene(DEPOT, resolution=0.25)
    # 604 x 307 px of 0.05 m: 121 x 62 cells (the last ones padded as occupied).
    assert coarse.shape == (62, 121)
    assert coarse.width == pytest.approx(30.25) and coarse.height == pytest.approx(15.5)
    # Conservative: a coarse cell is free only if all 5 x 5 pixels in it are free.
    sub = fine.occupancy[:305, :600].reshape(61, 5, 120, 5).any(axis=(1, 3))
    assert np.array_equal(coarse.occupancy[:61, :120], sub)
    assert coarse.occupancy[61].all() and coarse.occupancy[:, 120].all()
    assert coarse.n_free < fine.n_free / 25


# ----------------------------------------------------------------------------- errors


@pytest.mark.parametrize("text,field", [
    (b"P5\n3 2\n255\n\x00\x00", "pixels"),  # truncated raster
    (b"hello, not an image", "header"),  # neither PGM nor anything Pillow reads
    (b"P2\n3 x\n255\n1 2 3 4 5 6\n", "header"),  # non-numeric width
    (b"P2\n3 2\n", "header"),  # no maxval
    (b"P2\n3 2\n255\n1 2 3 4 5\n", "pixels"),  # one value short
    (b"P2\n3 2\n255\n1 2 3 4 5 256\n", "pixels"),  # value above maxval
    (b"P2\n3 2\n0\n0 0 0 0 0 0\n", "header"),  # maxval 0
])
def test_malformed_pgm(tmp_path: Path, text: bytes, field: str) -> None:
    y = _write_map(tmp_path, text)
    with pytest.raises(MapError) as exc:
        load_ros_map(y)
    assert exc.value.field == field and exc.value.source == str(tmp_path / "m.pgm")


@pytest.mark.parametrize("overrides,field", [
    ({"resolution": ".nan"}, "resolution"),
    ({"resolution": -0.05}, "resolution"),
    ({"resolution": 0}, "resolution"),
    ({"occupied_thresh": 1.5}, "occupied_thresh"),
    ({"free_thresh": 0.9}, "free_thresh"),  # above occupied_thresh
    ({"free_thresh": "low"}, "free_thresh"),
    ({"negate": 2}, "negate"),
    ({"origin": "[0, 0]"}, "origin"),
    ({"origin": "[0, .inf, 0]"}, "origin[1]"),
    ({"mode": "raw"}, "mode"),
    ({"mode": "fancy"}, "mode"),
    ({"colour": "red"}, "colour"),
    ({"occupied_thresh": None}, "occupied_thresh"),
    ({"image": "missing.pgm"}, "image"),
])
def test_bad_map_yaml_fields(tmp_path: Path, overrides: dict[str, object], field: str) -> None:
    y = _write_map(tmp_path, P2_TEXT, **overrides)
    with pytest.raises(MapError) as exc:
        load_scene(y)
    assert exc.value.field == field and exc.value.source == str(y)


def test_bad_resolution_override_and_malformed_yaml(tmp_path: Path) -> None:
    y = _write_map(tmp_path, P2_TEXT)
    for bad in (float("nan"), -0.5, 0.0, 5.0):
        with pytest.raises(MapError) as exc:
            load_ros_map(y, resolution=bad)
        assert exc.value.field == "resolution"
    y.write_text("image: m.pgm\nresolution: [0.5\n")
    with pytest.raises(MapError, match="malformed YAML") as exc:
        read_ros_map(y)
    assert exc.value.source == str(y)
    with pytest.raises(MapError, match="cannot read"):
        read_ros_map(tmp_path)  # a directory


def test_default_resolution_is_the_scene_default_for_fine_maps() -> None:
    # 0.05 m maps are resampled to the scene default of 0.25 unless asked otherwise.
    s = load_scene(DEPOT)
    assert s.resolution == 0.25 and s.shape == (62, 121)
    assert np.array_equal(s.occupancy, load_scene(DEPOT, resolution=0.25).occupancy)
