"""Views against the oracle's cover: the ratio table reads each run's views to the level over
its scene's cover, per kind."""

from __future__ import annotations

import numpy as np

from hqcnbv.experiments.cover_ratio import cover_ratio_lines, cover_ratios
from hqcnbv.experiments.experiment_table import Arm, Experiment
from hqcnbv.experiments.results import BoundRow, Results, RunSeries


def _run(scene: str, seed: int, views_to_95: int | None) -> RunSeries:
    n = 30
    cov = np.linspace(0.1, 0.9, n)
    if views_to_95 is not None:
        cov[views_to_95 - 1:] = 0.96
    nan = np.full(n, np.nan)
    return RunSeries(f"{scene}-{seed}", scene, "tour", "", "{}", seed, n, "coverage",
                     (("H", "Tour"),), cov, np.arange(n, dtype=float), nan, nan, nan, nan)


def test_ratio_is_views_over_the_cover_per_kind_and_counts_runs_that_reach() -> None:
    scenes = ("gen:rooms:1", "gen:rooms:2", "gen:maze:3")
    covers = {"gen:rooms:1": 10, "gen:rooms:2": 20, "gen:maze:3": 8}
    bounds = [BoundRow(f"b{s}", s, (("H", "oracle"),), 0.95, v) for s, v in covers.items()]
    runs = [_run("gen:rooms:1", 0, 15), _run("gen:rooms:1", 1, 20), _run("gen:rooms:2", 0, 20),
            _run("gen:maze:3", 0, None), _run("gen:maze:3", 1, 12)]
    results = Results(runs, bounds, [])
    exp = Experiment("H", "t", "", scenes, (Arm("Tour", "tour"), Arm("oracle", "oracle")))
    by_scene, n = cover_ratios(results, exp, "Tour", scenes[:2], 0.95)
    assert n == 3 and by_scene == {"gen:rooms:1": {0: 1.5, 1: 2.0}, "gen:rooms:2": {0: 1.0}}
    text = "\n".join(cover_ratio_lines(results, exp))
    # rooms: scenes' means 1.75 and 1.0, their mean 1.375; maze: one run of two reached, 1.5
    assert "| Tour (ours) | rooms | 3/3 | 1.38 [" in text
    assert "| Tour (ours) | maze | 1/2 | 1.50 (n=1) | 1.50 |" in text
    assert cover_ratio_lines(results, Experiment("H", "t", "", scenes, (Arm("Tour", "tour"),))
                             ) == []
