"""The camera against a brute-force per-cell line-of-sight reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.sensor import Camera, observe, visible_cells
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN, Pose, load_scene, new_map
from tests.reference import brute_visible

POSES = {
    "S1": [(10.0, 10.0, 0.0), (5.3, 6.1, 2.2), (12.125, 4.125, -1.1), (1.0, 19.0, -0.785398)],
    "S3": [(3.0, 10.0, 0.0), (8.0, 9.5, 0.3), (15.2, 12.7, -2.9), (6.25, 9.5, math.pi)],
    "S4": [(10.0, 20.0, 0.0), (30.5, 14.0, 1.9)],
}


@pytest.mark.parametrize(("scene", "pose"), [(s, p) for s, ps in POSES.items() for p in ps])
def test_visible_matches_brute_force(scene: str, pose: tuple[float, float, float]) -> None:
    sc = load_scene(scene)
    cam = Camera()
    rows, cols = visible_cells(sc.occupancy, Pose(*pose), cam, sc.resolution)
    got = set(zip(rows.tolist(), cols.tolist(), strict=True))
    want = brute_visible(sc.occupancy, pose, cam.fov, cam.range, sc.resolution)
    assert got == want
    assert len(got) > 50


def test_random_poses_and_cameras_match_brute_force() -> None:
    rng = np.random.default_rng(3)
    occ = rng.random((40, 48)) < 0.12
    for _ in range(6):
        pose = (rng.uniform(0, 12), rng.uniform(0, 10), rng.uniform(-math.pi, math.pi))
        cam = Camera(fov=rng.uniform(0.3, 2 * math.pi), range=rng.uniform(1.0, 6.0))
        rows, cols = visible_cells(occ, Pose(*pose), cam, 0.25)
        got = set(zip(rows.tolist(), cols.tolist(), strict=True))
        assert got == brute_visible(occ, pose, cam.fov, cam.range, 0.25)


def test_first_occupied_cell_is_seen_and_shadow_is_not() -> None:
    occ = np.zeros((8, 20), dtype=bool)
    occ[4, 10] = True  # a single wall cell straight ahead
    pose = Pose(1.0 * 0.25 + 0.125, 4 * 0.25 + 0.125, 0.0)  # centre of cell (4, 1)
    rows, cols = visible_cells(occ, pose, Camera(fov=0.2, range=10.0), 0.25)
    seen = set(zip(rows.tolist(), cols.tolist(), strict=True))
    assert (4, 10) in seen
    assert (4, 11) not in seen and (4, 15) not in seen
    assert (4, 9) in seen


def test_corner_touching_does_not_block() -> None:
    # From a grid vertex the diagonal ray passes through cell corners only.
    occ = np.zeros((8, 8), dtype=bool)
    occ[3, 2] = True  # cell (row 3, col 2) meets the diagonal x = y only at its corner (3, 3)
    pose = Pose(0.5, 0.5, math.pi / 4)  # vertex (2, 2) in cells
    rows, cols = visible_cells(occ, pose, Camera(fov=0.5, range=5.0), 0.25)
    seen = set(zip(rows.tolist(), cols.tolist(), strict=True))
    assert (5, 5) in seen  # segment (2,2)->(5.5,5.5) only touches cell (3,2) at a corner


def test_observe_writes_ternary_values() -> None:
    sc = load_scene("S2")
    m = new_map(sc.shape)
    rows, cols = observe(sc.occupancy, m, Pose(3.0, 3.0, 0.785398), Camera(), sc.resolution)
    assert set(np.unique(m).tolist()) == {UNKNOWN, FREE, OCCUPIED}
    assert np.all(m[rows, cols] == np.where(sc.occupancy[rows, cols], OCCUPIED, FREE))
    assert np.count_nonzero(m != UNKNOWN) == rows.size


def test_range_and_fov_limits() -> None:
    occ = np.zeros((100, 100), dtype=bool)
    pose = Pose(12.5, 12.5, 0.0)
    cam = Camera(fov=math.pi / 2, range=4.0)
    rows, cols = visible_cells(occ, pose, cam, 0.25)
    x = (cols + 0.5) * 0.25 - pose.x
    y = (rows + 0.5) * 0.25 - pose.y
    assert np.all(np.hypot(x, y) <= 4.0 + 1e-9)
    assert np.all(np.abs(np.arctan2(y, x)) <= math.pi / 4 + 1e-9)
    # the full wedge of an empty grid: close to the area of a quarter disc
    assert abs(rows.size * 0.0625 - math.pi * 16 / 4) < 1.0


@pytest.mark.parametrize("kw", [{"fov": float("nan")}, {"fov": -1.0}, {"fov": 7.0},
                                {"range": 0.0}, {"range": float("nan")}, {"range": -2.0}])
def test_camera_rejects_bad_values(kw: dict[str, float]) -> None:
    with pytest.raises(ConfigError) as info:
        Camera(**kw)
    assert info.value.field == next(iter(kw))
