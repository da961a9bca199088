"""Map-ranked decoding of the ``hqc`` planner (DecodeParameters(q, v_t, M))."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.loop import World
from hqcnbv.motion import MotionModel
from hqcnbv.planners import Observation, PlanningContext, make_planner
from hqcnbv.planners.gain import view_gain
from hqcnbv.planners.hqc import HQCOptions
from hqcnbv.planners.hqc.decoding import decode, ranked_move
from hqcnbv.quantum.encoding import bitstring_of
from hqcnbv.sensor import Camera
from hqcnbv.world import Pose, load_scene


def _observation(scene: str = "S1") -> Observation:
    sc = load_scene(scene)
    motion = MotionModel(sc.width, sc.height, sc.resolution)
    world = World(sc, Camera(), motion)
    world.view(sc.start)
    ctx = PlanningContext(sc.width, sc.height, sc.resolution, Camera(), motion)
    m = world.map.copy()
    m.setflags(write=False)
    return Observation(m, sc.start, 1, ctx)


def test_candidates_are_valid_moves_with_exact_gains() -> None:
    obs = _observation()
    planner = make_planner("hqc", {"optimizer": "exact"})
    f = planner.step.features(obs)  # type: ignore[attr-defined]
    assert len(f.candidates) == 64
    here = (obs.pose.x, obs.pose.y)
    for x, y, gain, heading in f.candidates[::5]:
        if (x, y) != here:
            assert obs.context.motion.segment_is_valid(obs.map, here, (x, y))
        # optimistic weights (unknown_decay=None): the gain is the plain visible-unknown count
        assert gain == view_gain(obs.map, Pose(x, y, heading), obs.context.camera,
                                 obs.context.resolution)
    best = max(f.candidates, key=lambda c: c[2])
    assert best[2] > 0


def test_cheapest_code_decodes_to_best_candidate_of_direction() -> None:
    obs = _observation()
    planner = make_planner("hqc", {"optimizer": "exact"})
    f = planner.step.features(obs)  # type: ignore[attr-defined]
    h = planner.step.hamiltonian(f)  # type: ignore[attr-defined]
    order = planner.step.move_code_order(h)  # type: ignore[attr-defined]
    # alpha_dist, alpha_adj > 0 favour bit 1 (Z = -1): the all-ones code (a=3, s=3) is cheapest
    assert order[0] == 3 * 4 + 3
    assert sorted(order) == list(range(16))
    for direction in range(4):
        bits = [0] * 10
        bits[0], bits[1] = direction >> 1, direction & 1  # (q0, q1) = value MSB first
        for q in (2, 3, 4, 5):
            bits[q] = 1
        dec = decode(bitstring_of(bits), obs.pose, layout=planner.step.layout,  # type: ignore[attr-defined]
                     tables=planner.step.tables)  # type: ignore[attr-defined]
        target, info = ranked_move(dec, f.candidates, order, planner.step.layout)  # type: ignore[attr-defined]
        block = f.candidates[direction * 16:(direction + 1) * 16]
        assert info["rank"] == 0
        assert info["gain"] == max(c[2] for c in block)
        assert (target.x, target.y) == block[info["candidate"]][:2]
        assert target.theta == dec.heading


def test_ranked_needs_candidate_features() -> None:
    with pytest.raises(ConfigError) as info:
        HQCOptions.from_dict({"features": {"e_mode": "reachable"}})
    assert info.value.field == "decode_mode"
    opts = HQCOptions.from_dict({"decode_mode": "tables", "features": {"e_mode": "reachable"}})
    assert opts.surrogate is not None and opts.surrogate.decode.steps == (1.0, 2.0, 3.0, 4.0)


def test_exact_planner_moves_to_the_best_direction() -> None:
    obs = _observation("S2")
    planner = make_planner("hqc", {"optimizer": "exact"})
    planner.reset(obs.context, np.random.default_rng(0))
    prop = planner.plan(obs)
    f = planner.step.features(obs)  # type: ignore[attr-defined]
    e = [f.e_E, f.e_N, f.e_W, f.e_S]
    assert prop.diagnostics["decoded"]["direction"] == int(np.argmax(e))
    moved = math.hypot(prop.pose.x - obs.pose.x, prop.pose.y - obs.pose.y)
    assert moved > 0
