"""results.parquet: typed round trip, metadata, Results.to_dataframe, and a report rebuilt from
the parquet alone equal to the one built from the runs (on the --quick sweep)."""

from __future__ import annotations

import argparse
import builtins
import csv
import json
import math
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hqcnbv.cli import report as report_cli
from hqcnbv.cli import reproduce as reproduce_cli
from hqcnbv.errors import ConfigError
from hqcnbv.experiments import Results, quick_suite
from hqcnbv.experiments.readme import readme_table_from
from hqcnbv.experiments.rows import CSV_COLUMNS, TABLE_COLUMNS
from hqcnbv.experiments.store import (
    Stored,
    read_parquet,
    rows_to_table,
    table_to_rows,
    write_parquet,
)


def _rows() -> list[dict[str, Any]]:
    base = {c: "" for c in CSV_COLUMNS}
    run = {**base, "run_id": "r1", "status": "ok", "kind": "episode", "scene": "gen:maze:1000004",
           "planner": "hqc", "engine": "statevector", "options": '{"a":1}',
           "memberships": "H:HQC-NBV E5:HQC-NBV", "seed_index": "3", "max_views": "40",
           "n_views": "2", "terminated_by": "max_views", "wall_time_s": "1.25",
           "package_version": "0.1.0"}
    return [
        {**run, "view": "1", "coverage": "0.1", "path_length": "0.0", "fallback": "0",
         "plan_time_s": "0.0", "gap_curve": [1.0, 0.5, 0.25]},
        {**run, "view": "2", "coverage": repr(1 / 3), "path_length": "3.5", "fallback": "1",
         "plan_time_s": "0.06", "final_gap": "0.2", "evaluations": "20"},
        {**base, "run_id": "b1", "status": "ok", "kind": "bound", "scene": "S1",
         "planner": "oracle", "memberships": "E4:oracle", "seed_index": "0", "level": "0.9",
         "view": "8", "lower_bound": "7"},
        {**base, "run_id": "f1", "status": "failed", "kind": "episode", "scene": "S2",
         "planner": "ghost", "memberships": "E5:Ghost", "seed_index": "0", "max_views": "40",
         "error": "UnknownNameError: no planner 'ghost'"},
    ]


def test_rows_round_trip_through_a_typed_table() -> None:
    rows = _rows()
    table = rows_to_table(rows)
    assert table.column_names == list(TABLE_COLUMNS)
    assert str(table.schema.field("coverage").type) == "double"
    assert str(table.schema.field("seed_index").type) == "int64"
    assert str(table.schema.field("fallback").type) == "bool"
    assert table.column("view").null_count == 1  # the failed run has no view
    back = table_to_rows(table)
    assert back[1]["coverage"] == repr(1 / 3) and back[1]["fallback"] == "1"
    assert back[1]["evaluations"] == "20.0" and back[0]["gap_curve"] == [1.0, 0.5, 0.25]
    assert back[3]["error"] == rows[3]["error"] and back[3]["coverage"] == ""
    a, b = Results.from_rows(rows), Results.from_table(table)
    (ra,), (rb,) = a.runs, b.runs
    assert ra.run_id == rb.run_id == "r1" and ra.memberships == (("H", "HQC-NBV"),
                                                                 ("E5", "HQC-NBV"))
    np.testing.assert_array_equal(ra.coverage, rb.coverage)
    np.testing.assert_array_equal(rb.gap_curve, [1.0, 0.5, 0.25])
    assert rb.wall_time_s == 1.25 and rb.package_version == "0.1.0"
    assert b.bounds[0].views == 8 and b.bounds[0].lower_bound == 7
    assert b.failed[0]["planner"] == "ghost"


def test_parquet_file_keeps_the_table_and_the_metadata(tmp_path: Path) -> None:
    suite = quick_suite(only=("E5",))
    episode = {"scene": {"name": "S1"}, "planner": {"name": "random"}, "seed": 0,
               "coverage_target": 0.9, "max_views": 2, "terminated_by": "max_views",
               "package_version": "0.1.0",
               "views": [{"x": 1.0, "y": 1.0, "theta": 0.0, "coverage": 0.1, "path_length": 0.0,
                          "step_length": 0.0, "fallback": False, "plan_time_s": 0.0}]}
    stored = Stored(suite, (), ({"started_utc": "x", "wall_time_s": 3.5},), {"r1": episode})
    path = write_parquet(tmp_path / "results.parquet", rows_to_table(_rows()), stored)
    table, back = read_parquet(path)
    assert table.equals(rows_to_table(_rows()))
    assert back.suite == suite and back.sessions == stored.sessions
    assert back.episodes == stored.episodes
    res = Results.from_parquet(path)
    assert res.episodes == {"r1": episode}


