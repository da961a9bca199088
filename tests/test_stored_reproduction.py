"""The stored reproduction (docs/reproduction/) is what its stored results.parquet rebuilds."""

from __future__ import annotations

import json
from pathlib import Path

from hqcnbv.cli.main import main

STORED = Path(__file__).parents[1] / "docs" / "reproduction"


def test_stored_report_equals_the_one_rebuilt_from_the_stored_parquet(tmp_path: Path) -> None:
    assert main(["report", "--results", str(STORED / "results.parquet"), str(tmp_path)]) == 0
    assert (tmp_path / "REPORT.md").read_text(encoding="utf-8") == (
        STORED / "REPORT.md").read_text(encoding="utf-8")
    rebuilt = json.loads((tmp_path / "claims.json").read_text(encoding="utf-8"))
    assert rebuilt == json.loads((STORED / "claims.json").read_text(encoding="utf-8"))
