"""View gain: visible unknown cells, and the gain of many headings from one visibility."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hqcnbv.planners.gain import (
    even_headings,
    heading_gains,
    view_gain,
    view_gains,
    visible_unknown,
    wedge_sums,
)
from hqcnbv.sensor import Camera
from hqcnbv.sensor.camera import visible_cells
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN, Pose

RES = 0.25
_FOVS = [0.3, math.pi / 2, 2.0 * math.pi / 3.0, 3.5, 2.0 * math.pi]


def _in_wedge(dx: float, dy: float, heading: float, fov: float) -> bool:
    """The camera's wedge rule for one cell, written out in scalars."""
    if fov >= 2.0 * math.pi - 1e-12 or dx * dx + dy * dy < 1e-18:
        return True
    ang = np.arctan2(np.float64(dy), np.float64(dx)) - heading
    ang = (ang + math.pi) % (2.0 * math.pi) - math.pi
    return bool(abs(ang) <= fov / 2.0 + 1e-12)


@st.composite
def _scenes(draw: st.DrawFn) -> tuple[np.ndarray, float, float, Camera, list[float]]:
    n = draw(st.integers(4, 12))
    vals = draw(st.lists(st.sampled_from([UNKNOWN, UNKNOWN, FREE, OCCUPIED]),
                         min_size=n * n, max_size=n * n))
    m = np.array(vals, dtype=np.int8).reshape(n, n)
    on_centre = draw(st.booleans())
    if on_centre:
        x = (draw(st.integers(0, n - 1)) + 0.5) * RES
        y = (draw(st.integers(0, n - 1)) + 0.5) * RES
    else:
        x = draw(st.floats(0.01, n * RES - 0.01))
        y = draw(st.floats(0.01, n * RES - 0.01))
    cam = Camera(fov=draw(st.sampled_from(_FOVS)), range=draw(st.sampled_from([0.6, 1.5, 8.0])))
    extra = draw(st.lists(st.floats(-7.0, 7.0), max_size=3))
    return m, x, y, cam, list(even_headings(draw(st.sampled_from([4, 8, 16])))) + extra


def test_even_headings() -> None:
    np.testing.assert_allclose(even_headings(4), [0.0, math.pi / 2, -math.pi, -math.pi / 2])
    h = even_headings(16)
    assert h.dtype == np.float64 and (h >= -math.pi).all() and (h < math.pi).all()


def test_view_gain_counts_unknown_cells_behind_no_wall() -> None:
    m = np.full((9, 9), UNKNOWN, dtype=np.int8)
    m[4, :5] = FREE
    m[4, 6] = OCCUPIED  # one known wall cell east of the camera: it hides what lies behind it
    cam = Camera(fov=0.2, range=2.0)
    pose = Pose(4.5 * RES, 4.5 * RES, 0.0)
    rows, cols = visible_unknown(m, pose, cam, RES)
    assert set(zip(rows.tolist(), cols.tolist(), strict=True)) == {(4, 5)}
    assert view_gain(m, pose, cam, RES) == 1
    assert view_gains(m, [pose, Pose(pose.x, pose.y, math.pi)], cam, RES).tolist() == [1, 0]


@settings(max_examples=60)
@given(_scenes())
def test_heading_gains_equal_view_gain_per_heading(
        scene: tuple[np.ndarray, float, float, Camera, list[float]]) -> None:
    m, x, y, cam, headings = scene
    got = heading_gains(m, x, y, headings, cam, RES)
    ref = [view_gain(m, Pose(x, y, th), cam, RES) for th in headings]
    assert got.dtype == np.int64
    assert got.tolist() == ref


@settings(max_examples=40)
@given(_scenes(), st.data())
def test_weighted_heading_gains_sum_the_weights_of_each_view(
        scene: tuple[np.ndarray, float, float, Camera, list[float]],
        data: st.DataObject) -> None:
    m, x, y, cam, headings = scene
    vals = data.draw(st.lists(st.floats(0.0, 3.0), min_size=m.size, max_size=m.size))
    weight = np.array(vals).reshape(m.shape)
    got = heading_gains(m, x, y, headings, cam, RES, weight=weight)
    assert got.dtype == np.float64
    for k, th in enumerate(headings):
        rows, cols = visible_cells(m == OCCUPIED, Pose(x, y, th), cam, RES, among=m == UNKNOWN)
        ref = 0.0
        for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
            ref += float(weight[r, c])
        assert math.isclose(got[k], ref, rel_tol=1e-12, abs_tol=1e-12)


@given(st.lists(st.tuples(st.integers(-8, 8), st.integers(-8, 8)), max_size=12),
       st.sampled_from([0.0, 0.1, 0.125]), st.sampled_from(_FOVS[:-1]), st.data())
def test_wedge_sums_follow_the_wedge_rule_at_its_edges(
        offsets: list[tuple[int, int]], shift: float, fov: float, data: st.DataObject) -> None:
    dx = np.array([a * RES + shift for a, _ in offsets])
    dy = np.array([b * RES for _, b in offsets])
    # headings that put a cell's bearing within a few ulps of a wedge edge
    headings = list(even_headings(8))
    for i in data.draw(st.lists(st.integers(0, max(len(offsets) - 1, 0)), max_size=3)):
        if offsets:
            edge = math.atan2(dy[i], dx[i]) + data.draw(st.sampled_from([-1, 1])) * (
                fov / 2.0 + 1e-12) + data.draw(st.sampled_from([0.0, 2 * math.pi]))
            headings += [edge + k * float(np.spacing(edge)) for k in range(-3, 4)]
    weight = np.arange(1.0, len(offsets) + 1.0)
    counts = wedge_sums(dx, dy, headings, Camera(fov=fov))
    sums = wedge_sums(dx, dy, headings, Camera(fov=fov), weight)
    for k, th in enumerate(headings):
        inside = [_in_wedge(float(a), float(b), th, fov) for a, b in zip(dx, dy, strict=True)]
        assert counts[k] == sum(inside)
        assert sums[k] == pytest.approx(float(weight[np.array(inside, dtype=bool)].sum())
                                        if offsets else 0.0)


def test_wedge_sums_special_cases() -> None:
    dx = np.array([0.0, 1.0, -1.0])
    dy = np.array([0.0, 0.0, 0.0])
    # the cell at the camera is in every wedge; the others in the wedge facing them
    assert wedge_sums(dx, dy, [0.0, math.pi, math.pi / 2], Camera(fov=1.0)).tolist() == [2, 2, 1]
    assert wedge_sums(dx, dy, [0.0, 3.0], Camera(fov=2.0 * math.pi)).tolist() == [3, 3]
    w = np.array([0.5, 2.0, 4.0])
    assert wedge_sums(dx, dy, [0.0, math.pi], Camera(fov=1.0), w).tolist() == [2.5, 4.5]
    empty = wedge_sums(dx[:0], dy[:0], [0.0, 1.0], Camera(fov=1.0))
    assert empty.dtype == np.int64 and empty.tolist() == [0, 0]
    assert wedge_sums(dx[:0], dy[:0], [0.0], Camera(fov=1.0), w[:0]).dtype == np.float64
