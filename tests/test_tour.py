"""The ``tour`` planner: incremental frontier information, the open ATSP, refinement, the
done rule, the planner contract and the command line."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hqcnbv.cli.main import main
from hqcnbv.errors import ConfigError
from hqcnbv.experiments.scenes import resolve_scene
from hqcnbv.foundation.io import strip_timing
from hqcnbv.loop import explore
from hqcnbv.loop.env import ExplorationEnv
from hqcnbv.motion import MotionModel
from hqcnbv.planners import Observation, PlanningContext, make_planner
from hqcnbv.planners.tour import TourOptions, TourPlanner
from hqcnbv.planners.tour.atsp import held_karp, routing_tour, solve_open_atsp, tour_cost
from hqcnbv.planners.tour.clusters import ClusterSet, full_clusters
from hqcnbv.planners.tour.info import FrontierInfo, full_info
from hqcnbv.planners.tour.refine import Candidate, refine
from hqcnbv.sensor import Camera
from hqcnbv.testing import check_planner
from hqcnbv.world import FREE, OCCUPIED, UNKNOWN, Pose

RES = 0.25
TUNING = Path(__file__).parents[1] / "benchmarks" / "tuning_scenes"


def _context(shape: tuple[int, int]) -> PlanningContext:
    w, h = shape[1] * RES, shape[0] * RES
    return PlanningContext(w, h, RES, Camera(), MotionModel(w, h, RES, clearance=0.25))


def _obs(m: np.ndarray, pose: Pose) -> Observation:
    m = m.copy()
    m.setflags(write=False)
    return Observation(m, pose, 1, _context(m.shape))


def _same(inc: list, ref: list) -> bool:
    """Incremental entries equal the reference ones, cluster for cluster."""
    if len(inc) != len(ref):
        return False
    return all(a.cell_set() == b.cell_set() and va.equals(vb)
               for (a, va), (b, vb) in zip(inc, ref, strict=True))


# --- the frontier information structure ---------------------------------------------------

@pytest.mark.parametrize("gain,wall_prior", [("side", False), ("view", False), ("view", True)])
def test_incremental_structure_equals_full_recompute_along_an_episode(gain: str,
                                                                      wall_prior: bool) -> None:
    scene = resolve_scene(str(TUNING / "T2.yaml"))
    env = ExplorationEnv(scene, max_views=14 if gain == "side" else 8, stall_views=None)
    obs, _ = env.reset(seed=0)
    walker = make_planner("greedy")
    walker.reset(env.context, env.planner_rng)
    opts = TourOptions(gain=gain, wall_prior=wall_prior)
    info = FrontierInfo(env.context, opts)
    n_kept = 0
    while not env.done:
        stats = info.update(obs.map)
        n_kept += stats.n_clusters - len(stats.added)
        inc = [(c, v) for _, c, v in info.entries()]
        assert _same(inc, full_info(obs.map, env.context, opts))
        obs = env.step(walker.plan(obs)).observation
    assert n_kept > 0  # the episode did keep clusters across views


def test_incremental_structure_equals_full_recompute_with_unseen_cells() -> None:
    # the planner's own walk, whose unseen cells (drop_unseen) stop counting as they appear
    scene = resolve_scene(str(TUNING / "T3.yaml"))
    env = ExplorationEnv(scene, max_views=10, stall_views=None)
    obs, _ = env.reset(seed=0)
    walker = TourPlanner()
    walker.reset(env.context, env.planner_rng)
    info = FrontierInfo(env.context, walker.options)
    n_unseen = 0
    while not env.done:
        prop = walker.plan(obs)
        unseen = walker.unseen
        n_unseen = max(n_unseen, int(np.count_nonzero(unseen)))
        info.update(obs.map, unseen)
        inc = [(c, v) for _, c, v in info.entries()]
        assert _same(inc, full_info(obs.map, env.context, walker.options, unseen))
        obs = env.step(prop).observation
    assert n_unseen > 0


@pytest.mark.parametrize("wall_prior", [False, True])
def test_gain_memo_equals_fresh_traces_along_an_episode(wall_prior: bool) -> None:
    from hqcnbv.planners.gain import even_headings
    from hqcnbv.planners.geometry import dilate8, traversable_mask
    from hqcnbv.planners.tour.gainmemo import GainMemo
    from hqcnbv.planners.tour.gains import position_gains

    scene = resolve_scene(str(TUNING / "T1.yaml"))
    env = ExplorationEnv(scene, max_views=12, stall_views=None)
    obs, _ = env.reset(seed=0)
    walker = make_planner("greedy")
    walker.reset(env.context, env.planner_rng)
    ctx, th = env.context, even_headings(16)
    memo = GainMemo(ctx.camera, ctx.resolution, th)
    rng = np.random.default_rng(0)
    n_refreshed = 0
    while not env.done:
        m = obs.map
        blocking, unknown = m == OCCUPIED, m == UNKNOWN
        if wall_prior:
            blocking = blocking | (unknown & dilate8(blocking))
        memo.update(blocking, unknown)
        n_refreshed += len(memo._stale)
        trav = np.argwhere(traversable_mask(m, ctx.motion))
        kept = list(memo._gains)
        cells = [tuple(map(int, trav[i])) for i in rng.choice(len(trav), 20, replace=False)]
        cells += [kept[i] for i in rng.permutation(len(kept))[:len(kept) // 2]]
        got = np.array(memo.gains(cells))
        xs = np.array([(c + 0.5) * RES for _, c in cells])
        ys = np.array([(r + 0.5) * RES for r, _ in cells])
        assert np.array_equal(got, position_gains(blocking, unknown, xs, ys, th, ctx.camera,
                                                  RES))
        obs = env.step(walker.plan(obs)).observation
    assert n_refreshed > 0 or wall_prior  # kept positions were brought up to date


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n_steps=st.integers(1, 6))
def test_incremental_clusters_equal_full_labelling_on_random_reveals(seed: int,
                                                                     n_steps: int) -> None:
    rng = np.random.default_rng(seed)
    truth = np.where(rng.random((20, 24)) < 0.2, OCCUPIED, FREE).astype(np.int8)
    m = np.full(truth.shape, UNKNOWN, dtype=np.int8)
    clusters = ClusterSet(RES, split_radius=1.0)
    clusters.update(m)
    for _ in range(n_steps):
        r, c = rng.integers(0, 20), rng.integers(0, 24)
        h, w = rng.integers(1, 9, size=2)
        m[r:r + h, c:c + w] = truth[r:r + h, c:c + w]
        clusters.update(m)
        inc = sorted(cl.cell_set() for _, cl in clusters.ordered())
        ref = sorted(cl.cell_set() for cl in full_clusters(m, RES, 1.0))
        assert inc == ref
        for _, cl in clusters.ordered():
            assert cl.extent <= 1.0 + 1e-9 or cl.size == 1


def test_clusters_cover_exactly_the_frontier_cells_and_are_split() -> None:
    from hqcnbv.planners.frontier_clusters import find_frontiers

    m = np.full((8, 60), UNKNOWN, dtype=np.int8)
    m[:, :30] = FREE  # one long straight frontier at column 29
    cls = full_clusters(m, RES, split_radius=0.5)
    cells = set().union(*(c.cell_set() for c in cls))
    assert cells == set(find_frontiers(m, RES)[0].cells)
    assert len(cls) > 1 and all(c.extent <= 0.5 + 1e-9 for c in cls)


# --- the open ATSP ------------------------------------------------------------------------

def _brute(c: np.ndarray) -> float:
    n = c.shape[0] - 1
    return min(tour_cost(c, o) for o in itertools.permutations(range(1, n + 1)))


@pytest.mark.parametrize("n", [0, 1, 2, 3, 5, 7])
def test_held_karp_equals_brute_force(n: int) -> None:
    rng = np.random.default_rng(n)
    for _ in range(15):
        c = rng.random((n + 1, n + 1)) * 10
        sol = held_karp(c)
        assert sorted(sol.order) == list(range(1, n + 1))
        assert sol.cost == pytest.approx(tour_cost(c, sol.order), abs=1e-12)
        assert sol.cost == pytest.approx(_brute(c), abs=1e-9)


@pytest.mark.parametrize("n", [2, 4, 6, 7])
def test_routing_solver_finds_the_brute_force_optimum_on_small_instances(n: int) -> None:
    rng = np.random.default_rng(100 + n)
    for _ in range(8):
        pts = rng.random((n + 1, 2)) * 20  # metric instances with an asymmetric turn term
        c = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
        c = c + rng.random((n + 1, n + 1))
        sol = routing_tour(c, solution_limit=50)
        assert sorted(sol.order) == list(range(1, n + 1))
        assert sol.cost == pytest.approx(_brute(c), abs=2e-3 * n)


def test_solver_dispatch_and_determinism() -> None:
    rng = np.random.default_rng(5)
    c = rng.random((13, 13)) * 10
    assert solve_open_atsp(c, exact_max=12, solution_limit=5).solver == "exact"
    a = solve_open_atsp(c, exact_max=4, solution_limit=20)
    b = solve_open_atsp(c, exact_max=4, solution_limit=20)
    assert a.solver == "routing" and a == b
    with pytest.raises(ConfigError):
        held_karp(np.full((3, 3), np.inf))


def test_refinement_equals_brute_force_over_the_layers() -> None:
    rng = np.random.default_rng(3)
    pos = {}

    def cand(i: int) -> Candidate:
        pos[(i, 0)] = rng.random(2) * 10
        return Candidate((i, 0), 0, float(rng.uniform(-math.pi, math.pi)), int(rng.integers(1, 50)))

    layers = [[cand(3 * l + k) for k in range(3)] for l in range(3)]
    closing = cand(99)

    def dist(a: Candidate, b: Candidate) -> float:
        return float(np.hypot(*(pos[a.cell] - pos[b.cell])))

    def robot(a: Candidate) -> float:
        return float(np.hypot(*pos[a.cell]))

    from hqcnbv.planners.tour.costs import turn

    def brute() -> float:
        best = math.inf
        for pick in itertools.product(*layers):
            v = robot(pick[0]) + 0.7 * turn(0.3, pick[0].theta) - 0.05 * pick[0].gain
            for a, b in itertools.pairwise(pick):
                v += dist(a, b) + 0.7 * turn(a.theta, b.theta) - 0.05 * b.gain
            v += dist(pick[-1], closing) + 0.7 * turn(pick[-1].theta, closing.theta)
            best = min(best, v)
        return best

    choice, cost = refine(layers, closing, from_robot=robot, robot_theta=0.3, between=dist,
                          turn_weight=0.7, gain_weight=0.05)
    assert cost == pytest.approx(brute(), abs=1e-9)
    assert len(choice) == 3


# --- the done rule ------------------------------------------------------------------------

def _room(unknown_pocket: bool) -> np.ndarray:
    m = np.full((32, 32), FREE, dtype=np.int8)
    m[0, :] = m[-1, :] = m[:, 0] = m[:, -1] = OCCUPIED
    if unknown_pocket:
        m[14:17, 28:31] = UNKNOWN  # a small pocket: its gain is far below the threshold
    return m


def test_no_early_stop_below_the_gain_threshold() -> None:
    m = _room(True)
    p = TourPlanner(TourOptions(gain_threshold=500))
    p.reset(_context(m.shape), np.random.default_rng(0))
    prop = p.plan(_obs(m, Pose(2.0, 2.0, 0.0)))
    assert not prop.done
    assert prop.diagnostics["stage"] in ("positive", "approach")
    assert prop.diagnostics["gain"] > 0


@pytest.mark.parametrize("weight", [0.0, 0.05, 1.0])
def test_start_gain_weight_rewards_the_tours_first_cluster(weight: float) -> None:
    from hqcnbv.planners.gridgraph import cell_graph
    from hqcnbv.planners.paths import reachable_distances
    from hqcnbv.planners.tour.planner import _Targets

    m = _room(False)
    p = TourPlanner(TourOptions(start_gain_weight=weight))
    p.reset(_context(m.shape), np.random.default_rng(0))
    motion = _context(m.shape).motion
    graph = cell_graph(m, motion)
    field = reachable_distances(m, (2.0, 2.0), motion, graph=graph)
    # near and poor, then two far and rich ones: without the reward the tour starts nearby
    cells, gains = [(8, 8), (8, 24), (24, 24), (24, 8)], [100, 400, 350, 120]
    targets = _Targets(list(range(4)), [[Candidate(c, 0, 0.0, g)] for c, g in
                                        zip(cells, gains, strict=True)], "threshold")
    order, diag = p._tour(m, graph, field, 0.0, targets)
    # the reference: every order, path and turn cost minus the reward of the first cluster
    assert p._cache is not None
    robot = [float(field.distance[c]) for c in cells]

    def cost(o: tuple[int, ...]) -> float:
        total = robot[o[0]] - weight * gains[o[0]]
        for a, b in itertools.pairwise(o):
            total += p._cache.distance(cells[a], cells[b])
        return total

    best = min(itertools.permutations(range(4)), key=cost)
    assert cost(tuple(order)) == pytest.approx(cost(best))
    assert diag["tour_cost"] == pytest.approx(cost(tuple(order)) + weight * gains[order[0]])
    if weight in (0.0, 1.0):  # pure travel starts nearby; a large reward at the richest
        assert order[0] == (0 if weight == 0.0 else 1)


def test_done_only_when_nothing_is_left() -> None:
    m = _room(False)
    p = TourPlanner()
    p.reset(_context(m.shape), np.random.default_rng(0))
    prop = p.plan(_obs(m, Pose(2.0, 2.0, 0.0)))
    assert prop.done and "no reachable frontier" in prop.diagnostics["reason"]


def test_episode_ends_done_only_with_no_positive_gain_frontier_left() -> None:
    from hqcnbv.loop.explore import replay
    from hqcnbv.planners.frontier_clusters import find_frontiers, frontier_approaches
    from hqcnbv.planners.gain import even_headings, heading_gains
    from hqcnbv.planners.paths import reachable_distances
    from hqcnbv.world.scenemodel import Scene

    # a sealed box in the middle: its inside is free but never seen, so coverage stays below
    # 1 and only the planner can end the episode
    scene = Scene.from_dict({
        "name": "sealed", "size": [10.0, 8.0], "resolution": RES, "start": [1.5, 1.5, 0.0],
        "obstacles": [{"rect": [4.0, 3.0, 7.0, 3.5]}, {"rect": [4.0, 5.0, 7.0, 5.5]},
                      {"rect": [4.0, 3.0, 4.5, 5.5]}, {"rect": [6.5, 3.0, 7.0, 5.5]}]})
    planner = TourPlanner()
    ep = explore(scene, planner, max_views=150, coverage_target=1.0, stall_views=None, seed=0)
    assert ep.terminated_by == "planner_done"
    assert ep.views[-1].coverage < 1.0
    world = replay(scene, ep)[-1]  # the map the planner said done on
    m, motion, last = world.map, world.motion, ep.views[-1]
    field = reachable_distances(m, (last.x, last.y), motion)
    th = even_headings(planner.options.n_headings)
    for a in frontier_approaches(find_frontiers(m, RES), field, m,
                                 snap_distance=motion.radius + 2 * RES):
        if a is None:
            continue
        g = heading_gains(m, a.point[0], a.point[1], th, world.camera, RES)
        for k in np.flatnonzero(g > 0):  # positive gain only where a view realised none
            assert (*a.goal, int(k)) in planner.tabu
    # and everything outside the box was seen (its inside: 8 x 6 free cells)
    n_free = int(np.count_nonzero(~scene.occupancy))
    assert last.coverage >= (n_free - 48) / n_free - 1e-9


# --- the planner contract, determinism, options and the command line ----------------------

def test_conformance() -> None:
    check_planner("tour")
    check_planner(lambda: TourPlanner(TourOptions(exact_max=1, gain="side")), scenes=("S2",))


def test_same_seed_same_episode_with_the_routing_solver() -> None:
    scene = resolve_scene(str(TUNING / "T1.yaml"))
    eps = [explore(scene, TourPlanner(TourOptions(exact_max=2)), max_views=12, seed=4)
           for _ in range(2)]
    assert strip_timing(eps[0].to_dict()) == strip_timing(eps[1].to_dict())
    assert any(v.diagnostics.get("tour_solver") == "routing" for v in eps[0].views[1:])


@pytest.mark.parametrize("bad", [{"gain_threshold": 0}, {"exact_max": 17}, {"gain": "x"},
                                 {"sample_radii": []}, {"turn_weight": -1.0},
                                 {"relative_threshold": 1.5}, {"start_gain_weight": -0.1}])
def test_bad_options_are_refused(bad: dict) -> None:
    with pytest.raises(ConfigError):
        TourOptions.from_dict(bad)


def test_cli_run_explores_a_tuning_scene(tmp_path: Path) -> None:
    out = tmp_path / "t3"
    assert main(["run", "--scene", str(TUNING / "T3.yaml"), "--planner", "tour", "--seed", "0",
                 "--max-views", "40", "--out", str(out)]) == 0
    ep = json.loads((out / "episode.json").read_text())
    assert ep["planner"]["name"] == "tour"
    assert ep["terminated_by"] == "coverage"
