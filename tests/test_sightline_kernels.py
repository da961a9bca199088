"""The compiled candidate kernel of the sensor (:func:`hqcnbv.sensor.sightline.view_candidates`,
behind :func:`hqcnbv.sensor.camera.visible_cells`) against the NumPy candidates and the NumPy
visibility reference, cell for cell, with headings placed on wedge edges."""

from __future__ import annotations

import math

import numpy as np

from hqcnbv.planners.gain import even_headings, wedge_sums
from hqcnbv.sensor import Camera, visible_cells
from hqcnbv.sensor.camera import _visible_numpy, candidate_cells
from hqcnbv.sensor.sightline import view_candidates
from hqcnbv.world import Pose

FOVS = (2 * math.pi, 2 * math.pi - 1e-13, 2 * math.pi / 3, 1.0, 0.05, 1e-3, math.pi)


def _edge_heading(rng: np.random.Generator, shape: tuple[int, int], x: float, y: float,
                  cam: Camera, res: float) -> float:
    """A heading that puts some candidate centre's bearing on a wedge edge (in the camera's
    own arithmetic, up to rounding), or within a few 1e-13 [rad] of it, inside and outside the
    1e-12 [rad] margin of the wedge rule."""
    rr, cc = candidate_cells(shape, Pose(x, y, 0.0), Camera(fov=2 * math.pi, range=cam.range),
                             res)
    if rr.size == 0:
        return float(rng.uniform(-4.0, 4.0))
    k = int(rng.integers(0, rr.size))
    b = math.atan2((rr[k] + 0.5) * res - y, (cc[k] + 0.5) * res - x)
    shift = float(rng.choice([0, 1, 2])) * 2 * math.pi * float(rng.choice([-1, 1]))
    jitter = float(rng.choice([0.0, 5e-13, -5e-13, 2e-12]))  # inside / outside the margin
    return b + (cam.fov / 2.0 if rng.random() < 0.5 else -cam.fov / 2.0) + shift + jitter


