"""Grid shortest paths under the loop's clearance rule, and string-pulling."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hqcnbv.errors import PlanningError
from hqcnbv.motion import MotionModel, polyline_length
from hqcnbv.planners.geometry import clearance_footprint, diagonal_footprint, traversable_mask
from hqcnbv.planners.paths import (
    START,
    UNREACHED,
    distances_between,
    path_cells,
    path_to,
    reachable_distances,
    shortest_path,
    smooth,
)
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN

RES = 0.25
SQ2 = math.sqrt(2.0)


def _motion(shape: tuple[int, int], clearance: float = 0.25) -> MotionModel:
    return MotionModel(shape[1] * RES, shape[0] * RES, RES, clearance=clearance)


def _centre(r: int, c: int) -> tuple[float, float]:
    return ((c + 0.5) * RES, (r + 0.5) * RES)


def _reference_distances(m: np.ndarray, start: tuple[int, int],
                         motion: MotionModel) -> np.ndarray:
    """Plain Dijkstra over cell centres; every edge (8-neighbours) checked by the loop's rule."""
    n_rows, n_cols = m.shape
    ok = np.zeros(m.shape, dtype=bool)
    for r in range(n_rows):
        for c in range(n_cols):
            ok[r, c] = motion.segment_is_valid(m, _centre(r, c), _centre(r, c))
    dist = np.full(m.shape, np.inf)
    if not ok[start]:
        return dist
    dist[start] = 0.0
    heap = [(0.0, start)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if d > dist[r, c]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= rr < n_rows and 0 <= cc < n_cols):
                    continue
                if not ok[rr, cc] or not motion.segment_is_valid(m, _centre(r, c),
                                                                 _centre(rr, cc)):
                    continue
                nd = d + RES * math.hypot(dr, dc)
                if nd < dist[rr, cc] - 1e-12:
                    dist[rr, cc] = nd
                    heapq.heappush(heap, (nd, (rr, cc)))
    return dist


@st.composite
def _maps(draw: st.DrawFn) -> np.ndarray:
    n = draw(st.integers(8, 14))
    vals = draw(st.lists(st.sampled_from([FREE, FREE, FREE, FREE, OCCUPIED, UNKNOWN]),
                         min_size=n * n, max_size=n * n))
    return np.array(vals, dtype=np.int8).reshape(n, n)


# --- distances --------------------------------------------------------------------------

def test_distances_on_open_map_are_octile() -> None:
    m = np.full((10, 10), FREE, dtype=np.int8)
    motion = _motion(m.shape)
    f = reachable_distances(m, _centre(1, 1), motion)
    assert f.distance[1, 1] == 0.0
    assert f.n_start_edges == 1 and f.predecessor[1, 1] == START
    assert math.isclose(f.distance[1, 5], 4 * RES)
    assert math.isclose(f.distance[5, 5], 4 * SQ2 * RES)
    assert math.isclose(f.distance[3, 8], (2 * SQ2 + 5) * RES)
    assert np.isinf(f.distance[0, 0]) and f.predecessor[0, 0] == UNREACHED  # border
    assert np.isinf(f.distance[9, 4])


def test_distance_around_a_wall() -> None:
    # wall in column 5, rows 0..6; with the one-cell disk the only gap is cell (8, 5)
    m = np.full((10, 10), FREE, dtype=np.int8)
    m[0:7, 5] = OCCUPIED
    motion = _motion(m.shape)
    f = reachable_distances(m, _centre(1, 2), motion)
    # (1,2) -> (8,4) -> (8,5): the diagonal (7,4) -> (8,5) would touch the square of (7,5),
    # which is not traversable, so 2 diagonal + 6 straight steps; the same back down to (1,8)
    assert math.isclose(f.distance[8, 5], (6 + 2 * SQ2) * RES)
    assert math.isclose(f.distance[1, 8], (12 + 4 * SQ2) * RES)
    assert (8, 5) in path_cells(f, 1, 8)
    assert np.isinf(f.distance[7, 5])


def test_start_off_cell_centres_joins_the_four_nearest_centres() -> None:
    m = np.full((8, 8), FREE, dtype=np.int8)
    motion = _motion(m.shape)
    f = reachable_distances(m, (0.5, 0.5), motion)  # the corner shared by cells (1,1)..(2,2)
    assert f.n_start_edges == 4
    for r, c in ((1, 1), (1, 2), (2, 1), (2, 2)):
        assert math.isclose(f.distance[r, c], RES / SQ2)
        assert f.predecessor[r, c] == START
    assert math.isclose(f.distance[1, 5], RES / SQ2 + 3 * RES)
    pts = path_to(f, 1, 5)
    assert pts[0] == (0.5, 0.5) and pts[-1] == _centre(1, 5)
    assert motion.path_is_valid(m, pts)


def test_unknown_and_occupied_cells_block() -> None:
    m = np.full((8, 12), FREE, dtype=np.int8)
    m[:, 6] = UNKNOWN
    motion = _motion(m.shape)
    f = reachable_distances(m, _centre(3, 2), motion)
    assert np.isfinite(f.distance[3, 4]) and np.isinf(f.distance[3, 8])
    with pytest.raises(PlanningError):
        path_to(f, 3, 8)


