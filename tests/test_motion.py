"""Motion validation, the classical fallback, and the no-collision property of episodes."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from hqcnbv.loop import explore
from hqcnbv.motion import MotionModel, polyline_length
from hqcnbv.planners import make_planner
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN, Pose, Rect
from hqcnbv.world.scene import Scene
from tests.reference import segment_crosses_open_box


def _free_map(shape: tuple[int, int]) -> np.ndarray:
    return np.full(shape, FREE, dtype=np.int8)


def test_segment_validity_needs_known_free_clearance() -> None:
    mm = MotionModel(10.0, 10.0, 0.25, clearance=0.25)
    m = _free_map((40, 40))
    assert mm.segment_is_valid(m, (2.0, 2.0), (8.0, 2.0))
    m[8, 20] = UNKNOWN  # centre (5.125, 2.125): 0.125 from the segment
    assert not mm.segment_is_valid(m, (2.0, 2.0), (8.0, 2.0))
    m[8, 20] = FREE
    m[10, 20] = OCCUPIED  # centre (5.125, 2.625): in no disk of a touched cell
    assert mm.segment_is_valid(m, (2.0, 2.0), (8.0, 2.0))
    m[10, 20] = FREE
    # centre (5.125, 2.375): 0.375 away, beyond the clearance, but in the disk of cell
    # (8, 20), whose square the segment (on the line y = 2, between rows 7 and 8) touches:
    # the robot would stand where the standing rule forbids it
    m[9, 20] = OCCUPIED
    assert not mm.segment_is_valid(m, (2.0, 2.0), (8.0, 2.0))
    assert mm.segment_is_valid(m, (2.0, 1.875), (8.0, 1.875))  # along row 7's centres
    assert not mm.segment_is_valid(m, (2.0, 2.0), (12.0, 2.0))  # leaves the area
    assert not mm.segment_is_valid(m, (0.1, 2.0), (3.0, 2.0))  # too close to the border


def test_fallback_goes_to_furthest_valid_point_and_turns() -> None:
    mm = MotionModel(10.0, 10.0, 0.25, clearance=0.25)
    m = _free_map((40, 40))
    m[:, 24:] = UNKNOWN  # x >= 6 unknown
    ex = mm.execute(m, Pose(2.0, 5.0, 0.0), Pose(9.0, 5.0, 1.0))
    assert ex.fallback
    end = ex.pose
    # column 23 (x in [5.75, 6)) is not standable (its disk holds column 24), so the furthest
    # valid x stays short of its square: x < 5.75; bisection stops within resolution / 8
    limit = 5.75
    assert limit - 0.25 / 8 <= end.x < limit
    assert end.y == 5.0 and end.theta == 1.0
    assert mm.segment_is_valid(m, (2.0, 5.0), (end.x, end.y))
    assert math.isclose(ex.length, end.x - 2.0)


def test_fallback_stays_and_turns_when_blocked() -> None:
    mm = MotionModel(10.0, 10.0, 0.25, clearance=0.25)
    m = _free_map((40, 40))
    m[:, 9:] = UNKNOWN  # unknown starts at x = 2.25
    ex = mm.execute(m, Pose(2.0, 5.0, 0.0), Pose(8.0, 5.0, 2.0))
    assert ex.fallback and ex.length == 0.0
    assert ex.pose == Pose(2.0, 5.0, 2.0)


def test_valid_polyline_is_executed_whole() -> None:
    mm = MotionModel(10.0, 10.0, 0.25)
    m = _free_map((40, 40))
    ex = mm.execute(m, Pose(1.0, 1.0, 0.0), Pose(5.0, 5.0, 0.5), via=((5.0, 1.0),))
    assert not ex.fallback
    assert ex.path == ((1.0, 1.0), (5.0, 1.0), (5.0, 5.0))
    assert ex.length == 8.0 == polyline_length(list(ex.path))


def _crosses_occupied(occ: np.ndarray, a: tuple[float, float], b: tuple[float, float],
                      res: float) -> bool:
    rows, cols = np.nonzero(occ)
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        box = (c * res, r * res, (c + 1) * res, (r + 1) * res)
        if segment_crosses_open_box(a, b, box, eps=0.0):
            return True
    return False


rects = st.lists(
    st.tuples(st.floats(0.5, 8.5), st.floats(0.5, 8.5), st.floats(0.5, 3.0), st.floats(0.5, 3.0)),
    min_size=1, max_size=5,
)


@given(rects=rects, seed=st.integers(0, 10_000))
def test_no_executed_path_crosses_an_occupied_cell(rects: list, seed: int) -> None:
    obstacles = tuple(Rect(x, y, min(10.0, x + w), min(10.0, y + h)) for x, y, w, h in rects)
    probe = Scene("h", 10.0, 10.0, Pose(0.0, 0.0, 0.0), obstacles, 0.25)
    occ = probe.occupancy
    from scipy.ndimage import distance_transform_edt

    free_rc = np.argwhere(distance_transform_edt(~occ) * 0.25 > 0.6)
    if len(free_rc) == 0:
        return
    rng = np.random.default_rng(seed)
    r, c = free_rc[rng.integers(len(free_rc))]
    start = Pose((c + 0.5) * 0.25, (r + 0.5) * 0.25, float(rng.uniform(-math.pi, math.pi)))
    scene = Scene("h", 10.0, 10.0, start, obstacles, 0.25)
    ep = explore(scene, make_planner("random", {"max_step": 6.0}), max_views=12, seed=seed,
                 stall_views=None)
    for v in ep.views[1:]:
        for a, b in zip(v.path[:-1], v.path[1:], strict=True):
            if a == b:
                continue  # stayed in place
            assert not _crosses_occupied(occ, a, b, 0.25)
            rows, cols, _ = MotionModel(10.0, 10.0, 0.25).swept_cells(a, b)
            assert not occ[rows, cols].any()  # clearance cells are free in the ground truth
