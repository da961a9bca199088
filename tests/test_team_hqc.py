"""The ``hqc`` planner's team formulation: a team planner from the planner table whose rounds
record the circuit's joint cost beside the exact reference, the gap, the time, the union gain
and the random controls; deterministic; reachable from ``hqcnbv run``."""

from __future__ import annotations

from pathlib import Path

import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import strip_timing
from hqcnbv.loop import Episode, explore_team
from hqcnbv.planners import make_planner
from hqcnbv.planners.team.result import relative_gap
from hqcnbv.planners.teamplan import is_team_planner
from hqcnbv.world import load_scene

SMALL = {"formulation": "team", "iterations": 8, "shots": 128}


def _s4() -> object:
    return load_scene("S4", resolution=0.5)


def _episode(options: dict, seed: int = 0) -> Episode:
    return explore_team(_s4(), make_planner("hqc", options), robots=2, max_views=3, seed=seed)


def test_only_the_team_formulation_is_a_team_planner_and_names_its_options() -> None:
    team = make_planner("hqc", {"formulation": "team"})
    assert is_team_planner(team)
    o = team.options
    assert (o.layers, o.optimizer, o.iterations, o.readout) == (2, "adam-adjoint", 30, "lowest")
    assert o.to_dict()["team"]["position_bits"] == 3
    for formulation in ("surrogate", "objective", "lookahead"):
        other = make_planner("hqc", {"formulation": formulation})
        assert not is_team_planner(other)
        # the other formulations' resolved options (the run hashes) do not name the team's
        assert "team" not in other.options.to_dict()


@pytest.mark.parametrize(("option", "value"), [("ansatz", "NE"), ("readout", "majority"),
                                               ("engine", "qiskit")])
def test_the_team_formulation_refuses_what_it_cannot_run(option: str, value: str) -> None:
    with pytest.raises(ConfigError) as err:
        make_planner("hqc", {"formulation": "team", option: value})
    assert err.value.field == option


def test_a_k2_hqc_team_episode_on_s4_records_every_round() -> None:
    ep = _episode(SMALL)
    assert ep.team is not None and len(ep.team.rounds) == 3 and len(ep.views) == 6
    assert ep.planner["name"] == "hqc"
    assert ep.planner["options"]["formulation"] == "team"
    for rnd in ep.team.rounds[1:]:
        d = rnd.diagnostics
        assert d["solver"] == "cvar-vqe" and d["n_qubits"] == 10
        assert d["reference"] == "exact"
        assert d["cost"] >= d["reference_cost"] - 1e-12
        assert d["gap"] == pytest.approx(max(0.0, relative_gap(d["cost"], d["reference_cost"])),
                                         abs=1e-12)
        assert d["timings"]["solve_time_s"] > 0 and d["reference_time_s"] >= 0
        # the true union is at least the pairwise estimate J is built on
        assert d["union_gain"] >= d["pairwise_gain"] >= 0
        s = d["solver_diagnostics"]
        assert s["iterations"] == 8 and s["shots"] == 128 and s["entanglers"] == "inter"
        assert s["random_equal_samples"]["samples"] == 128
        assert s["random_equal_cost_evaluations"]["samples"] == s["cost_evaluations"]
        assert s["cost_evaluations"] == (s["n_energy_evaluations"] + 1) * 128


def test_the_same_seed_gives_the_same_hqc_team_episode() -> None:
    a, b = (strip_timing(_episode(SMALL).to_dict()) for _ in range(2))
    assert a == b
    assert strip_timing(_episode(SMALL, seed=1).to_dict())["views"] != a["views"]


def test_qaoa_and_the_controls_as_the_decision() -> None:
    qaoa = _episode({**SMALL, "ansatz": "QAOA", "layers": 1})
    assert all(r.diagnostics["solver"] == "qaoa-p1" for r in qaoa.team.rounds[1:])  # type: ignore[union-attr]
    exact = _episode({**SMALL, "objective": {"solver": "exact"}})
    for rnd in exact.team.rounds[1:]:  # type: ignore[union-attr]
        assert rnd.diagnostics["solver"] == "exact" and rnd.diagnostics["gap"] == 0.0
    shots = _episode({**SMALL, "objective": {"solver": "random-shots"}})
    for rnd in shots.team.rounds[1:]:  # type: ignore[union-attr]
        assert rnd.diagnostics["solver"] == "random" and rnd.diagnostics["n_evaluations"] == 128


def test_hqcnbv_run_plans_a_team_with_the_hqc_team_formulation(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from hqcnbv.cli.main import main

    args = ["run", "--scene", "S4", "--resolution", "0.5", "--planner", "hqc", "--robots", "2",
            "--max-views", "3", "--iterations", "8", "--shots", "128"]
    assert main([*args, "--formulation", "team", "--out", str(tmp_path / "a")]) == 0
    assert "makespan to 95 %" in capsys.readouterr().out
    ep = Episode.load(tmp_path / "a" / "episode.json")
    same = _episode(SMALL)
    assert strip_timing(ep.to_dict())["views"] == strip_timing(same.to_dict())["views"]
    # the single-robot formulations are not team planners
    assert main([*args, "--formulation", "objective", "--out", str(tmp_path / "b")]) == 2
    assert "hqcnbv: --planner:" in capsys.readouterr().err
