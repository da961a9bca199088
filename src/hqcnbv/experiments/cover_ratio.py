"""Views against the oracle's cover: per arm and scene kind, a planner's views to a coverage
level divided by the views the oracle bound's cover of the known map needs for it
(:func:`cover_ratio_lines`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hqcnbv.experiments.bootstrap import Interval, cluster_paired_difference, mean_interval
from hqcnbv.experiments.compare import kind_of
from hqcnbv.experiments.experiment_table import BOUND_PLANNER, Experiment, arm_title
from hqcnbv.experiments.results import Results

__all__ = ["cover_ratios", "cover_ratio_lines"]


def cover_ratios(results: Results, exp: Experiment, arm: str, scenes: Sequence[str],
                 level: float) -> tuple[dict[str, dict[int, float]], int]:
    """Per scene, the ratio of ``arm``'s views to ``level`` to the oracle cover's views for
    it, by seed (runs that reach the level, on scenes whose cover reaches it), and the number
    of runs on those scenes."""
    out: dict[str, dict[int, float]] = {}
    n = 0
    for s in scenes:
        cover = results.bound_views(exp.id, s, level)
        if cover is None or cover <= 0:
            continue
        runs = results.select(exp.id, arm, s)
        n += len(runs)
        out[s] = {r.seed_index: v / cover for r in runs if (v := r.views_to(level)) is not None}
    return out, n


def _cluster_mean(by_scene: dict[str, dict[int, float]]) -> Interval | None:
    groups = {s: v for s, v in by_scene.items() if v}
    if len(groups) < 2:
        return mean_interval([x for v in groups.values() for x in v.values()]) if groups \
            else None
    return cluster_paired_difference(groups, {s: dict.fromkeys(v, 0.0)
                                              for s, v in groups.items()})


def cover_ratio_lines(results: Results, exp: Experiment, level: float = 0.95) -> list[str]:
    """The table of views to ``level`` over the oracle cover's (Markdown lines; none without
    an oracle arm or a bound that reaches the level).

    Notes
    -----
    Per arm and scene kind: the runs that reached ``level`` out of the runs on scenes whose
    cover reaches it, the mean ratio over scenes (each scene the mean of its runs' ratios)
    with its cluster-bootstrap 95 % interval (scenes resampled, seeds within them), and the
    median ratio over runs. The cover is the oracle bound's smallest cover found (an upper
    bound on the optimum; :mod:`hqcnbv.planners.oracle`), counted from the scene's own start
    view while the runs start from their random starts, and a run that never reaches the
    level has no ratio (the count says how many did): read a ratio as an estimate for the
    runs that finish, not for all.
    """
    if not any(a.planner == BOUND_PLANNER for a in exp.arms):
        return []
    kinds: dict[str, list[str]] = {}
    for s in exp.scenes:
        if results.bound_views(exp.id, s, level) is not None:
            kinds.setdefault(kind_of(s), []).append(s)
    if not kinds:
        return []
    L = [f"Views to {100 * level:g} % over the oracle cover's views for it (per kind: runs "
         "that reached the level; mean over scenes with its cluster-bootstrap 95 % interval; "
         "median over runs):", "",
         "| arm | kind | reached | mean ratio | median ratio |", "|---|---|---|---|---|"]
    for a in exp.arms:
        if a.planner == BOUND_PLANNER:
            continue
        for kind, scenes in kinds.items():
            by_scene, n = cover_ratios(results, exp, a.label, scenes, level)
            flat = [x for v in by_scene.values() for x in v.values()]
            iv = _cluster_mean(by_scene)
            mean = "–" if iv is None else iv.fmt(2)
            median = f"{float(np.median(flat)):.2f}" if flat else "–"
            L.append(f"| {arm_title(a.label)} | {kind} | {len(flat)}/{n} | {mean} | {median} |")
    return L
