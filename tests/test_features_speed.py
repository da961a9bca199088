"""The fast paths of the candidate features: exact ray reach, visibility among a subset, the
angular-buffer visibility of unknown cells and the sorted wedge sums, each against the
implementation it replaces."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hqcnbv.errors import ConfigError
from hqcnbv.loop import World
from hqcnbv.motion import MotionModel
from hqcnbv.planners import Observation, PlanningContext, make_planner
from hqcnbv.planners.gain import wedge_sums
from hqcnbv.planners.hqc.moves import reachable_point
from hqcnbv.sensor import Camera, visible_cells
from hqcnbv.sensor.camera import _visible_numpy
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN, Pose, load_scene

FULL = Camera(fov=2.0 * math.pi, range=8.0)


# -- references -----------------------------------------------------------------------------
def fov_gains_reference(dx: np.ndarray, dy: np.ndarray, headings: tuple[float, ...],
                        camera: Camera, weight: np.ndarray) -> np.ndarray:
    """The (headings x cells) membership-matrix implementation of the camera's wedge rule."""
    if dx.size == 0:
        return np.zeros(len(headings), dtype=np.float64)
    bearing = np.arctan2(dy, dx)
    h = np.asarray(headings, dtype=np.float64)
    diff = np.abs((bearing[None, :] - h[:, None] + math.pi) % (2 * math.pi) - math.pi)
    inside = (diff <= camera.fov / 2.0 + 1e-12) | (np.hypot(dx, dy)[None, :] < 1e-12)
    return np.asarray(inside @ weight, dtype=np.float64)


def point(a: tuple[float, float], angle: float, t: float) -> tuple[float, float]:
    """The end of the move of length ``t`` along ``angle``, as ray_reach defines it."""
    return (a[0] + t * math.cos(angle), a[1] + t * math.sin(angle))


def tangent(mm: MotionModel, m: np.ndarray, a: tuple[float, float], angle: float) -> bool:
    """Whether a blocking centre (not known free, or outside the grid) lies within 1e-9 of
    the clearance radius from the bearing's line: validity along it is then decided by
    rounding and need not be monotone in the length."""
    n_rows, n_cols = m.shape
    pad = 4
    rr, cc = np.meshgrid(np.arange(-pad, n_rows + pad), np.arange(-pad, n_cols + pad),
                         indexing="ij")
    inside = (rr >= 0) & (rr < n_rows) & (cc >= 0) & (cc < n_cols)
    blocked = ~inside
    blocked[inside] = m[rr[inside], cc[inside]] != FREE
    ox = (cc[blocked] + 0.5) * mm.resolution - a[0]
    oy = (rr[blocked] + 0.5) * mm.resolution - a[1]
    h = np.abs(math.cos(angle) * oy - math.sin(angle) * ox)
    return bool(np.any(np.abs(h - mm.radius) < 1e-9))


def check_reach(mm: MotionModel, m: np.ndarray, a: tuple[float, float],
                angles: list[float], length: float) -> np.ndarray:
    """Assert the three properties of MotionModel.ray_reach; return the reaches."""
    got = mm.ray_reach(m, a, angles, length)
    assert got.shape == (len(angles),)
    standing = mm.segment_is_valid(m, a, a)
    res = mm.resolution
    for ang, t in zip(angles, got.tolist(), strict=True):
        assert 0.0 <= t <= length
        if not standing:
            assert t == 0.0
            continue
        # (a) the returned length is itself valid
        assert mm.segment_is_valid(m, a, point(a, ang, t))
        if tangent(mm, m, a, ang):
            continue  # (b) and (c) hold in exact arithmetic only
        # (b) a little further is not, unless the cap was reached
        if t < length:
            further = min(t + res / 64.0, length)
            if further > t + 1e-4:
                assert not mm.segment_is_valid(m, a, point(a, ang, further))
        # (c) the bisection of furthest_valid agrees within its tolerance -- except along an
        # in_area limit, where a bearing a rounding error off the axis leaves the area after
        # a length that only rounding decides, differently for furthest_valid's points
        # a + f * (b - a) than for a + t * u
        lims = (mm.clearance, mm.width - mm.clearance, mm.clearance, mm.height - mm.clearance)
        grazing = any(abs(c - lim) < 1e-9 and abs(u) < 1e-9
                      for c, u, lim in ((a[0], math.cos(ang), lims[0]),
                                        (a[0], math.cos(ang), lims[1]),
                                        (a[1], math.sin(ang), lims[2]),
                                        (a[1], math.sin(ang), lims[3])))
        if grazing:
            continue
        far = mm.furthest_valid(m, a, point(a, ang, length))
        assert abs(math.hypot(far[0] - a[0], far[1] - a[1]) - t) <= res / 8.0 + 1e-9
    return got


