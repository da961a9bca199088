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

import pytest

from hqcnbv.foundation.io import strip_timing
from hqcnbv.loop import explore_team
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene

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
