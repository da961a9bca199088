"""``hqcnbv run --formulation objective`` end to end."""

from __future__ import annotations

from pathlib import Path

import pytest

from hqcnbv.cli.main import main
from hqcnbv.loop import Episode


def test_run_with_the_objective_formulation_on_s1(tmp_path: Path) -> None:
    out = tmp_path / "s1"
    assert main(["run", "--scene", "S1", "--planner", "hqc", "--formulation", "objective",
                 "--max-views", "4", "--seed", "2", "--out", str(out)]) == 0
    ep = Episode.load(out / "episode.json")
    opts = ep.planner["options"]
    assert (opts["formulation"], opts["optimizer"], opts["readout"]) == (
        "objective", "adam-adjoint", "lowest")
    assert len(ep.views) == 4 and ep.final_coverage > ep.views[0].coverage
    for v in ep.views[1:]:
        d = v.diagnostics
        assert d["formulation"] == "objective" and d["decision"]["gain"] > 0
        assert not v.fallback
    assert (out / "episode.png").stat().st_size > 1000


def test_formulation_flag_needs_the_hqc_planner(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--scene", "S1", "--planner", "greedy", "--formulation", "objective",
                 "--out", str(tmp_path / "g")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--formulation" in err[0]
    assert not (tmp_path / "g").exists()
