"""The ``hqc`` planner's objective formulation: the switch and its defaults, the controls, the
readouts, the circuit solver's diagnostics, warm start, QAOA, the engines, conformance, and
no stalling while a reachable frontier exists."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.loop import ExplorationEnv, explore
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners import Observation, PlanningContext, make_planner
from hqcnbv.planners.frontier_clusters import find_frontiers
from hqcnbv.planners.gain import visible_unknown
from hqcnbv.planners.hqc import HQCOptions, SurrogateOptions
from hqcnbv.planners.hqc.objective.candidates import CandidateRules, candidate_set
from hqcnbv.planners.hqc.objective.cost import CostWeights, build_cost
from hqcnbv.planners.hqc.objective.solve import solve_exact, solve_random_shots
from hqcnbv.planners.hqc.objective.step import TIMING_KEYS
from hqcnbv.planners.hqc.objective.visibility import (
    shadow_bin,
    view_gains_at,
)
from hqcnbv.planners.paths import reachable_distances
from hqcnbv.quantum.readout import read_out
from hqcnbv.sensor.camera import Camera
from hqcnbv.testing import check_planner
from hqcnbv.world import Pose, load_scene
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.scenemodel import scene_from_dict

FAST = {"formulation": "objective", "iterations": 5, "shots": 64}


def _objective(**objective: object) -> dict[str, object]:
    return {"formulation": "objective", "objective": objective}


def test_the_switch_keeps_the_surrogate_default_and_resolves_the_objectives() -> None:
    s = HQCOptions()
    assert (s.formulation, s.optimizer, s.iterations, s.readout) == (
        "surrogate", "adaptive-spsa", 150, "majority")
    o = HQCOptions(formulation="objective")
    assert (o.optimizer, o.iterations, o.readout, o.objective.cvar_alpha) == (
        "adam-adjoint", 30, "lowest", 0.05)
    a = HQCOptions(formulation="objective", engine="aer")
    assert (a.optimizer, a.iterations) == ("adaptive-spsa", 167)
    assert HQCOptions(formulation="objective", optimizer="cobyla").iterations == 167
    for opts in (o, a, HQCOptions(**_objective(solver="exact", lambda_m=0.3))):
        assert HQCOptions.from_dict(opts.to_dict()) == opts
    with pytest.raises(ConfigError, match="readout"):
        HQCOptions(readout="lowest")
    with pytest.raises(ConfigError, match="ansatz"):
        HQCOptions(ansatz="QAOA")
    with pytest.raises(ConfigError, match="objective.solver"):
        HQCOptions(formulation="objective", optimizer="exact")
    with pytest.raises(ConfigError, match="adjoint gradients"):
        HQCOptions(formulation="objective", engine="aer", optimizer="adam-adjoint")
    with pytest.raises(ConfigError, match="solver"):
        HQCOptions(**_objective(solver="greedy"))
    with pytest.raises(ConfigError, match="cvar_final_alpha"):
        HQCOptions(**_objective(cvar_alpha=None, cvar_final_alpha=0.1))


def test_each_formulation_holds_and_writes_only_its_own_records() -> None:
    surrogate_keys = {"hamiltonian", "weights", "structure", "features", "decode",
                      "decode_mode", "clip", "reference_ground"}
    s, o = HQCOptions(), HQCOptions(formulation="objective")
    la = HQCOptions(formulation="lookahead")
    assert s.surrogate is not None and s.objective is None and s.lookahead is None
    assert o.surrogate is None and o.objective is not None and o.lookahead is None
    assert la.surrogate is None and la.objective is not None and la.lookahead is not None
    assert surrogate_keys <= set(s.to_dict()) and not {"objective", "lookahead"} & set(
        s.to_dict())
    assert not surrogate_keys & set(o.to_dict()) and "lookahead" not in o.to_dict()
    assert not surrogate_keys & set(la.to_dict()) and {"objective", "lookahead"} <= set(
        la.to_dict())
    # a key of another formulation is refused, even at its default; an empty record is not
    assert HQCOptions.from_dict({"formulation": "objective", "lookahead": {}}) == o
    for bad, name in (({"formulation": "objective", "hamiltonian": "NC"}, "hamiltonian"),
                      ({"formulation": "objective", "hamiltonian": "CH"}, "hamiltonian"),
                      ({"formulation": "objective", "lookahead": {"horizon": 2}},
                       "lookahead.horizon"),
                      ({"formulation": "lookahead", "features": {"margin": 2.0}}, "features"),
                      ({"objective": {"solver": "exact"}}, "objective.solver"),
                      ({"formulation": "objective", "lookahead": {"horizon": 3}},
                       "lookahead.horizon"),
                      ({"formulation": "objective", "lookahead": 3}, "lookahead"),
                      ({"surrogate": {}}, "surrogate")):
        with pytest.raises(ConfigError) as err:
            HQCOptions.from_dict(bad)
        assert err.value.field == name, bad
    with pytest.raises(ConfigError, match="surrogate formulation") as err:
        HQCOptions(formulation="objective", surrogate=SurrogateOptions())
    assert err.value.field == "surrogate"


def test_every_shipped_hqc_arm_makes_its_planner() -> None:
    from hqcnbv.experiments.experiment_table import default_experiments
    from hqcnbv.experiments.tasks import default_suite

    defaults = dict(default_suite().planner_defaults.get("hqc", {}))
    arms = {repr(sorted(a.options.items())): a for e in default_experiments() for a in e.arms
            if a.planner == "hqc"}
    for arm in arms.values():
        opts = HQCOptions.from_dict({**defaults, **arm.options}, source=arm.label)
        if opts.formulation != "surrogate":
            assert opts.surrogate is None, arm.label


def _episode(options: dict[str, object], scene: str = "S2", views: int = 5, seed: int = 0):  # type: ignore[no-untyped-def]
    return explore(load_scene(scene), make_planner("hqc", options), max_views=views, seed=seed)


def test_exact_control_decides_the_argmin_every_step() -> None:
    ep = _episode(_objective(solver="exact"), views=6)
    steps = [v.diagnostics for v in ep.views[1:]]
    assert len(steps) == 5
    for d in steps:
        assert d["decision"]["code"] == d["argmin"]["code"]
        assert d["rank"] == 0 and d["decision_is_argmin"] and d["p_argmin"] == 1.0
        assert set(d["timings"]) == set(TIMING_KEYS)
        assert d["decision"]["gain"] > 0
    assert not any(v.fallback for v in ep.views)


def _small_cost():  # type: ignore[no-untyped-def]
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[:, :22] = 0
    m[30:34, 4:6] = OCCUPIED
    ctx = PlanningContext(10.0, 10.0, 0.25, Camera(range=4.0), MotionModel(10.0, 10.0, 0.25))
    cands = candidate_set(m, (2.125, 6.125), ctx, CandidateRules(), n_keep=64, n_headings=16)
    return build_cost(cands.positions, CostWeights(0.15, 0.05, "max", 4.0, 1.0, 0.5),
                      position_bits=6, heading_bits=4, camera=ctx.camera, resolution=0.25)


def test_random_shots_keeps_the_lowest_j_among_its_uniform_draws() -> None:
    cost = _small_cost()
    sol = solve_random_shots(cost.diagonal, 50, np.random.default_rng(3))
    drawn = np.random.default_rng(3).integers(0, 1024, size=50)
    low = cost.j[drawn].min()
    assert sol.code == int(drawn[cost.j[drawn] == low].min())
    assert sol.p_argmin == 1 / 1024
    assert solve_exact(cost.diagonal).code == int(np.argmin(cost.j))


def test_readouts_majority_lowest_and_sign() -> None:
    cost = _small_cost()
    order = np.argsort(cost.j, kind="stable")
    best, mid, worst = (cost.diagonal.bitstring(int(order[i])) for i in (0, 500, 1023))
    counts = {worst: 7, mid: 5, best: 1}
    assert read_out(counts, "majority", cost.diagonal) == (worst, 7)
    assert read_out(counts, "lowest", cost.diagonal) == (cost.diagonal.bitstring(order[0]), 1)
    assert read_out({best: 3}, "sign", cost.diagonal)[0] == best
    with pytest.raises(ConfigError):
        read_out({}, "lowest", cost.diagonal)


def test_circuit_solver_records_its_decision_against_the_argmin() -> None:
    ep = _episode({**FAST, "objective": {"warm_start": True}}, scene="S1", views=4)
    steps = [v.diagnostics for v in ep.views[1:]]
    for i, d in enumerate(steps):
        assert d["formulation"] == "objective" and d["solver"] == "vqe"
        assert 0.0 <= d["p_argmin"] <= 1.0
        assert d["decision_is_argmin"] == (d["rank"] == 0)
        assert d["decision"]["J"] >= d["argmin"]["J"]
        s = d["solve"]
        assert s["optimizer"] == "adam-adjoint" and s["objective_name"] == "cvar"
        assert s["n_evaluations"] == 6  # 5 gradient steps and the last iterate
        assert s["warm"] == (i > 0)  # warm start from the previous step's parameters
        assert set(d["timings"]) == set(TIMING_KEYS)
    assert not any(v.fallback for v in ep.views)


@pytest.mark.parametrize("options", [
    {"ansatz": "QAOA", "layers": 2, "objective": {"cvar_alpha": None}},
    {"engine": "qiskit", "optimizer": "adaptive-spsa", "iterations": 2, "readout": "majority"},
    {"engine": "aer", "iterations": 2, "objective": {"cvar_alpha": 0.2,
                                                     "cvar_final_alpha": 0.05}},
], ids=["qaoa", "qiskit", "aer"])
def test_other_circuits_and_engines_plan(options: dict[str, object]) -> None:
    ep = _episode({**FAST, **options}, scene="S1", views=3)
    assert len(ep.views) == 3
    for v in ep.views[1:]:
        d = v.diagnostics["decision"]
        # the lowest-J readout always names a sampled real code; the majority vote of a
        # barely optimised state may name an unused one (the robot then turns in place)
        assert d["kind"] == ("unused" if not d["used"] else d["kind"])
        assert d["used"] or ep.planner["options"]["readout"] == "majority"
        assert not v.fallback


@pytest.mark.parametrize("objective", [{}, {"solver": "random-shots"}])
def test_conformance(objective: dict[str, object]) -> None:
    check_planner(lambda: make_planner("hqc", {**FAST, "objective": objective}),
                  scenes=("S1", "S3"), max_views=3)


# -- no stalling ---------------------------------------------------------------------------

DOOR = {
    "name": "door", "size": [30.0, 10.0], "resolution": 0.25, "start": [2.0, 5.0, 3.14159],
    "obstacles": [{"rect": [18.0, 0.0, 18.5, 4.0]}, {"rect": [18.0, 6.0, 18.5, 10.0]},
                  {"rect": [24.0, 3.0, 26.0, 7.0]}],
}


def _known_left_room() -> tuple[np.ndarray, PlanningContext]:
    """The door scene's map once the left room is known: free up to the wall, the wall
    known, the door open, everything behind it unknown."""
    scene = scene_from_dict(DOOR)
    m = np.full(scene.shape, UNKNOWN, dtype=np.int8)
    m[:, :74] = np.where(scene.occupancy[:, :74], OCCUPIED, 0)
    ctx = PlanningContext(30.0, 10.0, 0.25, Camera(), MotionModel(30.0, 10.0, 0.25))
    return m, ctx


def test_the_only_frontier_behind_a_far_door_is_reached() -> None:
    m, ctx = _known_left_room()
    (frontier,) = find_frontiers(m, 0.25, min_size=0.75)
    here = Pose(1.125, 5.125, math.pi)
    field = reachable_distances(m, (here.x, here.y), ctx.motion)
    fr, fc = frontier.middle
    assert field.distance[fr, fc - 1] > 12.0  # beyond the surrogate's longest straight step
    for options in (_objective(solver="exact"), {**FAST}):
        planner = make_planner("hqc", options)
        planner.reset(ctx, np.random.default_rng(0))
        prop = planner.plan(Observation(m, here, 5, ctx))
        assert not prop.done
        d = prop.diagnostics
        assert d["n_positions"] >= 1 and d["decision"]["gain"] > 0
        assert prop.pose.x > 14.0  # it goes to the door
        ex = ctx.motion.execute(m, here, prop.pose, prop.via)
        assert not ex.fallback and ex.length > 12.0


def test_an_episode_through_the_door_never_stalls() -> None:
    scene = scene_from_dict(DOOR)
    env = ExplorationEnv(scene, max_views=60, coverage_target=1.0, stall_views=2)
    planner = make_planner("hqc", _objective(solver="exact"))
    obs, _ = env.reset(seed=0)
    planner.reset(env.context, env.planner_rng)
    while not env.done:
        prop = planner.plan(obs)
        if not prop.done:  # a reachable frontier left: some candidate has a positive gain
            assert prop.diagnostics["decision"]["gain"] > 0
        obs = env.step(prop).observation
    ep = env.episode(planner)
    assert ep.terminated_by in ("coverage", "planner_done")  # neither stalled nor truncated
    assert ep.final_coverage > 0.97
    assert max(v.x for v in ep.views) > 20.0  # it explored the room behind the door


def test_done_when_nothing_is_left_to_see() -> None:
    m, ctx = _known_left_room()
    m[m == UNKNOWN] = 0
    m[:, 73] = OCCUPIED  # the door shut: every cell known
    planner = make_planner("hqc", _objective(solver="exact"))
    planner.reset(ctx, np.random.default_rng(0))
    prop = planner.plan(Observation(m, Pose(2.125, 5.125, 0.0), 3, ctx))
    assert prop.done and prop.diagnostics["reason"] == "no candidate has a positive gain"


def test_cells_a_view_failed_to_see_stop_counting_from_that_direction() -> None:
    m, ctx = _known_left_room()
    here = Pose(16.125, 5.125, 0.0)  # in front of the door, looking through it
    planner = make_planner("hqc", _objective(solver="exact"))
    planner.reset(ctx, np.random.default_rng(0))
    step = planner.step
    planner.plan(Observation(m, here, 2, ctx))
    assert step.n_shadowed == 0
    # the same map after a view from `here`: every cell it was predicted to see was missed
    planner.plan(Observation(m, here, 3, ctx))
    shadow = step.shadow()
    rows, cols = visible_unknown(m, here, ctx.camera, 0.25)
    assert rows.size > 20
    k = shadow_bin(here.x - (cols + 0.5) * 0.25, here.y - (rows + 0.5) * 0.25, 8)
    assert shadow[k, rows, cols].all() and int(shadow.sum()) == rows.size
    headings = np.array([0.0, math.pi])
    args = dict(blocking=m == OCCUPIED, unknown=m == UNKNOWN)
    seen = view_gains_at(m, here.x, here.y, headings, ctx.camera, 0.25, **args)
    left = view_gains_at(m, here.x, here.y, headings, ctx.camera, 0.25, shadow=shadow, **args)
    assert seen[0] >= rows.size and left[0] == seen[0] - rows.size
    # from the far side of the cells the misses say nothing
    there = (27.125, 5.125)
    np.testing.assert_array_equal(
        view_gains_at(m, *there, headings, ctx.camera, 0.25, shadow=shadow, **args),
        view_gains_at(m, *there, headings, ctx.camera, 0.25, **args))


def test_stop_on_the_shipped_sandbox_map_is_labelled_by_the_frontiers_left() -> None:
    # frontiers whose unknown side only unknown occupied cells hide stay predicted: the
    # planner cannot tell them from real ones, so its stop is giving up, never "done"
    scene = load_scene(Path(__file__).parent / "data" / "maps" / "tb3_sandbox.yaml")
    ep = explore(scene, make_planner("hqc", _objective(solver="exact")), max_views=80,
                 seed=0)
    assert ep.frontiers_left is not None
    assert (ep.terminated_by == "planner_done") == (ep.frontiers_left == 0) or \
        ep.terminated_by in ("coverage", "max_views", "stalled")
    assert ep.final_coverage > 0.7
