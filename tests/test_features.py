"""Map features on hand-made maps, against hand-computed values and a brute-force reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.geometry import traversable_mask
from hqcnbv.planners.hqc.decode_tables import DecodeTables
from hqcnbv.planners.hqc.features import (
    FeatureOptions,
    Features,
    compute_features,
    geodesic_to_frontier,
    sector_masks,
)
from hqcnbv.planners.hqc.moves import reachable_point
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.grid import FREE, OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

RES = 1.0
N = 11  # 11 x 11 cells of 1 unit; the centre cell (5, 5) has its centre at (5.5, 5.5)
CENTRE = Pose(5.5, 5.5, 0.0)


def ctx(n: int = N, rng: float = 8.0) -> PlanningContext:
    return PlanningContext(float(n), float(n), RES, Camera(range=rng),
                           MotionModel(float(n), float(n), RES))


def free_map(n: int = N) -> np.ndarray:
    return np.full((n, n), FREE, dtype=np.int8)


DENSITY = dict(e_mode="density", relative=False, target="mean_bearing")
ALL = FeatureOptions(weighting="all", normalise="in_area", radius=3.0, adaptive_radius=False,
                     **DENSITY)


def test_sector_masks_half_open_boundaries() -> None:
    deg = np.radians([0.0, 44.999, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0, -45.0])
    m = sector_masks(deg)
    card = ["".join(k for k in ("E", "N", "W", "S") if m[k][i]) for i in range(deg.size)]
    diag = ["".join(k for k in ("NE", "NW", "SW", "SE") if m[k][i]) for i in range(deg.size)]
    assert card == ["E", "E", "N", "N", "W", "W", "S", "S", "E", "E"]
    assert diag == ["NE", "NE", "NE", "NW", "NW", "SW", "SW", "SE", "SE", "SE"]


def test_single_unknown_cell_east() -> None:
    m = free_map()
    m[5, 7] = UNKNOWN  # centre (7.5, 5.5): 2 units due east
    f = compute_features(m, CENTRE, ctx(), options=ALL)
    n_disc = sum(1 for r in range(N) for c in range(N)
                 if (c - 5) ** 2 + (r - 5) ** 2 <= 9)  # 29 cells within radius 3
    assert n_disc == 29
    # E sector of the radius-3 disc: bearings in [-45, 45): hand count = 7 cells (excl. centre)
    assert f.e_E == pytest.approx(1 / 7)
    assert f.e_N == f.e_W == f.e_S == 0.0
    # diagonal: bearing 0 lies in NE = [0, 90) which holds 7 cells too
    assert f.e_NE == pytest.approx(1 / 7) and f.e_SE == 0.0
    assert f.rho == pytest.approx(1 / 29)
    assert f.D == pytest.approx(0.0, abs=1e-12)
    assert f.target_angle == pytest.approx(0.0)
    assert f.b == (-1, -1, -1, -1)  # heading 0 is orientation value 0
    assert f.n_unknown == 1
    assert f.frontier


def test_two_cells_dispersion_and_target_bits() -> None:
    m = free_map()
    m[5, 7] = UNKNOWN  # east
    m[7, 5] = UNKNOWN  # north
    f = compute_features(m, CENTRE, ctx(), options=ALL)
    assert f.D == pytest.approx(1 - math.sqrt(2) / 2)
    assert f.target_angle == pytest.approx(math.pi / 4)
    # pi/4 is heading value 2 of 16 -> bits (0, 0, 1, 0) -> b = (-1, -1, +1, -1)
    assert f.b == (-1, -1, 1, -1)


def test_everything_unknown_is_uniform() -> None:
    m = np.full((N, N), UNKNOWN, dtype=np.int8)
    m[5, 5] = FREE
    f = compute_features(m, CENTRE, ctx(), options=ALL)
    for k in ("E", "N", "W", "S", "NE", "NW", "SW", "SE"):
        assert f.e(k) == pytest.approx(1.0)
    assert f.rho == pytest.approx(28 / 29)
    assert f.D == pytest.approx(1.0)  # symmetric: the mean unit vector is zero
    assert f.c == pytest.approx(1 / N**2)


def test_west_half_unknown_densities() -> None:
    m = free_map()
    m[:, :5] = UNKNOWN
    f = compute_features(m, CENTRE, ctx(), options=ALL)
    assert f.e_W == 1.0 and f.e_E == 0.0
    # N sector [45, 135) of the r=3 disc: offsets (dcol, drow) = (0,1), (1,1), (-1,2), (0,2),
    # (1,2), (2,2), (0,3) -- 7 cells (135 degrees belongs to W); west of the centre: (-1, 2).
    # S sector [225, 315) holds (-1,-1), (0,-1), (-2,-2), (-1,-2), (0,-2), (1,-2), (0,-3)
    # (225 degrees belongs to S, 315 to E); west of the centre: 3 of them
    assert f.e_N == pytest.approx(1 / 7) and f.e_S == pytest.approx(3 / 7)
    # NW = [90, 180) holds the 3 free cells due north (90 degrees) of its 7; SW = [180, 270)
    assert f.e_NW == pytest.approx(4 / 7) and f.e_SW == 1.0 and f.e_NE == 0.0
    assert f.target_angle == pytest.approx(-math.pi)  # wrapped into [-pi, pi)
    assert f.b == (1, -1, -1, -1)  # heading pi is value 8


def test_known_wall_hides_unknown_only_when_visible_weighting() -> None:
    m = free_map()
    m[5, 7] = OCCUPIED
    m[5, 8] = UNKNOWN  # directly behind the wall
    vis = compute_features(m, CENTRE, ctx(), options=FeatureOptions(
        radius=3.0, adaptive_radius=False, normalise="in_area", **DENSITY))
    allw = compute_features(m, CENTRE, ctx(), options=ALL)
    assert vis.n_unknown == 0 and vis.e_E == 0.0
    assert allw.n_unknown == 1 and allw.e_E == pytest.approx(1 / 7)


def test_adaptive_radius_doubles_until_unknown_found() -> None:
    m = free_map(40)
    m[5, 30] = UNKNOWN  # 25 units east of (5.5, 5.5)
    c40 = ctx(40)
    fixed = compute_features(m, CENTRE, c40, options=FeatureOptions(adaptive_radius=False,
                                                                    **DENSITY))
    grown = compute_features(m, CENTRE, c40, options=FeatureOptions(**DENSITY))
    assert fixed.n_unknown == 0 and fixed.radius == 8.0
    assert grown.n_unknown == 1 and grown.radius == 32.0  # 8 -> 16 -> 32
    assert grown.target_angle == pytest.approx(0.0)


def test_sector_area_normalisation_and_relative() -> None:
    m = free_map()
    m[5, 7] = UNKNOWN
    f = compute_features(m, CENTRE, ctx(), options=FeatureOptions(
        radius=3.0, adaptive_radius=False, weighting="all", **DENSITY))
    assert f.e_E == pytest.approx(1 / (math.pi * 9 / 4))
    r = compute_features(m, CENTRE, ctx(), options=FeatureOptions(
        radius=3.0, adaptive_radius=False, weighting="all", **{**DENSITY, "relative": True}))
    assert r.e_E == 1.0 and r.e_NE == 1.0 and r.e_N == 0.0


def test_d_obs_nearest_obstacle_or_border() -> None:
    m = free_map()
    m[5, 8] = OCCUPIED  # centre (8.5, 5.5): 3 units away
    f = compute_features(m, CENTRE, ctx(), options=ALL)
    assert f.d_obs == pytest.approx(3.0) and f.d_max == 8.0
    assert f.proximity == pytest.approx(3 / 8)
    near_border = compute_features(m, Pose(1.25, 5.5, 0.0), ctx(), options=ALL)
    assert near_border.d_obs == pytest.approx(1.25)
    far = compute_features(free_map(40), Pose(20.0, 20.0, 0.0), ctx(40), options=ALL)
    assert far.proximity == 1.0  # clipped


def test_coverage_estimates() -> None:
    m = np.full((N, N), UNKNOWN, dtype=np.int8)
    m[:2, :] = FREE
    m[2, :] = OCCUPIED
    f = compute_features(m, CENTRE, ctx(), options=ALL)
    assert f.c == pytest.approx(33 / 121)
    g = compute_features(m, CENTRE, ctx(), options=FeatureOptions(coverage="known_free",
                                                                  radius=3.0, **DENSITY))
    assert g.c == pytest.approx(22 / 110)


def test_best_gain_target_looks_at_unknown() -> None:
    m = free_map()
    m[:, :3] = UNKNOWN  # far west strip
    f = compute_features(m, CENTRE, ctx(), options=FeatureOptions(e_mode="density",
                                                                  target="best_gain"))
    assert abs(abs(f.target_angle) - math.pi) < 1e-9


def brute_e(m: np.ndarray, pose: Pose, radius: float) -> dict[str, float]:
    """Per-cell loop in degrees: counted unknown / in-area sector cells (weighting 'all')."""
    card = {"E": (-45, 45), "N": (45, 135), "W": (135, 225), "S": (225, 315)}
    diag = {"NE": (0, 90), "NW": (90, 180), "SW": (180, 270), "SE": (270, 360)}
    num = dict.fromkeys([*card, *diag], 0)
    den = dict.fromkeys([*card, *diag], 0)
    for r in range(m.shape[0]):
        for c in range(m.shape[1]):
            dx, dy = (c + 0.5) * RES - pose.x, (r + 0.5) * RES - pose.y
            d = math.hypot(dx, dy)
            if d > radius + 1e-9 or d < 1e-12:
                continue
            a = math.degrees(math.atan2(dy, dx)) % 360.0
            for k, (lo, hi) in card.items():
                aa = a if k != "E" else (a + 45) % 360 - 45
                if lo <= aa < hi:
                    den[k] += 1
                    num[k] += int(m[r, c] == UNKNOWN)
            for k, (lo, hi) in diag.items():
                if lo <= a < hi:
                    den[k] += 1
                    num[k] += int(m[r, c] == UNKNOWN)
    return {k: num[k] / max(den[k], 1) for k in num}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_maps_match_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    m = rng.choice(np.array([UNKNOWN, FREE], dtype=np.int8), size=(N, N))
    pose = Pose(float(rng.uniform(2, 9)), float(rng.uniform(2, 9)), 0.0)
    f = compute_features(m, pose, ctx(), options=FeatureOptions(
        weighting="all", normalise="in_area", radius=4.0, adaptive_radius=False, **DENSITY))
    ref = brute_e(m, pose, 4.0)
    for k, v in ref.items():
        assert f.e(k) == pytest.approx(v), k


def test_frontier_detection() -> None:
    # the baselines' rule (planners.geometry): a known-free cell with an unknown 4-neighbour
    m = np.full((5, 5), OCCUPIED, dtype=np.int8)
    m[2, 2] = FREE
    c = ctx(5)
    assert not compute_features(m, Pose(2.5, 2.5, 0.0), c, options=ALL).frontier
    m[0, 0] = UNKNOWN  # not adjacent to the free cell
    assert not compute_features(m, Pose(2.5, 2.5, 0.0), c, options=ALL).frontier
    m[1, 1] = UNKNOWN  # diagonal neighbour only
    assert not compute_features(m, Pose(2.5, 2.5, 0.0), c, options=ALL).frontier
    m[1, 2] = UNKNOWN  # 4-neighbour
    assert compute_features(m, Pose(2.5, 2.5, 0.0), c, options=ALL).frontier


def test_options_validated_and_roundtrip() -> None:
    with pytest.raises(ConfigError) as e:
        FeatureOptions(weighting="nope")
    assert e.value.field == "weighting"
    with pytest.raises(ConfigError):
        FeatureOptions(radius=-1.0)
    o = FeatureOptions(radius=5.0, target="centroid")
    assert FeatureOptions.from_dict(o.to_dict()) == o
    m = free_map()
    m[5, 7] = UNKNOWN
    f = compute_features(m, CENTRE, ctx(), options=ALL, layout=QubitLayout(),
                         tables=DecodeTables())
    assert Features.from_dict(f.to_dict()) == f


# -- e_mode="reachable" -------------------------------------------------------------------
def corridor_map() -> np.ndarray:
    """40 x 40 cells of 0.25: a known-free corridor along row band 18..21, unknown elsewhere,
    the corridor open to unknown space at its east end only."""
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[18:22, 4:30] = FREE
    m[17, 4:30] = OCCUPIED
    m[22, 4:30] = OCCUPIED
    m[17:23, 3] = OCCUPIED
    return m


def q_ctx() -> PlanningContext:
    return PlanningContext(10.0, 10.0, 0.25, Camera(range=8.0), MotionModel(10.0, 10.0, 0.25))


def test_reachable_point_follows_motion_rules_with_margin() -> None:
    m = corridor_map()
    c = q_ctx()
    pose = Pose(2.0, 5.0, 0.0)  # cell (20, 8), inside the corridor
    # east: free up to x = 7.5 (col 30 unknown): the move is cut and backed off by 1 unit
    end = reachable_point(m, pose, (9.0, 5.0), c.motion, margin=1.0)
    raw = reachable_point(m, pose, (9.0, 5.0), c.motion, margin=0.0)
    assert raw[0] == pytest.approx(c.motion.furthest_valid(m, (2.0, 5.0), (9.0, 5.0))[0])
    assert end[0] == pytest.approx(raw[0] - 1.0) and end[1] == 5.0
    # a valid move is not changed
    assert reachable_point(m, pose, (4.0, 5.0), c.motion, margin=1.0) == (4.0, 5.0)
    # north hits the wall at once: the robot stays
    assert reachable_point(m, pose, (2.0, 9.0), c.motion, margin=1.0) == (2.0, 5.0)


def test_reachable_mode_prefers_the_open_end() -> None:
    m = corridor_map()
    f = compute_features(m, Pose(2.0, 5.0, math.pi), q_ctx(),
                         options=FeatureOptions(unknown_decay=None))
    assert f.source == "view_gain"
    assert f.e_E == 1.0 and max(f.e_N, f.e_W, f.e_S) < 1.0  # relative: the best is 1
    assert f.anticipated[0][0] > 2.0  # the E probe moved east
    assert f.anticipated[1] == (2.0, 5.0)  # the N probe could not move
    assert abs(f.target_angle) < math.pi / 2 + 1e-9  # looks towards the open east end


def test_unknown_decay_discounts_deep_unknown() -> None:
    m = corridor_map()
    pose = Pose(2.0, 5.0, math.pi)
    raw = compute_features(m, pose, q_ctx(), options=FeatureOptions(unknown_decay=None,
                                                                    relative=False))
    dec = compute_features(m, pose, q_ctx(), options=FeatureOptions(unknown_decay=0.5,
                                                                    relative=False))
    assert 0.0 < dec.e_E < raw.e_E


def test_geodesic_fallback_when_nothing_is_visible() -> None:
    # a known-free L-shaped corridor whose only unknown space is round the corner
    m = np.full((40, 40), OCCUPIED, dtype=np.int8)
    m[4:8, 4:36] = FREE  # horizontal leg, rows 4..7
    m[4:36, 32:36] = FREE  # vertical leg, cols 32..35
    m[36:39, 32:36] = UNKNOWN  # unknown at the top of the vertical leg
    m[:, :2] = OCCUPIED
    pose = Pose(2.0 + 0.25 * 4, 1.5, 0.0)  # (x=3, y=1.5): west end of the horizontal leg
    opts = FeatureOptions(unknown_decay=None, probe_step=2.0)
    c = PlanningContext(10.0, 10.0, 0.25, Camera(range=3.0), MotionModel(10.0, 10.0, 0.25))
    f = compute_features(m, pose, c, options=opts)
    assert f.source == "geodesic"
    assert f.e_E == 1.0 and f.e_W == 0.0  # east shortens the way to the frontier


def test_standable_erodes_by_clearance() -> None:
    m = np.full((7, 7), FREE, dtype=np.int8)
    m[3, 3] = UNKNOWN
    # clearance of one cell: the 4-neighbours must be free
    st = traversable_mask(m, MotionModel(7 * 0.25, 7 * 0.25, 0.25, clearance=0.25))
    assert not st[3, 3] and not st[2, 3] and not st[3, 4]
    assert st[2, 2]  # diagonal neighbour (distance 0.354 > 0.25) is still standable
    assert not st[0, 3]  # border cells: outside the grid is not free
    g = geodesic_to_frontier(m, st)
    # targets: standable cells within 2 cells (clearance + 1) of the unknown cell
    assert g[2, 2] == 0.0 and g[1, 3] == 0.0 and g[1, 1] == 0.0
    assert g[0, 0] == np.inf  # not standable (border)
    m2 = np.full((3, 12), FREE, dtype=np.int8)
    m2[1, 11] = UNKNOWN
    g2 = geodesic_to_frontier(m2, traversable_mask(m2, MotionModel(3.0, 0.75, 0.25)), reach=2)
    # standable: row 1, cols 1..9 (col 10 touches the unknown cell); target: col 9
    assert list(g2[1, 1:10]) == [8.0, 7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0, 0.0]
    assert g2[1, 10] == np.inf