def test_unreadable_files_are_config_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read"):
        read_parquet(tmp_path / "missing.parquet")
    junk = tmp_path / "junk.parquet"
    junk.write_text("not parquet")
    with pytest.raises(ConfigError, match="cannot read"):
        read_parquet(junk)
    import pyarrow.parquet as pq

    plain = tmp_path / "plain.parquet"
    pq.write_table(rows_to_table(_rows()), plain)
    with pytest.raises(ConfigError, match="not an hqcnbv results table"):
        read_parquet(plain)


def test_to_dataframe_is_the_stored_table(tmp_path: Path, monkeypatch) -> None:
    pytest.importorskip("pandas")
    path = write_parquet(tmp_path / "r.parquet", rows_to_table(_rows()),
                         Stored(quick_suite(only=("E5",)), ()))
    df = Results.from_parquet(path).to_dataframe()
    assert list(df.columns) == list(TABLE_COLUMNS) and len(df) == 4
    assert df["coverage"].iloc[1] == pytest.approx(1 / 3) and math.isnan(df["coverage"].iloc[3])
    with pytest.raises(ConfigError, match="not read from a table"):
        Results([], [], []).to_dataframe()
    real_import = builtins.__import__

    def no_pandas(name: str, *args: Any, **kwargs: Any) -> Any:
        if name == "pandas":
            raise ImportError("no pandas")
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "pandas")
    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(ConfigError, match="needs pandas"):
        Results.from_parquet(path).to_dataframe()


# ---------------------------------------------------------------- the --quick sweep

def _cli(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="hqcnbv")
    sub = parser.add_subparsers()
    reproduce_cli.register(sub)
    report_cli.register(sub)
    args = parser.parse_args(list(argv))
    return int(args.func(args))


@pytest.mark.slow
def test_report_rebuilt_from_the_parquet_equals_the_report(quick_sweep: Path, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                          capsys) -> None:
    """The --quick sweep's report rebuilt from its parquet alone, byte for byte, with the
    figures of every kind (convergence, coverage with metrics, samples, held-out)."""
    out = quick_sweep
    # compressed: smaller than the CSV though it also holds the suite, tasks and episodes
    assert (out / "results.parquet").stat().st_size < (out / "results.csv").stat().st_size
    # the report needs nothing but the parquet: move it away from runs/
    alone = tmp_path / "alone"
    alone.mkdir()
    shutil.copy(out / "results.parquet", alone / "results.parquet")
    assert _cli("report", "--results", str(alone / "results.parquet")) == 0
    assert (alone / "REPORT.md").read_text() == (out / "REPORT.md").read_text()
    assert json.loads((alone / "claims.json").read_text()) == \
        json.loads((out / "claims.json").read_text())
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert {"fig4_convergence.png", "fig6_comparison.png", "fig7_metrics.png",
            "fig5_samples_S1.png", "fig_heldout.png"} <= set(pngs)
    assert sorted(p.name for p in alone.glob("*.png")) == pngs
    for name in pngs:
        assert (alone / name).read_bytes() == (out / name).read_bytes(), name
    assert not (alone / "results.csv").exists()
    # the parquet holds the same numbers as results.csv
    with open(out / "results.csv", newline="") as fh:
        csv_rows = list(csv.DictReader(fh))
    table, _ = read_parquet(out / "results.parquet")
    assert table.num_rows == len(csv_rows)
    assert [float(r["coverage"]) for r in csv_rows if r["coverage"]] == \
        [c for c in table.column("coverage").to_pylist() if c is not None]
    # and the summary table the README copies
    capsys.readouterr()
    assert _cli("report", "--readme-table", str(out)) == 0
    printed = capsys.readouterr().out
    assert printed == readme_table_from(out) and "| Greedy (ours) |" in printed
    assert "held-out: views to 90 %" in printed
