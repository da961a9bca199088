"""The ``hqc`` planner's lookahead formulation: the pair cost against explicit cell sets, the
register ansatz (its qubit mapping, its CNOTs, the 16-qubit kernel against Qiskit), the
options, the controls, conformance, the objective formulation's shadow rule,
``hqcnbv run --formulation lookahead``, and what a device engine ran on in the objective and
lookahead steps' records."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from qiskit.quantum_info import Statevector, partial_trace

from hqcnbv.cli.main import main
from hqcnbv.errors import ConfigError
from hqcnbv.loop import Episode, explore
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners import Observation, PlanningContext, make_planner
from hqcnbv.planners.gain import visible_unknown
from hqcnbv.planners.hqc import HQCOptions
from hqcnbv.planners.hqc.lookahead import (
    build_pair_cost,
    conditional_gains,
    pair_distances,
    view_matrix,
)
from hqcnbv.planners.hqc.objective.candidates import CandidateRules, candidate_set
from hqcnbv.planners.hqc.objective.cost import CostWeights, code_of
from hqcnbv.planners.hqc.objective.visibility import view_gains_at
from hqcnbv.planners.paths import reachable_distances
from hqcnbv.quantum.ansatz import build_ansatz
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.objectives import Expectation
from hqcnbv.quantum.registers import (
    RegisterLayout,
    build_register_ansatz,
    code_layout,
    register_of,
    register_pairs,
)
from hqcnbv.sensor.camera import Camera
from hqcnbv.testing import check_planner
from hqcnbv.world import Pose, load_scene
from hqcnbv.world.grid import OCCUPIED, UNKNOWN

RES = 0.25
FAST = {"formulation": "lookahead", "iterations": 4, "shots": 64,
        "lookahead": {"position_bits": 3, "heading_bits": 2}}


def _small_world() -> tuple[np.ndarray, Pose, PlanningContext]:
    """A 10 x 10 area: the left part known free with two known boxes, the rest unknown."""
    m = np.full((40, 40), UNKNOWN, dtype=np.int8)
    m[:, :22] = 0
    m[14:20, 8:12] = OCCUPIED
    m[30:34, 4:6] = OCCUPIED
    m[5:9, 24:27] = OCCUPIED  # an unknown-side box the second view may see past
    camera = Camera(fov=2 * math.pi / 3, range=4.0)
    motion = MotionModel(10.0, 10.0, RES)
    return m, Pose(2.125, 6.125, 0.0), PlanningContext(10.0, 10.0, RES, camera, motion)


def test_pair_cost_against_explicit_cell_sets() -> None:
    m, pose, ctx = _small_world()
    pb, hb = 3, 2
    cands = candidate_set(m, (pose.x, pose.y), ctx, CandidateRules(), n_keep=1 << pb,
                          n_headings=1 << hb)
    pos = cands.positions
    assert len(pos) == 1 << pb
    blocking, unknown = m == OCCUPIED, m == UNKNOWN
    full = Camera(fov=2 * math.pi, range=ctx.camera.range)
    cells = [visible_unknown(m, Pose(p.x, p.y, 0.0), full, RES) for p in pos]
    views = view_matrix(cells, pos, cands.headings, ctx.camera, RES, n_positions=1 << pb)
    between = pair_distances(m, pos, ctx.motion)
    w = CostWeights(0.2, 0.1, "max", 4.0, 1.0, 0.5)
    gamma = 0.7
    cost = build_pair_cost(pos, views, between, w, gamma=gamma, position_bits=pb,
                           heading_bits=hb, camera=ctx.camera, resolution=RES)
    # explicit sets: each view's unknown cells by the camera itself, one pose at a time
    sets = {}
    for i, p in enumerate(pos):
        for h, th in enumerate(cands.headings):
            r, c = visible_unknown(m, Pose(p.x, p.y, float(th)), ctx.camera, RES,
                                   blocking=blocking, unknown=unknown)
            sets[i, h] = set(zip(r.tolist(), c.tolist(), strict=True))
            assert len(sets[i, h]) == p.gains[h]
    n_h = 1 << hb
    scale = max(len(s) for s in sets.values())
    assert cost.gain_scale == scale
    n_checked = 0
    for (i1, h1), s1 in sets.items():
        for (i2, h2), s2 in sets.items():
            assert cost.cond[i1 * n_h + h1, i2 * n_h + h2] == len(s2 - s1)
            c1, c2 = code_of(i1, h1, pb, hb), code_of(i2, h2, pb, hb)
            k = c1 | (c2 << (pb + hb))
            if not s1:
                continue
            field = reachable_distances(m, (pos[i1].x, pos[i1].y), ctx.motion)
            d12 = 0.0 if i1 == i2 else float(field.distance[pos[i2].cell])
            s_1 = max(0.0, 1 - pos[i1].clearance / w.safe_distance)
            s_2 = max(0.0, 1 - pos[i2].clearance / w.safe_distance)
            want = (-len(s1) / scale - gamma * len(s2 - s1) / scale
                    + w.lambda_m * (pos[i1].distance + d12) / w.path_scale
                    + w.lambda_s * (s_1 + s_2))
            assert cost.j[k] == pytest.approx(want, abs=1e-12)
            assert cost.split(k) == (c1, c2)
            n_checked += 1
    assert n_checked > 100
    # the overlap term really couples the views: some x2 loses cells to some x1
    assert np.any(cost.cond < cost.gain[None, :])
    # every informative pair lies below every penalised one
    good = np.isfinite(cost.between[cost.position][:, cost.position]) & (
        cost.gain[cost.position * n_h + cost.heading] > 0)[:, None]
    assert cost.matrix[good].max() < cost.matrix[~good].min()


def test_ranked_codes_are_the_one_view_planners_best_views() -> None:
    m, pose, ctx = _small_world()
    planner = make_planner("hqc", {**FAST, "objective": {"solver": "exact"}})
    planner.reset(ctx, np.random.default_rng(0))
    step = planner.step
    obs = Observation(m, pose, 1, ctx)
    cands = step.candidates(obs)
    assert cands.headings.size == 16 and len(cands.positions) > 8  # the objective's counts
    table = step.one_view_cost(obs, cands)
    cost = step.pair_cost(obs, cands)
    order = np.argsort(table.j, kind="stable")[:32]
    order = order[table.used[order]]
    assert cost.register_bits == 5 and order.size == 32
    blocking, unknown = m == OCCUPIED, m == UNKNOWN
    sets = []
    for k in range(32):  # code k: the k-th best view by the one-view J
        p = cands.positions[int(step.source[cost.position[k]])]
        assert (int(step.source[cost.position[k]]), int(cost.heading[k])) == (
            int(table.position[order[k]]), int(table.heading[order[k]]))
        r, c = visible_unknown(m, Pose(p.x, p.y, float(cands.headings[cost.heading[k]])),
                               ctx.camera, RES, blocking=blocking, unknown=unknown)
        sets.append((p, set(zip(r.tolist(), c.tolist(), strict=True))))
    w, g = step.weights(obs), cost.gamma
    for k1, (p1, s1) in enumerate(sets):  # J against the explicit cell sets
        for k2, (p2, s2) in enumerate(sets):
            if not s1:
                continue
            field = reachable_distances(m, (p1.x, p1.y), ctx.motion)
            d12 = 0.0 if p1 is p2 else float(field.distance[p2.cell])
            want = (-len(s1) / cost.gain_scale - g * len(s2 - s1) / cost.gain_scale
                    + w.lambda_m * (p1.distance + d12) / w.path_scale
                    + w.lambda_s * (max(0.0, 1 - p1.clearance / w.safe_distance)
                                    + max(0.0, 1 - p2.clearance / w.safe_distance)))
            assert cost.j[k1 | (k2 << 5)] == pytest.approx(want, abs=1e-12)


def test_conditional_gains_of_a_tiny_matrix() -> None:
    a = np.array([[1, 1, 0, 0], [0, 1, 1, 0], [0, 0, 0, 0]], dtype=np.float32)
    gain, cond = conditional_gains(a)
    assert gain.tolist() == [2, 2, 0]
    assert cond.tolist() == [[0, 1, 0], [1, 0, 0], [2, 2, 0]]


def test_register_mapping_and_entanglers() -> None:
    reg = code_layout(4, 3)
    assert (reg.dir_size, reg.dist_size, reg.adj_size, reg.orient_size) == (2, 1, 1, 3)
    lay = RegisterLayout((reg, reg))
    assert lay.registers == (tuple(range(7)), tuple(range(7, 14)))
    assert lay.groups["r1.orient"] == (11, 12, 13) and lay.groups["r0.dir"] == (0, 1)
    assert [register_of(lay, q) for q in (0, 6, 7, 13)] == [0, 0, 1, 1]
    fa = build_ansatz(reg, variant="FA", layers=2)
    for layer in (1, 2):
        intra = register_pairs(lay, "intra", layer)
        inter = register_pairs(lay, "inter", layer)
        assert all(register_of(lay, c) == register_of(lay, t) for c, t in intra)
        assert intra == fa.cnot_pairs(layer) + tuple((c + 7, t + 7)
                                                     for c, t in fa.cnot_pairs(layer))
        cross = [(c, t) for c, t in inter if register_of(lay, c) != register_of(lay, t)]
        assert inter[:len(intra)] == intra and len(cross) == 4
        assert {register_of(lay, c) for c, _ in cross} == {0 if layer == 1 else 1}
        assert register_pairs(lay, "none", layer) == ()
    with pytest.raises(ConfigError, match="entanglers"):
        register_pairs(lay, "all", 1)


@pytest.mark.parametrize(("entanglers", "product"), [("intra", True), ("inter", False)])
def test_intra_is_a_product_over_the_registers(entanglers: str, product: bool) -> None:
    reg = code_layout(3, 1)
    ans = build_register_ansatz(RegisterLayout((reg, reg)), entanglers=entanglers, layers=2)
    theta = np.random.default_rng(3).uniform(-np.pi, np.pi, ans.n_params)
    sv = Statevector(ans.circuit.assign_parameters(theta))
    rho = partial_trace(sv, list(range(4)))
    purity = float(np.real(np.trace(rho.data @ rho.data)))
    assert (purity == pytest.approx(1.0, abs=1e-9)) is product


def test_16_qubit_kernel_against_qiskit_statevector() -> None:
    reg = code_layout(5, 3)
    ans = build_register_ansatz(RegisterLayout((reg, reg)), entanglers="inter", layers=1)
    assert ans.n_qubits == 16
    rng = np.random.default_rng(11)
    theta = rng.uniform(-np.pi, np.pi, ans.n_params)
    values = rng.normal(size=1 << 16)
    prepared = make_engine("statevector", {}).prepare(ans, DiagonalCost(values), rng=rng,
                                                      objective=Expectation())
    probs = np.asarray(prepared.probabilities(theta))
    want = Statevector(ans.circuit.assign_parameters(theta)).probabilities()
    np.testing.assert_allclose(probs, want, atol=1e-10)
    energy = float(np.asarray(prepared.energies(theta[None, :]))[0])
    assert energy == pytest.approx(float(want @ values), abs=1e-8)


def test_options() -> None:
    o = HQCOptions(formulation="lookahead")
    assert (o.layers, o.optimizer, o.iterations, o.readout) == (2, "adam-adjoint", 30,
                                                                "lowest")
    assert (o.lookahead.horizon, o.lookahead.register_bits) == (2, 6)
    assert HQCOptions().layers == 5 and HQCOptions(formulation="objective").layers == 5
    assert HQCOptions.from_dict(o.to_dict()) == o
    with pytest.raises(ConfigError, match="horizon"):
        HQCOptions(formulation="lookahead", lookahead={"horizon": 3})
    with pytest.raises(ConfigError, match="16 qubits"):
        HQCOptions(formulation="lookahead", lookahead={"position_bits": 5, "heading_bits": 4})
    with pytest.raises(ConfigError, match="entanglers"):
        HQCOptions(formulation="lookahead", ansatz="NE")


def test_controls_and_diagnostics() -> None:
    scene = load_scene("S1")
    ep = explore(scene, make_planner("hqc", {**FAST, "objective": {"solver": "exact"}}),
                 seed=1, max_views=4)
    for v in ep.views[1:]:
        d = v.diagnostics
        assert d["formulation"] == "lookahead" and d["decision_is_argmin"]
        assert d["rank"] == 0 and d["J"] == d["J_argmin"] and d["p_argmin"] == 1.0
        assert d["decision"]["E1"] > 0 and "E2_given_1" in d["decision"]
    ep = explore(scene, make_planner("hqc", FAST), seed=1, max_views=3)
    d = ep.views[1].diagnostics
    assert 0.0 <= d["p_argmin"] <= 1.0 and d["n_qubits"] == 10 and d["J"] >= d["J_argmin"]
    assert d["decision_is_argmin"] == (d["rank"] == 0)


@pytest.mark.parametrize("solver", ["vqe", "random-shots"])
def test_conformance(solver: str) -> None:
    check_planner(lambda: make_planner("hqc", {**FAST, "objective": {"solver": solver}}),
                  scenes=("S1",), max_views=3)


def test_run_with_the_lookahead_formulation_on_s1(tmp_path: Path) -> None:
    out = tmp_path / "s1"
    assert main(["run", "--scene", "S1", "--planner", "hqc", "--formulation", "lookahead",
                 "--horizon", "2", "--iterations", "5", "--max-views", "4", "--seed", "2",
                 "--out", str(out)]) == 0
    ep = Episode.load(out / "episode.json")
    assert ep.planner["options"]["lookahead"]["horizon"] == 2
    assert len(ep.views) == 4 and ep.final_coverage > ep.views[0].coverage
    assert all(v.diagnostics["n_qubits"] == 12 for v in ep.views[1:])
    assert main(["run", "--scene", "S1", "--planner", "hqc", "--formulation", "lookahead",
                 "--horizon", "3", "--out", str(tmp_path / "bad")]) == 2


def test_the_lookahead_step_keeps_the_shadow_rule() -> None:
    from tests.test_objective_planner import _known_left_room

    m, ctx = _known_left_room()
    here = Pose(16.125, 5.125, 0.0)  # in front of the door, looking through it
    planner = make_planner("hqc", {**FAST, "objective": {"solver": "exact"}})
    planner.reset(ctx, np.random.default_rng(0))
    step = planner.step
    planner.plan(Observation(m, here, 2, ctx))
    assert step.n_shadowed == 0
    # the same map after a view from `here`: every cell it was predicted to see was missed
    d = planner.plan(Observation(m, here, 3, ctx)).diagnostics
    rows, _ = visible_unknown(m, here, ctx.camera, 0.25)
    assert rows.size > 20 and step.n_shadowed == d["n_shadowed"] == rows.size
    # the pair cost counts the cells the candidates' gains count: the shadow in both
    obs = Observation(m, here, 3, ctx)
    cands = step.candidates(obs)
    cost = step.pair_cost(obs, cands)
    n_h = cands.headings.size
    args = dict(blocking=m == OCCUPIED, unknown=m == UNKNOWN)
    changed = 0
    assert step.source.size == cost.n_positions > 0  # the codes' positions, by candidate
    for i, k in enumerate(step.source):
        p = cands.positions[int(k)]
        np.testing.assert_array_equal(cost.gain[i * n_h:(i + 1) * n_h], p.gains)
        full = view_gains_at(m, p.x, p.y, cands.headings, ctx.camera, 0.25, **args)
        changed += bool(np.any(full != p.gains))
    assert changed > 0


@pytest.mark.parametrize("formulation", ["objective", "lookahead"])
def test_device_engine_info_in_every_step(formulation: str, tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("qiskit_ibm_runtime")
    from hqcnbv.quantum.engines.ibm.options import looks_like_secret
    from tests.test_ibm_engine import FAKE_TOKEN, _strings

    monkeypatch.setenv("QISKIT_IBM_TOKEN", FAKE_TOKEN)
    # the objective formulation takes no lookahead record
    own = {k: v for k, v in FAST.items() if k != "lookahead" or formulation == "lookahead"}
    options = {**own, "formulation": formulation, "engine": "ibm", "iterations": 3,
               "engine_options": {"backend": "fake_torino", "shots": 64,
                                  "transpile_trials": 1}}
    episode = explore(load_scene("S1"), make_planner("hqc", options), max_views=3, seed=0)
    episode.save(tmp_path / "episode.json")
    text = (tmp_path / "episode.json").read_text()
    record = json.loads(text)
    for view in record["views"][1:]:
        d = view["diagnostics"]
        info = d["engine_info"]
        assert "engine_info" not in d["solve"]
        assert info["backend"]["name"] == "fake_torino" and info["backend"]["version"]
        assert info["path"] == "fast" and info["shots"] == 64
        assert info["depth"] > 0 and info["two_qubit_gates"] > 0
        assert len(info["layout"]["final"]) == 10  # both: 10 qubits
    assert FAKE_TOKEN not in text
    assert not [s for s in _strings(record) if looks_like_secret(s)]
