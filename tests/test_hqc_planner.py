"""The ``hqc`` planner (Algorithm 1) and its readout: determinism, engines, options, diagnostics."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.loop.explore import explore
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners import make_planner
from hqcnbv.planners.base import Observation, PlanningContext
from hqcnbv.planners.hqc import HQCOptions, HQCPlanner, SurrogateOptions
from hqcnbv.quantum.readout import majority_vote, sample_counts, sign_readout, z_expectations
from hqcnbv.sensor.camera import Camera
from hqcnbv.world import load_scene
from hqcnbv.world.grid import FREE, UNKNOWN
from hqcnbv.world.pose import Pose

FAST = {"iterations": 3, "layers": 1, "shots": 64, "reference_ground": False}


# -- readout ------------------------------------------------------------------------------
def test_majority_vote_most_frequent_and_ties_to_lowest_value() -> None:
    assert majority_vote({"0011": 3, "1000": 7, "0001": 2}) == ("1000", 7)
    assert majority_vote({"0110": 5, "0101": 5, "1111": 5}) == ("0101", 5)
    with pytest.raises(ConfigError):
        majority_vote({})


def test_sign_readout_from_probabilities_and_counts() -> None:
    p = np.zeros(8)
    p[0b101] = 0.7  # qubits 0 and 2 set
    p[0b010] = 0.3
    assert np.allclose(z_expectations(p), [-0.4, 0.4, -0.4])
    assert sign_readout(p) == "101"
    assert sign_readout({"101": 7, "010": 3}) == "101"
    assert sign_readout({"011": 1, "000": 1}) == "000"  # <Z> = 0 ties to bit 0


def test_sample_counts_reproducible() -> None:
    p = np.array([0.5, 0.25, 0.25, 0.0])
    a = sample_counts(p, 1000, np.random.default_rng(3))
    b = sample_counts(p, 1000, np.random.default_rng(3))
    assert a == b and sum(a.values()) == 1000 and "11" not in a


# -- options ------------------------------------------------------------------------------
def test_options_roundtrip_and_nested_mappings() -> None:
    o = HQCOptions.from_dict({"weights": {"l_dir": 2.0}, "features": {"margin": 0.5},
                              "decode": {"steps": [1, 2, 3, 5]}, "iterations": 7})
    s = o.surrogate
    assert s is not None and s.weights.l_dir == 2.0 and s.features.margin == 0.5
    assert s.decode.steps == (1, 2, 3, 5)
    assert s.decode.offsets == SurrogateOptions().decode.offsets  # not given: the default
    assert o.objective is None and o.lookahead is None
    again = HQCOptions.from_dict(json.loads(json.dumps(o.to_dict())))
    assert again == o
    for bad in ({"ansatz": "XX"}, {"hamiltonian": "Q"}, {"readout": "vote"},
                {"iterations": -1}, {"weights": 3}, {"engine_options": {"noise": "p1=0.1"}},
                {"clip": False}, {"clip": True}, {"decode_mode": "tables", "clip": "yes"}):
        with pytest.raises(ConfigError):
            HQCOptions.from_dict(bad)
    with pytest.raises(ConfigError, match="noise"):
        HQCOptions.from_dict({"noise": "p1=0.01"})  # a key of engine_options, not of hqc


def test_clip_is_a_tables_mode_option() -> None:
    assert SurrogateOptions().clip is None  # ranked: the candidates are reachable points already
    assert SurrogateOptions(decode_mode="tables").clip is True
    assert SurrogateOptions(decode_mode="tables", clip=False).clip is False
    with pytest.raises(ConfigError) as err:
        HQCOptions.from_dict({"clip": True})
    assert err.value.field == "clip" and "tables" in err.value.message


def test_planner_is_registered() -> None:
    p = make_planner("hqc", {"ansatz": "NE"})
    assert isinstance(p, HQCPlanner) and p.name == "hqc" and p.options.ansatz == "NE"


# -- planning steps -----------------------------------------------------------------------
def small_obs(m: np.ndarray, pose: Pose) -> Observation:
    n = m.shape[0]
    ctx = PlanningContext(n * 0.25, n * 0.25, 0.25, Camera(),
                          MotionModel(n * 0.25, n * 0.25, 0.25))
    m = m.copy()
    m.setflags(write=False)
    return Observation(m, pose, 1, ctx)


def half_known() -> np.ndarray:
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[:, :20] = FREE  # west half known free
    return m


def plan_once(opts: dict, seed: int) -> tuple[Pose, dict]:
    p = make_planner("hqc", opts)
    obs = small_obs(half_known(), Pose(5.0, 5.0, 0.0))
    p.reset(obs.context, np.random.default_rng(seed))
    prop = p.plan(obs)
    return prop.pose, dict(prop.diagnostics)


def test_same_seed_same_proposal_different_seed_differs() -> None:
    a = plan_once({**FAST, "iterations": 5}, 11)
    b = plan_once({**FAST, "iterations": 5}, 11)
    assert a[0] == b[0] and a[1]["cost_trace"] == b[1]["cost_trace"]
    c = plan_once({**FAST, "iterations": 5}, 12)
    assert c[1]["cost_trace"] != a[1]["cost_trace"]


def test_diagnostics_are_complete_and_json() -> None:
    pose, d = plan_once({**FAST, "reference_ground": True}, 0)
    json.dumps(d)
    for key in ("hamiltonian", "cost_trace", "final_energy", "ground_energy", "bitstring",
                "frequency", "probability", "decoded", "features", "engine", "optimizer",
                "n_evaluations"):
        assert key in d, key
    # variational principle: no state has an energy below the ground energy
    assert d["final_energy"] >= d["ground_energy"] - 1e-9
    assert all(len(t[0]) == 10 for t in d["hamiltonian"])
    assert d["count"] / 64 == d["frequency"]
    assert len(d["cost_trace"]) == 3 + 1
    assert d["decoded"]["heading"] == pytest.approx(pose.theta)


def test_clip_keeps_the_move_in_known_free_space() -> None:
    # tables mode: a decoded move that would leave the known-free west half (here: over the
    # west border) must be cut short (margin 1 unit)
    here = (3.0, 5.0)
    obs = small_obs(half_known(), Pose(*here, 0.0))
    n_clipped = 0
    for seed in range(4):
        opts = {**FAST, "optimizer": "exact", "decode_mode": "tables"}
        props = {}
        for clip in (True, False):
            p = make_planner("hqc", {**opts, "clip": clip})
            p.reset(obs.context, np.random.default_rng(seed))
            props[clip] = p.plan(obs)
        prop, raw = props[True], props[False]
        assert obs.context.motion.segment_is_valid(obs.map, here, prop.pose[:2])
        # without clip the proposal is the decoded target, which the same draw makes invalid
        # whenever the clipped one was shortened
        assert raw.pose == Pose(*raw.diagnostics["decoded"]["target"])
        assert not raw.diagnostics["clipped"]
        if prop.diagnostics["clipped"]:
            n_clipped += 1
            assert prop.pose != raw.pose
            assert not obs.context.motion.segment_is_valid(obs.map, here, raw.pose[:2])
    assert n_clipped > 0


def test_exact_optimizer_samples_the_ground_state() -> None:
    pose, d = plan_once({**FAST, "optimizer": "exact", "shots": 4096, "hamiltonian": "NC",
                         "reference_ground": True}, 0)
    # NC is diagonal: every sampled basis state is a ground state; the chosen bitstring's
    # energy, summed by hand from the recorded Pauli terms, is the ground energy
    bits = [int(ch) for ch in reversed(d["bitstring"])]
    energy = 0.0
    for label, coeff in d["hamiltonian"]:
        assert set(label) <= {"I", "Z"}
        sign = 1
        for q, ch in enumerate(reversed(label)):
            if ch == "Z" and bits[q]:
                sign = -sign
        energy += coeff * sign
    assert energy == pytest.approx(d["ground_energy"], abs=1e-9)
    assert d["final_energy"] == pytest.approx(d["ground_energy"], abs=1e-9)
    assert abs(d["frequency"] - d["probability"]) < 4 * math.sqrt(0.25 / 4096)
    assert d["n_evaluations"] == 0


def test_done_when_no_frontier() -> None:
    m = np.full((40, 40), FREE, dtype=np.int8)
    p = make_planner("hqc", FAST)
    obs = small_obs(m, Pose(5.0, 5.0, 0.0))
    p.reset(obs.context, np.random.default_rng(0))
    assert p.plan(obs).done


# -- episodes -----------------------------------------------------------------------------
def episode(opts: dict, views: int = 3, seed: int = 0) -> list[tuple[float, float, float]]:
    ep = explore(load_scene("S1"), make_planner("hqc", opts), max_views=views, seed=seed)
    return [(v.x, v.y, v.theta) for v in ep.views]


def test_statevector_and_qiskit_engines_give_the_same_episode() -> None:
    sv = episode({**FAST, "engine": "statevector"})
    qk = episode({**FAST, "engine": "qiskit"})
    assert len(sv) == len(qk) == 3
    assert np.allclose(sv, qk, atol=1e-9)


@pytest.mark.parametrize("opt", [
    {"ansatz": "FA"}, {"ansatz": "NE"}, {"ansatz": "IG"}, {"ansatz": "EG"},
    {"hamiltonian": "NC"}, {"hamiltonian": "SQX"},
    {"optimizer": "spsa"}, {"optimizer": "cobyla"}, {"optimizer": "powell"},
    {"optimizer": "exact"}, {"readout": "sign"},
])
def test_explores_s1_with_every_option(opt: dict) -> None:
    ep = explore(load_scene("S1"), make_planner("hqc", {**FAST, **opt}), max_views=3, seed=0)
    assert len(ep.views) == 3
    assert ep.views[-1].coverage > ep.views[0].coverage
    assert all(v.diagnostics.get("optimizer") == opt.get("optimizer", "adaptive-spsa")
               for v in ep.views[1:])


def test_aer_engine_runs_a_step() -> None:
    ep = explore(load_scene("S1"), make_planner("hqc", {**FAST, "engine": "aer"}),
                 max_views=2, seed=0)
    assert ep.views[1].diagnostics["engine"] == "aer"
    assert math.isfinite(ep.views[1].diagnostics["final_energy"])