# -- 1. MotionModel.ray_reach -----------------------------------------------------------------
def test_ray_reach_stops_at_the_closed_form_boundary() -> None:
    mm = MotionModel(10.0, 10.0, 0.25, clearance=0.25)
    m = np.full((40, 40), FREE, dtype=np.int8)
    m[:, 24:] = UNKNOWN  # x >= 6 unknown
    got = check_reach(mm, m, (2.0, 5.0), [0.0, math.pi / 2, math.pi, -math.pi / 2], 7.0)
    # east: the robot stands only in cells whose centre lies farther than the clearance from
    # every cell not free; column 23 (centre x 5.875) is 0.25 from the unknown column 24, so
    # the reach ends at its west edge, x = 5.75
    limit = 5.75 - 2.0
    assert limit - 1e-6 <= got[0] < limit
    # north and south: the border, y = 10 - 0.25 and 0.25, closed (in_area uses <=)
    assert got[1] == pytest.approx(4.75, abs=1e-8) and got[1] <= 4.75
    assert got[3] == pytest.approx(4.75, abs=1e-8)
    assert got[2] == pytest.approx(1.75, abs=1e-8)  # west border at x = 0.25


def test_ray_reach_cap_and_invalid_start() -> None:
    mm = MotionModel(10.0, 10.0, 0.25)
    m = np.full((40, 40), FREE, dtype=np.int8)
    assert mm.ray_reach(m, (5.0, 5.0), [0.3, 2.0], 3.0).tolist() == [3.0, 3.0]
    assert mm.ray_reach(m, (5.0, 5.0), [], 3.0).shape == (0,)
    assert mm.ray_reach(m, (5.0, 5.0), [0.0], 0.0).tolist() == [0.0]
    m[20, 20] = OCCUPIED  # centre (5.125, 5.125): within the clearance of (5, 5)
    assert mm.ray_reach(m, (5.0, 5.0), [0.0, 1.0, -2.0], 3.0).tolist() == [0.0, 0.0, 0.0]
    assert mm.ray_reach(m, (0.1, 5.0), [0.0], 3.0).tolist() == [0.0]  # outside in_area


def test_ray_reach_sees_cells_outside_the_grid() -> None:
    # clearance 0 with 1-unit cells: radius 0.707 > the distance to outside centres
    mm = MotionModel(6.0, 6.0, 1.0, clearance=0.0)
    m = np.full((6, 6), FREE, dtype=np.int8)
    a = (0.3, 3.0)  # centre (-0.5, 3.5) outside the grid lies 0.94 away
    got = check_reach(mm, m, a, [math.pi, 3 * math.pi / 4, 0.0], 5.0)
    assert 0.0 < got[0] < 0.3  # blocked by the outside column before x = 0
    assert got[2] == 5.0


def test_ray_reach_axis_moves_tangent_to_cells() -> None:
    # moves along a row of centres: the cell straight below the occupied one has its centre
    # exactly one clearance away from it, so the robot may not stand in it (distance ==
    # radius blocks); its diagonal neighbour (0.354 away) is standable
    mm = MotionModel(10.0, 10.0, 0.25, clearance=0.25)
    m = np.full((40, 40), FREE, dtype=np.int8)
    m[21, 30] = OCCUPIED  # centre (7.625, 5.375); cell (20, 30) at (7.625, 5.125) is blocked
    a = (2.125, 5.125)
    got = check_reach(mm, m, a, [0.0], 7.0)
    assert got[0] == pytest.approx(7.5 - 2.125, abs=1e-4) and got[0] < 7.5 - 2.125


