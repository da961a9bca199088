"""Paired views-to-coverage differences of one arm against others, from a stored results table.

Reads ``results.parquet`` (no re-running), pairs the runs of ``--arm`` and each ``--against``
arm of one experiment by (scene, seed), counts a run that never reaches a level at its view
budget (as the report does), and prints the mean paired difference with its 95 % bootstrap
interval, pooled over the experiment's scenes and over its generated scenes alone; then the same
for the path to the common coverage level (per scene, the highest level every run of the two
arms reached, at most 95 %, as the report reads paths).

Run: ``.venv/bin/python benchmarks/paired_views.py docs/reproduction/results.parquet
--experiment H --arm LA-inter --against Obj-CVaR,Greedy``
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hqcnbv.experiments.bootstrap import paired_difference
from hqcnbv.experiments.experiment_table import EXPERIMENTS
from hqcnbv.experiments.metrics import common_level, path_to
from hqcnbv.experiments.results import Results

LEVELS = (0.9, 0.95)
#: The cap of the common coverage level (the suite's stop level).
STOP_LEVEL = 0.95


def views_by_pair(res: Results, exp: str, arm: str, scenes: list[str], level: float
                  ) -> dict[int, float]:
    """Views to ``level`` (censored at the budget) by ``scene index * 1000 + seed``."""
    return {i * 1000 + r.seed_index: float(r.views_to_censored(level))
            for i, s in enumerate(scenes) for r in res.select(exp, arm, s)}


def paths_by_pair(res: Results, exp: str, arm: str, other: str, scenes: list[str]
                  ) -> tuple[dict[int, float], dict[int, float]]:
    """Path to each scene's common level of ``arm`` and ``other`` [units], by pair key."""
    mine: dict[int, float] = {}
    theirs: dict[int, float] = {}
    for i, s in enumerate(scenes):
        a, b = res.select(exp, arm, s), res.select(exp, other, s)
        level = common_level([*a, *b], cap=STOP_LEVEL)
        if level is None:
            continue
        for runs, out in ((a, mine), (b, theirs)):
            for r in runs:
                p = path_to(r, level)
                if p is not None:
                    out[i * 1000 + r.seed_index] = p
    return mine, theirs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("parquet", type=Path)
    ap.add_argument("--experiment", default="H")
    ap.add_argument("--arm", default="LA-inter")
    ap.add_argument("--against", default="Obj-CVaR,Greedy")
    a = ap.parse_args()
    res = Results.from_parquet(a.parquet)
    exp = next(e for e in EXPERIMENTS if e.id == a.experiment)
    groups = {"all scenes": list(exp.scenes),
              "generated scenes": [s for s in exp.scenes if s.startswith("gen:")]}
    for name, scenes in groups.items():
        if not scenes:
            continue
        for other in a.against.split(","):
            for level in LEVELS:
                mine = views_by_pair(res, exp.id, a.arm, scenes, level)
                theirs = views_by_pair(res, exp.id, other, scenes, level)
                iv = paired_difference(mine, theirs)
                text = "no pairs" if iv is None else iv.fmt(1, signed=True)
                print(f"{exp.id} {name} ({len(scenes)}): {a.arm} - {other}, views to "
                      f"{100 * level:g} %: {text} ({len(set(mine) & set(theirs))} pairs)")
            mine, theirs = paths_by_pair(res, exp.id, a.arm, other, scenes)
            iv = paired_difference(mine, theirs)
            text = "no pairs" if iv is None else iv.fmt(1, signed=True)
            print(f"{exp.id} {name} ({len(scenes)}): {a.arm} - {other}, path to the common "
                  f"level [units]: {text} ({len(set(mine) & set(theirs))} pairs)")


if __name__ == "__main__":
    main()
