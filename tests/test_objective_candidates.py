"""Candidates of the objective formulation: paths the loop accepts, frontier pieces, the ring,
the lattice and the visibility cache (against a fresh trace)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hqcnbv.loop import ExplorationEnv
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners import make_planner
from hqcnbv.planners.frontier_clusters import find_frontiers
from hqcnbv.planners.gain import even_headings, heading_gains
from hqcnbv.planners.hqc.objective.candidates import (
    CandidateRules,
    candidate_set,
    lattice_cells,
    plan_path,
    ring_cells,
    split_frontier,
)
from hqcnbv.planners.hqc.objective.visibility import (
    VisibilityCache,
    view_gains_at,
)
from hqcnbv.planners.paths import reachable_distances
from hqcnbv.world import load_scene
from hqcnbv.world.grid import OCCUPIED, UNKNOWN

OBJECTIVE = {"formulation": "objective", "objective": {"solver": "exact"}}


def _observations(scene: str, n: int) -> list:
    """The observations of the first ``n`` planning steps of the exact control on ``scene``."""
    env = ExplorationEnv(load_scene(scene), max_views=n + 1)
    planner = make_planner("hqc", OBJECTIVE)
    obs, _ = env.reset(seed=0)
    planner.reset(env.context, env.planner_rng)
    out = [obs]
    while not env.done:
        obs = env.step(planner.plan(obs)).observation
        out.append(obs)
    return out


@pytest.mark.parametrize("scene", ["S3", "S4"])
def test_every_candidate_path_passes_the_loops_validation(scene: str) -> None:
    rules = CandidateRules(lattice_spacing=3.0)
    n_checked = 0
    n_detours = 0
    for obs in _observations(scene, 5)[::2]:
        m, ctx = np.asarray(obs.map), obs.context
        here = (obs.pose.x, obs.pose.y)
        cands = candidate_set(m, here, ctx, rules, n_keep=64, n_headings=16)
        assert 0 < len(cands.positions) <= 64
        for p in cands.positions:
            path = plan_path(m, p, cands.field, ctx.motion)
            assert path[0] == here and path[-1] == ((p.x, p.y) if p.kind != "current" else here)
            assert ctx.motion.path_is_valid(m, list(path))
            ex = ctx.motion.execute(m, obs.pose, obs.pose.__class__(p.x, p.y, 0.0),
                                    tuple(path[1:-1]))
            assert not ex.fallback
            assert math.isclose(ex.pose.x, p.x) and math.isclose(ex.pose.y, p.y)
            # the grid distance bounds the executed (string-pulled) path from above
            length = sum(math.dist(a, b) for a, b in zip(path[:-1], path[1:], strict=True))
            assert length <= p.distance + 1e-9
            n_checked += 1
            n_detours += len(path) > 2
    assert n_checked > 50 and n_detours > 0


def test_split_frontier_partitions_the_cells_into_blocks() -> None:
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[:, :20] = 0  # a 40-cell straight frontier at column 19
    (f,) = find_frontiers(m, 0.25)
    pieces = split_frontier(f, 2.0, 0.25)
    assert sorted(c for p in pieces for c in p.cells) == sorted(f.cells)
    assert [p.size for p in pieces] == [8] * 5
    for p in pieces:
        rows = [c[0] for c in p.cells]
        assert max(rows) - min(rows) < 8
        assert p.middle in p.cells
    assert split_frontier(f, None, 0.25) == [f]
    assert split_frontier(f, 100.0, 0.25) == [f]


def test_ring_and_lattice_cells_are_reachable_and_within_their_rules() -> None:
    m = np.zeros((80, 80), dtype=np.int8)
    m[:70, 50] = OCCUPIED  # a wall at x = 12.5 with a gap above y = 17.5
    motion = MotionModel(20.0, 20.0, 0.25)
    here = (6.125, 8.125)
    field = reachable_distances(m, here, motion)
    cells = ring_cells(field, here, (2.0, 5.0), 16, detour=1.5)
    assert len(cells) == 32  # open space: every bearing of both radii finds its cell
    for r, c in cells:
        assert field.reachable[r, c]
        x, y = field.centre(r, c)
        d = math.hypot(x - here[0], y - here[1])
        assert 1.5 < d < 5.6
        assert field.distance[r, c] <= 1.5 * 5.0 + 1e-9
    far = ring_cells(field, here, (8.0,), 16, detour=1.5)
    assert 0 < len(far) < 16  # the bearings behind the wall need too long a detour
    assert all(field.centre(r, c)[0] < 12.5 for r, c in far)
    lat = lattice_cells(field, 2.0, 6.0)
    assert lat and all(r % 8 == 4 and c % 8 == 4 for r, c in lat)
    assert all(field.distance[r, c] <= 6.0 + 1e-9 for r, c in lat)
    assert lattice_cells(field, None, None) == []


def test_visibility_cache_equals_a_fresh_trace_over_an_episode() -> None:
    cache = VisibilityCache()
    headings = even_headings(16)
    n_compared = 0
    for obs in _observations("S1", 8):
        m, ctx = np.asarray(obs.map), obs.context
        cache.update(m, ctx.resolution)
        blocking, unknown = m == OCCUPIED, m == UNKNOWN
        cands = candidate_set(m, (obs.pose.x, obs.pose.y), ctx, CandidateRules(),
                              n_keep=64, n_headings=16)
        for p in cands.positions[::3]:
            got = view_gains_at(m, p.x, p.y, headings, ctx.camera, ctx.resolution,
                                blocking=blocking, unknown=unknown, cache=cache)
            want = heading_gains(m, p.x, p.y, headings, ctx.camera, ctx.resolution)
            np.testing.assert_array_equal(got, want)
            n_compared += 1
    assert n_compared > 40 and cache.hits > 5


def test_visibility_cache_clears_on_a_map_that_is_no_successor() -> None:
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[:, :20] = 0
    cache = VisibilityCache()
    cache.update(m, 0.25)
    cache.visible(m, 2.0, 5.0, load_camera(), 0.25, blocking=m == OCCUPIED,
                  unknown=m == UNKNOWN)
    other = m.copy()
    other[5, 5] = OCCUPIED  # a known free cell turned occupied: not a later map of the same
    cache.update(other, 0.25)
    cache.visible(other, 2.0, 5.0, load_camera(), 0.25, blocking=other == OCCUPIED,
                  unknown=other == UNKNOWN)
    assert (cache.hits, cache.misses) == (0, 2)


def load_camera():  # type: ignore[no-untyped-def]
    from hqcnbv.sensor.camera import Camera

    return Camera()