@st.composite
def reach_cases(draw: st.DrawFn) -> tuple[MotionModel, np.ndarray, tuple[float, float],
                                           list[float], float]:
    res = draw(st.sampled_from([0.25, 0.5, 1.0]))
    n_rows, n_cols = draw(st.integers(6, 16)), draw(st.integers(6, 16))
    clearance = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    mm = MotionModel(n_cols * res, n_rows * res, res, clearance=clearance)
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    m = np.where(rng.random((n_rows, n_cols)) < draw(st.sampled_from([0.05, 0.15, 0.3])),
                 np.where(rng.random((n_rows, n_cols)) < 0.5, UNKNOWN, OCCUPIED),
                 FREE).astype(np.int8)
    quant = draw(st.booleans())  # positions on the cell lattice hit the boundary cases
    x = rng.uniform(0.0, n_cols * res)
    y = rng.uniform(0.0, n_rows * res)
    if quant:
        x, y = round(x / (res / 4)) * res / 4, round(y / (res / 4)) * res / 4
    edge = draw(st.sampled_from(["none", "x_lo", "x_hi", "y_lo", "y_hi"]))
    if edge != "none":  # exactly on the in_area limit (axis bearings round off it)
        x = clearance if edge == "x_lo" else (n_cols * res - clearance if edge == "x_hi" else x)
        y = clearance if edge == "y_lo" else (n_rows * res - clearance if edge == "y_hi" else y)
    r, c = min(int(y / res), n_rows - 1), min(int(x / res), n_cols - 1)
    m[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2] = FREE  # mostly a valid start
    angles = [0.0, math.pi / 2, math.pi, -math.pi / 2, math.pi / 4,
              *rng.uniform(-math.pi, math.pi, 4).tolist()]
    length = draw(st.sampled_from([0.5, 2.0, 5.0, 20.0]))
    return mm, m, (float(x), float(y)), angles, length


@settings(max_examples=80, deadline=None)
@given(reach_cases())
def test_ray_reach_properties_on_random_maps(case: tuple[MotionModel, np.ndarray,
                                                         tuple[float, float], list[float],
                                                         float]) -> None:
    mm, m, a, angles, length = case
    check_reach(mm, m, a, angles, length)


# -- 2. visible_cells(..., among=...) -----------------------------------------------------------
def test_visible_among_equals_the_filtered_full_result() -> None:
    rng = np.random.default_rng(11)
    for trial in range(12):
        shape = (int(rng.integers(20, 50)), int(rng.integers(20, 50)))
        blocking = rng.random(shape) < rng.uniform(0.02, 0.25)
        among = rng.random(shape) < rng.uniform(0.1, 0.9)
        cam = FULL if trial % 3 == 0 else Camera(fov=float(rng.uniform(0.3, 6.2)),
                                                  range=float(rng.uniform(1.0, 8.0)))
        pose = Pose(float(rng.uniform(0, shape[1] * 0.25)), float(rng.uniform(0, shape[0] * 0.25)),
                    float(rng.uniform(-math.pi, math.pi)))
        rows, cols = visible_cells(blocking, pose, cam, 0.25)
        keep = among[rows, cols]
        sub_r, sub_c = visible_cells(blocking, pose, cam, 0.25, among=among)
        assert np.array_equal(sub_r, rows[keep]) and np.array_equal(sub_c, cols[keep])
        assert sub_r.size < rows.size  # the filter did something
    with pytest.raises(ConfigError) as info:
        visible_cells(blocking, pose, cam, 0.25, among=np.ones((3, 3), dtype=bool))
    assert info.value.field == "among"


# -- 3. wedge_sums ------------------------------------------------------------------------------
def test_wedge_sums_equal_the_matrix_reference() -> None:
    rng = np.random.default_rng(5)
    headings = tuple(((2 * math.pi * k / 16) + math.pi) % (2 * math.pi) - math.pi
                     for k in range(16))
    for fov in (2 * math.pi / 3, math.pi / 2, 0.3, math.pi, 2 * math.pi - 1e-6, 2 * math.pi):
        cam = Camera(fov=fov, range=8.0)
        n = 300
        dist = rng.uniform(0.1, 8.0, n)
        bearing = rng.uniform(-math.pi, math.pi, n)
        # bearings exactly on wedge edges (and across the +-pi seam), plus -pi and pi
        edges = [h + s * fov / 2 for h in headings for s in (-1.0, 1.0)]
        bearing[:len(edges)] = [(e + math.pi) % (2 * math.pi) - math.pi for e in edges]
        bearing[len(edges):len(edges) + 2] = (-math.pi, math.pi)
        dx, dy = dist * np.cos(bearing), dist * np.sin(bearing)
        dx[-3:], dy[-3:] = 0.0, 0.0  # cells at the pose count for every heading
        weight = rng.uniform(0.0, 1.0, n)
        got = wedge_sums(dx, dy, headings, cam, weight)
        want = fov_gains_reference(dx, dy, headings, cam, weight)
        np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-9)
        ones = np.ones(n)  # integer weights: exact
        assert np.array_equal(wedge_sums(dx, dy, headings, cam, ones),
                              fov_gains_reference(dx, dy, headings, cam, ones))
    odd = (4.0, -3.5, math.pi)  # headings outside [-pi, pi) are wrapped
    np.testing.assert_allclose(wedge_sums(dx, dy, odd, Camera(), weight),
                               fov_gains_reference(dx, dy, odd, Camera(), weight), atol=1e-9)
    assert wedge_sums(dx[:0], dy[:0], headings, Camera(), weight[:0]).tolist() == [0.0] * 16


