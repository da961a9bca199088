"""Frontier cells, 8-connected clusters, size filtering and reachable approach points."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from hqcnbv.motion import MotionModel
from hqcnbv.planners.frontier_clusters import find_frontiers, frontier_approaches
from hqcnbv.planners.geometry import frontier_mask
from hqcnbv.planners.paths import reachable_distances
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN

RES = 0.25
U, F, O = UNKNOWN, FREE, OCCUPIED


def _cells(mask: np.ndarray) -> set[tuple[int, int]]:
    return {(int(r), int(c)) for r, c in zip(*np.nonzero(mask), strict=True)}


def test_diagonal_cells_join_one_frontier_4_separated_ones_do_not() -> None:
    m = np.full((7, 7), FREE, dtype=np.int8)
    m[1, 1] = UNKNOWN  # frontier cells (0,1),(1,0),(1,2),(2,1): one 8-connected ring
    m[5, 5] = UNKNOWN  # a second, separate ring around (5,5)
    fs = find_frontiers(m, RES)
    assert [set(f.cells) for f in fs] == [{(0, 1), (1, 0), (1, 2), (2, 1)},
                                         {(4, 5), (5, 4), (5, 6), (6, 5)}]
    f = fs[0]
    assert f.size == 4 and math.isclose(f.length, 4 * RES)
    assert f.centroid == (1.5 * RES, 1.5 * RES)
    assert f.middle == (0, 1)  # all four are equally near the centroid: the first cell


def test_frontier_centroid_middle_and_min_size() -> None:
    m = np.full((10, 12), OCCUPIED, dtype=np.int8)
    m[1:9, 1:6] = FREE
    m[2:7, 6] = UNKNOWN  # a 5-cell opening on the right: frontier cells (2..6, 5)
    m[8, 2] = FREE
    m[9, 2] = UNKNOWN    # a 1-cell opening at the bottom: frontier cell (8, 2)
    fs = find_frontiers(m, RES)
    assert sorted(f.cells for f in fs) == [((2, 5), (3, 5), (4, 5), (5, 5), (6, 5)), ((8, 2),)]
    big = next(f for f in fs if f.size == 5)
    assert big.centroid == (5.5 * RES, 4.5 * RES)
    assert big.middle == (4, 5)
    # explore_lite's test: size * resolution >= min_frontier_size
    assert [f.size for f in find_frontiers(m, RES, min_size=5 * RES)] == [5]
    assert [f.size for f in find_frontiers(m, RES, min_size=5 * RES + 1e-6)] == []
    assert sorted(f.size for f in find_frontiers(m, RES, min_size=RES)) == [1, 5]


def test_no_frontier_on_a_fully_known_or_unknown_map() -> None:
    assert find_frontiers(np.full((5, 5), FREE, dtype=np.int8), RES) == []
    assert find_frontiers(np.full((5, 5), UNKNOWN, dtype=np.int8), RES) == []


@given(st.integers(3, 9), st.integers(3, 9), st.data())
def test_clusters_partition_the_frontier_cells(n_rows: int, n_cols: int,
                                               data: st.DataObject) -> None:
    vals = data.draw(st.lists(st.sampled_from([U, F, O]), min_size=n_rows * n_cols,
                              max_size=n_rows * n_cols))
    m = np.array(vals, dtype=np.int8).reshape(n_rows, n_cols)
    cells = [c for f in find_frontiers(m, RES) for c in f.cells]
    assert len(cells) == len(set(cells)) and set(cells) == _cells(frontier_mask(m))


def test_approach_snaps_to_nearest_reachable_traversable_cell() -> None:
    m = np.full((12, 12), OCCUPIED, dtype=np.int8)
    m[1:11, 1:8] = FREE
    m[3:8, 8] = UNKNOWN  # opening on the right: frontier cells (3..7, 7)
    motion = MotionModel(3.0, 3.0, RES, clearance=0.25)
    field = reachable_distances(m, ((2 + 0.5) * RES, (5 + 0.5) * RES), motion)
    (f,) = find_frontiers(m, RES)
    (a,) = frontier_approaches([f], field, m, snap_distance=0.75)
    assert a is not None
    assert a.cell == (5, 7)            # the frontier cell at the centroid
    assert a.goal == (5, 6)            # (5, 7) touches unknown; (5, 6) is one cell in
    assert math.isclose(a.snap, RES)
    assert math.isclose(a.distance, 4 * RES)
    assert a.point == (6.5 * RES, 5.5 * RES)
    # a snap distance below one cell leaves the frontier without a goal
    assert frontier_approaches([f], field, m, snap_distance=0.2) == [None]


def test_approach_does_not_snap_through_a_wall() -> None:
    # robot's room: cols 1..4; a one-cell wall at col 5; a pocket of free cells at col 6
    # touching unknown at col 7. The pocket's cells are within snap distance of the room's
    # traversable cells, but only through the wall.
    m = np.full((10, 10), OCCUPIED, dtype=np.int8)
    m[1:9, 1:5] = FREE
    m[1:9, 6] = FREE
    m[1:9, 7] = UNKNOWN
    motion = MotionModel(2.5, 2.5, RES, clearance=0.25)
    field = reachable_distances(m, (2.5 * RES, 4.5 * RES), motion)
    fs = find_frontiers(m, RES)
    assert [f.cells[0][1] for f in fs] == [6]
    assert frontier_approaches(fs, field, m, snap_distance=1.0) == [None]


def test_reachable_frontiers_counts_only_what_a_reachable_view_predicts() -> None:
    from hqcnbv.motion.model import MotionModel
    from hqcnbv.planners.frontier_clusters import reachable_frontiers
    from hqcnbv.sensor.camera import Camera
    from hqcnbv.world.grid import OCCUPIED, UNKNOWN

    motion = MotionModel(5.0, 5.0, 0.25, clearance=0.25)
    cam = Camera()
    m = np.zeros((20, 20), dtype=np.int8)
    assert reachable_frontiers(m, (2.625, 2.625), motion, cam) == 0  # all known
    m[:, 15:] = UNKNOWN
    assert reachable_frontiers(m, (2.625, 2.625), motion, cam) == 1
    # a known wall between the robot and the unknown side: nothing predicted from here
    m[:, 10] = OCCUPIED
    assert reachable_frontiers(m, (1.125, 2.625), motion, cam) == 0
