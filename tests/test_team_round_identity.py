"""Short team episodes pinned to the values recorded before the team round was made faster:
every pose, path, joint cost ``J``, reference, gap, union and pairwise gain and random control
of ``hqc`` (team formulation), ``coordinated``, ``joint-exact`` and ``joint-anneal`` at
``K = 2`` and ``4`` on S4 and the tuning scenes T1 and T2 (``tests/data/team_round_identity.json``,
written by ``python tests/test_team_round_identity.py --record`` on the code before the
change). A speed-up of the round must leave them all in place."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hqcnbv.foundation.io import strip_timing
from hqcnbv.loop import explore_team
from hqcnbv.loop.team import TeamExplorationEnv
from hqcnbv.planners import make_planner
from hqcnbv.planners.gain import visible_unknown
from hqcnbv.planners.hqc.objective.visibility import VisibilityCache
from hqcnbv.planners.team.build import code_cells
from hqcnbv.sensor.camera import Camera
from hqcnbv.world import load_scene
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

DATA = Path(__file__).resolve().parent / "data" / "team_round_identity.json"
TUNING = Path(__file__).resolve().parents[1] / "benchmarks" / "tuning_scenes"
HQC = {"formulation": "team", "iterations": 5, "shots": 128}
TWELVE = {"position_bits": 4, "heading_bits": 2}

#: name -> (scene, robots, rounds, planner, options)
CASES: dict[str, tuple[str, int, int, str, dict[str, Any]]] = {
    "hqc-s4-k2-12q": ("S4", 2, 4, "hqc", {**HQC, "team": TWELVE}),
    "hqc-t1-k2-12q": ("T1", 2, 3, "hqc", {**HQC, "team": TWELVE}),
    "hqc-s4-k4-best-known": ("S4", 4, 2, "hqc", {**HQC, "team": {
        "position_bits": 2, "heading_bits": 2, "reference_qubits": 8}}),
    "coordinated-t1-k2": ("T1", 2, 6, "coordinated", {}),
    "coordinated-s4-k4": ("S4", 4, 3, "coordinated", {}),
    "coordinated-t2-k2-to-coverage": ("T2", 2, 30, "coordinated", {}),
    "joint-exact-s4-k2": ("S4", 2, 5, "joint-exact", {}),
    "joint-exact-t1-k4-to-coverage": ("T1", 4, 30, "joint-exact", {}),
    "joint-anneal-t1-k4-pairmax": ("T1", 4, 2, "joint-anneal",
                                   {"steps": 2000, "travel": "pairmax"}),
}


def _scene(name: str) -> Any:
    if name.startswith("T"):
        return load_scene(str(TUNING / f"{name}.yaml"))
    return load_scene(name, resolution=0.5)


def episode_record(name: str) -> dict[str, Any]:
    """The pinned part of case ``name``'s episode: its views and its team block, timings
    stripped."""
    scene, robots, rounds, planner, options = CASES[name]
    ep = explore_team(_scene(scene), make_planner(planner, options), robots=robots,
                      max_views=rounds + 1, seed=3)
    d = strip_timing(ep.to_dict())
    return {"views": d["views"], "team": d["team"]}


def _diff(expected: Any, got: Any, where: str) -> list[str]:
    """Where ``got`` differs from ``expected`` (floats to 1e-12; keys only ``got`` has are
    ignored, so that a new diagnostic does not break the pin)."""
    if isinstance(expected, dict):
        if not isinstance(got, dict):
            return [f"{where}: {got!r} is not a dict"]
        out = []
        for k, v in expected.items():
            out += ([f"{where}.{k}: missing"] if k not in got
                    else _diff(v, got[k], f"{where}.{k}"))
        return out
    if isinstance(expected, list):
        if not isinstance(got, list) or len(got) != len(expected):
            return [f"{where}: length {len(got) if isinstance(got, list) else got!r} "
                    f"!= {len(expected)}"]
        return [e for i, (a, b) in enumerate(zip(expected, got, strict=True))
                for e in _diff(a, b, f"{where}[{i}]")]
    if isinstance(expected, float) and isinstance(got, int | float) and not isinstance(
            got, bool):
        ok = math.isclose(expected, float(got), rel_tol=1e-12, abs_tol=1e-12)
        return [] if ok else [f"{where}: {got!r} != {expected!r}"]
    return [] if expected == got and type(expected) is type(got) else [
        f"{where}: {got!r} != {expected!r}"]


@pytest.fixture(scope="module")
def pinned() -> dict[str, Any]:
    return dict(json.loads(DATA.read_text(encoding="utf-8")))


def test_the_pins_cover_every_case(pinned: dict[str, Any]) -> None:
    assert sorted(pinned) == sorted(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_team_episode_is_the_pinned_one(name: str, pinned: dict[str, Any]) -> None:
    got = episode_record(name)
    # the pin has rounds with real decisions, not only the start views
    assert len(pinned[name]["team"]["rounds"]) >= 3
    assert _diff(pinned[name], got, name) == []


@pytest.mark.parametrize("fov", [None, 2.0, 2.0 * math.pi])
def test_code_cells_are_every_code_s_own_trace(fov: float | None) -> None:
    # one 360-degree trace per position, split by the wedge test, through the cache or not:
    # the cells (and their order) of a fresh trace at every code's heading
    env = TeamExplorationEnv(_scene("T2"), robots=2, max_views=8)
    obs, _ = env.reset(seed=1)
    planner = make_planner("coordinated", {"position_bits": 3, "heading_bits": 3})
    planner.reset_team(env.context, env.planner_rng, env.n_robots)
    cache = VisibilityCache()
    n_compared = 0
    while not env.done:
        plan = planner.plan_team(obs)
        m, problem = np.asarray(obs.map), planner.last_problem
        cam = env.context.camera if fov is None else Camera(fov=fov, range=4.0)
        res = env.context.resolution
        blocking, unknown = m == OCCUPIED, m == UNKNOWN
        cache.update(m, res)
        for cs, table in zip(problem.candidates, problem.tables, strict=True):
            got = code_cells(m, cs, table, cam, res, blocking=blocking, unknown=unknown)
            cached = code_cells(m, cs, table, cam, res, blocking=blocking, unknown=unknown,
                                cache=cache)
            for c in range(table.used.size):
                if not table.used[c] or table.gain[c] <= 0:
                    assert got[c].size == 0 and cached[c].size == 0
                    continue
                p = cs.positions[int(table.position[c])]
                rows, cols = visible_unknown(
                    m, Pose(p.x, p.y, float(cs.headings[table.heading[c]])), cam, res)
                want = rows * m.shape[1] + cols
                np.testing.assert_array_equal(got[c], want)
                np.testing.assert_array_equal(cached[c], want)
                n_compared += 1
        obs = env.step(plan).observation  # type: ignore[assignment]
    assert n_compared > 100 and cache.hits > 0


def test_the_comparison_sees_a_moved_value(pinned: dict[str, Any]) -> None:
    rec = json.loads(json.dumps(pinned["joint-exact-s4-k2"]))
    rec["team"]["rounds"][1]["diagnostics"]["cost"] += 1e-9
    assert _diff(pinned["joint-exact-s4-k2"], rec, "x") != []
    rec = json.loads(json.dumps(pinned["joint-exact-s4-k2"]))
    rec["views"][2]["theta"] = rec["views"][2]["theta"] + 1e-6
    assert _diff(pinned["joint-exact-s4-k2"], rec, "x") != []


if __name__ == "__main__" and "--record" in sys.argv:
    DATA.write_text(json.dumps({n: episode_record(n) for n in CASES}, indent=1) + "\n",
                    encoding="utf-8")