# -- 4. compiled visibility (sensor.sightline) against the vectorised NumPy reference ------
def _random_map(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    m = np.full(shape, FREE, dtype=np.int8)
    m[rng.random(shape) < 0.35] = UNKNOWN
    for _ in range(int(rng.integers(3, 12))):  # occupied blocks and single cells
        r, c = int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))
        h, w = int(rng.integers(1, 5)), int(rng.integers(1, 5))
        m[r:r + h, c:c + w] = OCCUPIED
    m[rng.random(shape) < 0.03] = OCCUPIED
    return m


def test_compiled_visibility_equals_the_numpy_traversal() -> None:
    rng = np.random.default_rng(7)
    n_checked = 0
    for _ in range(30):
        res = 0.25
        m = _random_map(rng, (int(rng.integers(24, 60)), int(rng.integers(24, 60))))
        blocking, unknown = m == OCCUPIED, m == UNKNOWN
        fov = float(rng.choice([2 * math.pi, 2 * math.pi / 3, 1.0]))
        cam = Camera(fov=fov, range=float(rng.choice([2.0, 5.0, 8.0])))
        for k in range(6):
            x = float(rng.uniform(-0.5, m.shape[1] * res + 0.5))  # outside the grid too
            y = float(rng.uniform(-0.5, m.shape[0] * res + 0.5))
            if k == 1:  # cell centre
                x, y = (math.floor(x / res) + 0.5) * res, (math.floor(y / res) + 0.5) * res
            elif k == 2:  # grid vertex (on blocking corners now and then)
                x, y = round(x / res) * res, round(y / res) * res
            elif k == 3:  # on a grid line
                x = round(x / res) * res
            pose = Pose(x, y, float(rng.uniform(-4.0, 4.0)))
            for among in (unknown, None):  # a planner's gain; sensing every cell
                want = _visible_numpy(blocking, pose, cam, res, among)
                got = visible_cells(blocking, pose, cam, res, among=among)
                assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
                n_checked += int(want[0].size)
    assert n_checked > 10_000


def test_compiled_visibility_on_scene_maps() -> None:
    for name in ("S1", "S3"):
        sc = load_scene(name)
        motion = MotionModel(sc.width, sc.height, sc.resolution)
        world = World(sc, Camera(), motion)
        world.view(sc.start)
        world.view(Pose(sc.start.x + 1.0, sc.start.y + 0.5, 2.0))
        blocking, unknown = world.map == OCCUPIED, world.map == UNKNOWN
        rng = np.random.default_rng(0)
        for _ in range(8):
            pose = Pose(float(sc.start.x + rng.uniform(-4, 4)),
                        float(sc.start.y + rng.uniform(-4, 4)), 0.0)
            want = _visible_numpy(blocking, pose, FULL, sc.resolution, unknown)
            got = visible_cells(blocking, pose, FULL, sc.resolution, among=unknown)
            assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
            want = _visible_numpy(sc.occupancy, pose, Camera(), sc.resolution, None)
            got = visible_cells(sc.occupancy, pose, Camera(), sc.resolution)
            assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


# -- compute_features end to end ------------------------------------------------------------
def _observation(scene: str, moves: int) -> Observation:
    sc = load_scene(scene)
    motion = MotionModel(sc.width, sc.height, sc.resolution)
    world = World(sc, Camera(), motion)
    pose = sc.start
    world.view(pose)
    rng = np.random.default_rng(1)
    for _ in range(moves):  # a few random valid moves
        ang = float(rng.uniform(-math.pi, math.pi))
        target = Pose(pose.x + 3.0 * math.cos(ang), pose.y + 3.0 * math.sin(ang), ang)
        pose = motion.execute(world.map, pose, target).pose
        world.view(pose)
    ctx = PlanningContext(sc.width, sc.height, sc.resolution, Camera(), motion)
    m = world.map.copy()
    m.setflags(write=False)
    return Observation(m, pose, 1 + moves, ctx)