def _numpy_candidates(shape: tuple[int, int], pose: Pose, cam: Camera, res: float,
                      among: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    rows, cols = candidate_cells(shape, pose, cam, res)
    if among is not None:
        keep = among[rows, cols]
        rows, cols = rows[keep], cols[keep]
    return rows, cols


def test_view_candidates_equal_candidate_cells() -> None:
    rng = np.random.default_rng(3)
    n_cells = n_edge = 0
    for trial in range(400):
        res = float(rng.choice([0.25, 0.1, 0.5, 0.3]))
        shape = (int(rng.integers(5, 45)), int(rng.integers(5, 45)))
        fov = FOVS[trial % len(FOVS)]
        cam = Camera(fov=fov, range=float(rng.choice([0.3, 1.0, 2.5, 8.0])))
        x = float(rng.uniform(-1.0, shape[1] * res + 1.0))
        y = float(rng.uniform(-1.0, shape[0] * res + 1.0))
        if trial % 4 == 1:  # on a cell centre: the at-camera rule
            x, y = (math.floor(x / res) + 0.5) * res, (math.floor(y / res) + 0.5) * res
        theta = (_edge_heading(rng, shape, x, y, cam, res) if trial % 2 else
                 float(rng.uniform(-10.0, 10.0)))
        pose = Pose(x, y, theta)
        among = rng.random(shape) < 0.6
        for sub in (None, among):
            want = _numpy_candidates(shape, pose, cam, res, sub)
            got = view_candidates(among, sub is not None, x, y, float(cam.range), res, theta,
                              fov / 2.0 + 1e-12, bool(fov >= 2 * math.pi - 1e-12))
            assert got[0].dtype == want[0].dtype == np.intp
            assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
            n_cells += int(want[0].size)
        # the edge headings really put bearings at the edge: some cell is within 1e-12 of it
        if trial % 2 and fov < 2 * math.pi - 1e-12:
            rr, cc = candidate_cells(shape, pose, Camera(fov=2 * math.pi, range=cam.range), res)
            b = np.arctan2((rr + 0.5) * res - y, (cc + 0.5) * res - x)
            off = np.abs((b - theta + math.pi) % (2 * math.pi) - math.pi) - fov / 2.0
            n_edge += int(np.any(np.abs(off) < 1e-12))
    assert n_cells > 20_000 and n_edge > 50


def test_visible_cells_equal_the_numpy_reference_narrow_and_full() -> None:
    rng = np.random.default_rng(19)
    n_checked = 0
    for trial in range(150):
        res = 0.25
        shape = (int(rng.integers(10, 50)), int(rng.integers(10, 50)))
        blocking = rng.random(shape) < rng.uniform(0.0, 0.3)
        among = rng.random(shape) < rng.uniform(0.2, 1.0)
        fov = FOVS[trial % len(FOVS)]
        cam = Camera(fov=fov, range=float(rng.choice([1.0, 4.0, 8.0])))
        x = float(rng.uniform(0.0, shape[1] * res))
        y = float(rng.uniform(0.0, shape[0] * res))
        theta = (_edge_heading(rng, shape, x, y, cam, res) if trial % 2 else
                 float(rng.uniform(-4.0, 4.0)))
        pose = Pose(x, y, theta)
        for sub in (None, among):
            want = _visible_numpy(blocking, pose, cam, res, sub)
            got = visible_cells(blocking, pose, cam, res, among=sub)
            assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
            n_checked += int(want[0].size)
    assert n_checked > 10_000


def test_compiled_wedge_counts_equal_the_numpy_wedge_sums() -> None:
    rng = np.random.default_rng(23)
    n_near = 0
    for trial in range(300):
        fov = FOVS[trial % len(FOVS)] if trial % 3 else float(rng.uniform(1e-3, 6.28))
        cam = Camera(fov=fov, range=8.0)
        n_h = int(rng.integers(1, 20))
        headings = np.asarray(rng.uniform(-7.0, 7.0, n_h)) if trial % 2 else even_headings(n_h)
        n = int(rng.integers(0, 400))
        dist = rng.uniform(0.1, 8.0, n)
        bearing = rng.uniform(-math.pi, math.pi, n)
        k = min(n, 2 * n_h)  # bearings on, or a hair inside / outside, the wedge edges
        side = rng.choice([-1.0, 1.0], k)
        jitter = rng.choice([0.0, 5e-13, -5e-13, 2e-12, -3e-10, 4e-9], k)
        bearing[:k] = np.resize(headings, k) + side * fov / 2.0 + jitter
        # bearings exactly on the search's interval ends and one ulp off them, where the
        # interval test and the camera's wrap test can round apart
        half = fov / 2.0 + 1e-12
        hh = np.where(np.abs(headings) > math.pi, (headings + math.pi) % (2 * math.pi) - math.pi,
                      headings)
        ends = np.concatenate((hh - half, hh + half, hh + half - 2 * math.pi,
                               hh - half + 2 * math.pi))
        ends = ends[np.abs(ends) <= math.pi]
        ends = np.concatenate((ends, np.nextafter(ends, 9.0), np.nextafter(ends, -9.0)))
        e = min(n - k, ends.size)
        bearing[k:k + e] = ends[:e]
        dx, dy = dist * np.cos(bearing), dist * np.sin(bearing)
        dx[:n // 50], dy[:n // 50] = 0.0, 0.0  # cells at the pose count for every heading
        got = wedge_sums(dx, dy, headings, cam)
        want = wedge_sums(dx, dy, headings, cam, np.ones(n))  # the NumPy path, exact here
        assert got.dtype == np.int64
        assert np.array_equal(got, want.astype(np.int64)), (trial, got, want)
        if n:
            ref = cam.in_fov(dx, dy, headings).sum(axis=1)  # the camera's rule itself
            assert np.array_equal(got, ref) or fov >= 2 * math.pi - 1e-12
            b = np.arctan2(dy, dx)
            off = np.abs((b[None, :] - headings[:, None] + math.pi) % (2 * math.pi) - math.pi)
            n_near += int(np.sum(np.abs(off - fov / 2.0) < 1e-11))
    assert n_near > 200
