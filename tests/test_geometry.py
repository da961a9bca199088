"""Map geometry: footprints, standing cells, frontiers, cell indexing, geodesic distances."""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hqcnbv.motion import MotionModel
from hqcnbv.planners.geometry import (
    cell_index,
    clearance_footprint,
    diagonal_footprint,
    dilate8,
    frontier_mask,
    geodesic_cells,
    has_frontier,
    traversable_mask,
)
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN
from hqcnbv.world.grid import cell_of

RES = 0.25
U, F, O = UNKNOWN, FREE, OCCUPIED
_NEIGHBOURS_8 = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def _motion(shape: tuple[int, int], clearance: float = 0.25) -> MotionModel:
    return MotionModel(shape[1] * RES, shape[0] * RES, RES, clearance=clearance)


def _centre(r: int, c: int) -> tuple[float, float]:
    return ((c + 0.5) * RES, (r + 0.5) * RES)


def _cells(mask: np.ndarray) -> set[tuple[int, int]]:
    return {(int(r), int(c)) for r, c in zip(*np.nonzero(mask), strict=True)}


@st.composite
def _maps(draw: st.DrawFn, lo: int = 3, hi: int = 12,
          values: tuple[int, ...] = (F, F, F, F, O, U)) -> np.ndarray:
    n_rows = draw(st.integers(lo, hi))
    n_cols = draw(st.integers(lo, hi))
    vals = draw(st.lists(st.sampled_from(values), min_size=n_rows * n_cols,
                         max_size=n_rows * n_cols))
    return np.array(vals, dtype=np.int8).reshape(n_rows, n_cols)


@st.composite
def _masks(draw: st.DrawFn) -> np.ndarray:
    n_rows, n_cols = draw(st.integers(1, 10)), draw(st.integers(1, 10))
    vals = draw(st.lists(st.booleans(), min_size=n_rows * n_cols, max_size=n_rows * n_cols))
    return np.array(vals, dtype=bool).reshape(n_rows, n_cols)


# --- footprints and standing cells ------------------------------------------------------

@pytest.mark.parametrize("clearance", [0.0, 0.1, 0.25, 0.4, 0.55, 0.6, 0.8])
def test_footprints_match_the_loops_swept_cells(clearance: float) -> None:
    motion = _motion((40, 40), clearance)
    a = _centre(20, 20)
    for struct, b in ((clearance_footprint(motion), a),
                      (diagonal_footprint(motion, 1), _centre(21, 21)),
                      (diagonal_footprint(motion, -1), _centre(21, 19))):
        k = struct.shape[0] // 2
        mine = {(r - k, c - k) for r, c in _cells(struct)}
        rows, cols, outside = motion.swept_cells(a, b)
        loop = {(int(r) - 20, int(c) - 20) for r, c in zip(rows, cols, strict=True)}
        assert not outside
        assert mine == loop


def test_traversable_on_hand_made_map() -> None:
    m = np.full((6, 7), FREE, dtype=np.int8)
    m[2, 3] = OCCUPIED
    motion = _motion(m.shape)  # radius 0.25 = one cell: the disk is the cell and 4-neighbours
    t = traversable_mask(m, motion)
    expected = np.zeros(m.shape, dtype=bool)
    expected[1:5, 1:6] = True  # border rows/cols: the disk leaves the grid
    for r, c in ((2, 3), (1, 3), (3, 3), (2, 2), (2, 4)):
        expected[r, c] = False
    np.testing.assert_array_equal(t, expected)


def test_traversable_keeps_the_area_border_rule_with_zero_clearance() -> None:
    m = np.full((4, 5), FREE, dtype=np.int8)
    # clearance 0: the disk is the cell itself and every free centre of the area is standable
    assert traversable_mask(m, _motion(m.shape, 0.0)).all()
    # a smaller area than the grid: centres beyond its border are not standable
    narrow = MotionModel(4 * RES, 4 * RES, RES, clearance=0.0)
    t = traversable_mask(m, narrow)
    assert t[:, :4].all() and not t[:, 4].any()


@given(_maps(8, 14), st.sampled_from([0.0, 0.25, 0.4, 0.6]))
def test_traversable_is_the_loops_standing_rule(m: np.ndarray, clearance: float) -> None:
    motion = _motion(m.shape, clearance)
    t = traversable_mask(m, motion)
    for r in range(m.shape[0]):
        for c in range(m.shape[1]):
            assert t[r, c] == motion.segment_is_valid(m, _centre(r, c), _centre(r, c))


# --- frontiers --------------------------------------------------------------------------

def test_frontier_cells_on_hand_made_map() -> None:
    m = np.array([
        [F, F, F, U, U],
        [F, O, F, U, U],
        [F, F, F, F, U],
        [U, F, O, F, F],
    ], dtype=np.int8)
    # free cells with an unknown 4-neighbour (outside the grid is not unknown)
    expected = {(0, 2), (1, 2), (2, 0), (2, 3), (3, 1), (3, 4)}
    assert _cells(frontier_mask(m)) == expected
    assert has_frontier(m)