@pytest.mark.parametrize(("scene", "moves"), [("S1", 0), ("S3", 3)])
def test_candidates_match_the_motion_rules_and_the_reference_gains(scene: str,
                                                                   moves: int) -> None:
    obs = _observation(scene, moves)
    planner = make_planner("hqc", {"reference_ground": False})
    f = planner.step.features(obs)  # type: ignore[attr-defined]
    layout, tables = planner.step.layout, planner.step.tables  # type: ignore[attr-defined]
    steps = tables.step_table(layout)
    offsets = tables.offset_table(layout)
    headings = tables.heading_table(layout)
    assert len(f.candidates) == 4 * len(offsets) * len(steps)
    m, pose, ctx = obs.map, obs.pose, obs.context
    margin = planner.options.surrogate.features.margin  # type: ignore[attr-defined]
    blocking, unknown = m == OCCUPIED, m == UNKNOWN
    cut_short = 0
    for i, (x, y, gain, heading) in enumerate(f.candidates):
        ang = (0.0, math.pi / 2, math.pi, -math.pi / 2)[i // 16] + offsets[(i // 4) % 4]
        step = steps[i % 4]
        # the loop's own rules (bisection) put the robot within resolution / 8 of it
        ref = reachable_point(m, pose, (pose.x + step * math.cos(ang),
                                        pose.y + step * math.sin(ang)), ctx.motion,
                              margin=margin)
        assert math.hypot(x - ref[0], y - ref[1]) <= ctx.resolution / 8 + 1e-9
        cut_short += math.hypot(x - pose.x, y - pose.y) < step - 1e-9
        if (x, y) != (pose.x, pose.y):
            assert ctx.motion.segment_is_valid(m, (pose.x, pose.y), (x, y))
        # the gain: the sensor's visibility and the matrix wedge sums at that position
        vr, vc = visible_cells(blocking, Pose(x, y, 0.0), FULL, ctx.resolution)
        keep = unknown[vr, vc]
        vr, vc = vr[keep], vc[keep]
        g = fov_gains_reference((vc + 0.5) * ctx.resolution - x, (vr + 0.5) * ctx.resolution - y,
                                headings, ctx.camera, np.ones(vr.size))
        assert gain == float(g.max()) and heading == headings[int(np.argmax(g))]
    assert cut_short > 0  # some moves were cut short (the exact reach mattered)


def test_candidate_steps_use_the_exact_reach() -> None:
    from hqcnbv.planners.hqc.decode_tables import DecodeTables
    from hqcnbv.planners.hqc.features import FeatureOptions, compute_features
    from hqcnbv.quantum.encoding import QubitLayout

    m = np.full((40, 40), FREE, dtype=np.int8)
    m[:, 24:] = UNKNOWN  # x >= 6 unknown: east from (2, 5) the reach is exactly `limit`
    limit = 5.75 - 2.0  # [units]: the west edge of the first cell where the robot may not stand
    motion = MotionModel(10.0, 10.0, 0.25)
    ctx = PlanningContext(10.0, 10.0, 0.25, Camera(), motion)
    pose = Pose(2.0, 5.0, 0.0)
    tables = DecodeTables(steps=(limit - 0.004, limit + 0.004, 1.0, 2.0),
                          offsets=(0.0, 0.1, 0.2, 0.3))
    f = compute_features(m, pose, ctx, options=FeatureOptions(e_mode="candidates",
                                                              unknown_decay=None),
                         layout=QubitLayout(), tables=tables)
    (x0, y0, *_), (x1, y1, *_), (x2, y2, *_) = f.candidates[:3]
    assert (x0, y0) == (2.0 + tables.steps[0], 5.0)  # 0.004 short of the boundary: whole
    assert y1 == 5.0 and x1 == pytest.approx(2.0 + limit - 1.0, abs=1e-5)  # cut, margin 1
    assert x1 < 2.0 + limit - 1.0
    assert (x2, y2) == (3.0, 5.0)
    # the loop's bisection stops up to resolution / 8 short and may cut the first step
    bisect = motion.furthest_valid(m, (2.0, 5.0), (9.0, 5.0))[0] - 2.0
    assert limit - 0.25 / 8 <= bisect <= limit