def test_some_radii_sweep_cells_beyond_the_end_disks_of_a_diagonal_step() -> None:
    # radius 2.2 cells: cell (2, -1) is 2.12 cells from the step (0,0)-(1,1), 2.24 from its ends
    motion = _motion((14, 14), 0.55)
    k = diagonal_footprint(motion, 1).shape[0] // 2
    assert diagonal_footprint(motion, 1)[k + 2, k - 1]
    kd = clearance_footprint(motion).shape[0] // 2
    assert not clearance_footprint(motion)[kd + 2, kd - 1]  # not in the disk of (0, 0)
    assert math.hypot(2 - 1, -1 - 1) > 0.55 / RES           # nor in the disk of (1, 1)
    # such a cell blocks the diagonal step but neither end: the distance takes a detour
    m = np.full((14, 14), FREE, dtype=np.int8)
    m[8, 5] = OCCUPIED  # the step (6,6)->(7,7) sweeps (8,5)
    a, b = _centre(6, 6), _centre(7, 7)
    assert motion.segment_is_valid(m, a, a) and motion.segment_is_valid(m, b, b)
    assert not motion.segment_is_valid(m, a, b)
    f = reachable_distances(m, a, motion)
    assert f.distance[7, 7] > SQ2 * RES + 1e-9
    ref = _reference_distances(m, (6, 6), motion)
    np.testing.assert_allclose(f.distance, ref, rtol=1e-9, atol=1e-12)


@settings(max_examples=25)
@given(_maps(), st.data())
def test_distances_match_reference_dijkstra(m: np.ndarray, data: st.DataObject) -> None:
    motion = _motion(m.shape, data.draw(st.sampled_from([0.25, 0.25, 0.4, 0.55])))
    t = traversable_mask(m, motion)
    cells = list(zip(*np.nonzero(t), strict=True))
    if not cells:
        return
    start = data.draw(st.sampled_from(cells))
    f = reachable_distances(m, _centre(int(start[0]), int(start[1])), motion)
    ref = _reference_distances(m, (int(start[0]), int(start[1])), motion)
    np.testing.assert_allclose(f.distance, ref, rtol=1e-9, atol=1e-12)


# --- paths and smoothing ----------------------------------------------------------------

def test_smooth_straight_corridor_is_one_segment() -> None:
    m = np.full((8, 16), FREE, dtype=np.int8)
    motion = _motion(m.shape)
    f = reachable_distances(m, _centre(3, 2), motion)
    raw = path_to(f, 4, 13)
    assert len(raw) == 13  # start + 12 cells
    assert shortest_path(m, f, 4, 13, motion) == [_centre(3, 2), _centre(4, 13)]


def test_smooth_keeps_the_corner_of_an_l_corridor() -> None:
    # L-shaped corridor: row 2 (cols 1..10) and column 10 (rows 2..10), three cells wide
    m = np.full((13, 13), OCCUPIED, dtype=np.int8)
    m[1:4, 0:12] = FREE
    m[1:12, 9:12] = FREE
    motion = _motion(m.shape)
    f = reachable_distances(m, _centre(2, 1), motion)
    pts = shortest_path(m, f, 10, 10, motion)
    assert pts[0] == _centre(2, 1) and pts[-1] == _centre(10, 10)
    assert motion.path_is_valid(m, pts)
    assert not motion.segment_is_valid(m, pts[0], pts[-1])
    # the traversable cells are the corridor's middle line, so the shortcut at the turn may
    # touch only the squares near it: one or two corner waypoints, near where it turns
    assert len(pts) in (3, 4)
    assert all(_centre(1, 8)[0] <= x <= _centre(4, 10)[0] and y <= _centre(4, 10)[1]
               for x, y in pts[1:-1])
    assert polyline_length(pts) < polyline_length(path_to(f, 10, 10)) - 1e-9


@settings(max_examples=30)
@given(_maps(), st.data())
def test_paths_and_smoothed_paths_are_valid(m: np.ndarray, data: st.DataObject) -> None:
    motion = _motion(m.shape)
    t = traversable_mask(m, motion)
    cells = list(zip(*np.nonzero(t), strict=True))
    if not cells:
        return
    r, c = data.draw(st.sampled_from(cells))
    # start anywhere on the segment to a neighbour centre, so it can be off-centre
    s = data.draw(st.floats(0.0, 1.0))
    x0, y0 = _centre(int(r), int(c))
    start = (x0 + s * RES, y0)
    if not motion.segment_is_valid(m, start, start):
        start = (x0, y0)
    f = reachable_distances(m, start, motion)
    targets = list(zip(*np.nonzero(f.reachable), strict=True))
    if not targets:
        return
    gr, gc = data.draw(st.sampled_from(targets))
    raw = path_to(f, int(gr), int(gc))
    assert motion.path_is_valid(m, raw)
    assert math.isclose(polyline_length(raw), f.distance[gr, gc], rel_tol=1e-9, abs_tol=1e-9)
    sm = smooth(m, raw, motion)
    assert sm[0] == raw[0] and sm[-1] == raw[-1]
    assert motion.path_is_valid(m, sm)
    assert polyline_length(sm) <= polyline_length(raw) + 1e-9


def test_distances_between_equal_single_start_fields() -> None:
    m = np.full((24, 24), FREE, dtype=np.int8)
    m[8:16, 10] = OCCUPIED
    m[0:4, 0:6] = UNKNOWN
    motion = MotionModel(6.0, 6.0, 0.25, clearance=0.25)
    starts = [(1.0, 5.0), (5.125, 5.125), (3.3, 0.6), (0.375, 0.375)]
    many = distances_between(m, starts, motion)
    assert many.shape == (4, 24, 24)
    for k, p in enumerate(starts):  # bit for bit, unreachable cells included
        assert np.array_equal(many[k], reachable_distances(m, p, motion).distance)
    assert np.isinf(many[0][m == OCCUPIED]).all() and distances_between(m, [], motion).shape[0] == 0