def test_a_diagonal_contact_is_no_frontier() -> None:
    m = np.array([[F, O], [O, U]], dtype=np.int8)
    assert not frontier_mask(m).any() and not has_frontier(m)
    assert not has_frontier(np.full((3, 3), FREE, dtype=np.int8))
    assert not has_frontier(np.full((3, 3), UNKNOWN, dtype=np.int8))


@given(_maps(values=(U, F, O)))
def test_frontier_mask_matches_definition(m: np.ndarray) -> None:
    n_rows, n_cols = m.shape
    mask = frontier_mask(m)
    for r in range(n_rows):
        for c in range(n_cols):
            nbrs = [(r + dr, c + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))]
            unk = any(0 <= a < n_rows and 0 <= b < n_cols and m[a, b] == U for a, b in nbrs)
            assert mask[r, c] == (m[r, c] == F and unk)
    assert has_frontier(m) == bool(mask.any())


# --- cell indexing ----------------------------------------------------------------------

@given(st.integers(1, 12), st.integers(1, 12), st.floats(-2.0, 5.0), st.floats(-2.0, 5.0))
def test_cell_index_is_the_clamped_cell_of_the_point(n_rows: int, n_cols: int, x: float,
                                                     y: float) -> None:
    r, c = cell_index(x, y, RES, (n_rows, n_cols))
    assert 0 <= r < n_rows and 0 <= c < n_cols
    assert r == min(max(math.floor(y / RES), 0), n_rows - 1)
    assert c == min(max(math.floor(x / RES), 0), n_cols - 1)
    if 0.0 <= x < n_cols * RES and 0.0 <= y < n_rows * RES:
        assert (r, c) == cell_of(x, y, RES)
        assert c * RES <= x < (c + 1) * RES and r * RES <= y < (r + 1) * RES


def test_cell_index_on_the_area_border() -> None:
    assert cell_index(1.0, 0.5, RES, (3, 4)) == (2, 3)  # top-right corner: the last cell
    assert cell_index(0.0, 0.0, RES, (3, 4)) == (0, 0)
    assert isinstance(cell_index(0.3, 0.3, RES, (3, 4))[0], int)


# --- dilation and geodesic distances ----------------------------------------------------

@given(_masks())
def test_dilate8_is_the_3x3_neighbourhood(mask: np.ndarray) -> None:
    n_rows, n_cols = mask.shape
    out = dilate8(mask)
    for r in range(n_rows):
        for c in range(n_cols):
            ref = mask[r, c] or any(0 <= r + dr < n_rows and 0 <= c + dc < n_cols
                                    and mask[r + dr, c + dc] for dr, dc in _NEIGHBOURS_8)
            assert out[r, c] == ref
    assert not mask.any() or out.sum() >= mask.sum()


def _bfs(trav: np.ndarray, seeds: np.ndarray) -> np.ndarray:
    n_rows, n_cols = trav.shape
    dist = np.full(trav.shape, np.inf)
    queue: deque[tuple[int, int]] = deque()
    for r in range(n_rows):
        for c in range(n_cols):
            if trav[r, c] and seeds[r, c]:
                dist[r, c] = 0.0
                queue.append((r, c))
    while queue:
        r, c = queue.popleft()
        for dr, dc in _NEIGHBOURS_8:
            a, b = r + dr, c + dc
            if 0 <= a < n_rows and 0 <= b < n_cols and trav[a, b] and np.isinf(dist[a, b]):
                dist[a, b] = dist[r, c] + 1.0
                queue.append((a, b))
    return dist


@given(_masks(), st.data())
def test_geodesic_cells_match_breadth_first_search(trav: np.ndarray,
                                                   data: st.DataObject) -> None:
    vals = data.draw(st.lists(st.booleans(), min_size=trav.size, max_size=trav.size))
    seeds = np.array(vals, dtype=bool).reshape(trav.shape)
    got = geodesic_cells(trav, seeds)
    np.testing.assert_array_equal(got, _bfs(trav, seeds))
    assert np.isinf(got[~trav]).all()


def test_geodesic_cells_on_hand_made_map() -> None:
    trav = np.ones((3, 5), dtype=bool)
    trav[0:2, 2] = False  # a wall with a gap at the top row
    seeds = np.zeros((3, 5), dtype=bool)
    seeds[0, 0] = True
    seeds[0, 2] = True  # not traversable: ignored
    d = geodesic_cells(trav, seeds)
    assert d[0, 0] == 0.0 and d[1, 1] == 1.0 and d[2, 2] == 2.0  # diagonal steps count one
    assert d[0, 4] == 4.0  # through the gap: (1,1) (2,2) (1,3) (0,4)
    assert np.isinf(d[0, 2])
    assert np.isinf(geodesic_cells(trav, np.zeros_like(seeds))).all()
