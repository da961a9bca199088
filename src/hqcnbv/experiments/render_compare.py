"""Markdown of the comparison tables (:mod:`hqcnbv.experiments.compare`) in ``REPORT.md``: per
experiment, the means with 95 % intervals per scene and arm (pooled over scenes when there are
several), the paired differences to the reference arm, and the oracle bound's rows when the
experiment has one; arms that are ours or controls are marked.
"""

from __future__ import annotations

import math

from hqcnbv.experiments.bootstrap import Interval
from hqcnbv.experiments.compare import METRICS, POOLED, ArmRow, Comparison, Metric, judge
from hqcnbv.experiments.experiment_table import BOUND_PLANNER, Experiment, arm_title
from hqcnbv.experiments.results import Results
from hqcnbv.experiments.scenes import scene_label
from hqcnbv.experiments.tasks import SuiteConfig

__all__ = ["cell", "diff_cell", "comparison_lines", "difference_lines", "bound_lines",
           "levels_text"]



def cell(iv: Interval | None, metric: Metric) -> str:
    """A mean with its interval, e.g. ``"84.3 [82.0, 86.5]"``; ``"n/a"`` without data."""
    if iv is None or not math.isfinite(iv.estimate):
        return "n/a"
    return iv.fmt(metric.digits, metric.scale)


def diff_cell(iv: Interval | None, metric: Metric) -> str:
    """A paired difference with its interval and what it means for the arm."""
    if iv is None or not math.isfinite(iv.estimate):
        return "n/a"
    word = judge(iv, metric)
    return iv.fmt(metric.digits, metric.scale, signed=True) + (f" ({word})" if word else "")


def levels_text(comp: Comparison, scene: str) -> str:
    """``"at 87.1 %, over 53.2 units"``: where a scene's path metrics are read."""
    lv = comp.levels.get(scene)
    if lv is None or lv.level is None:
        return "no runs"
    path = "n/a" if lv.path is None else f"{lv.path:.1f} units"
    return f"common level {100 * lv.level:.1f} %, common path {path}"


_POOLED_NOTE = "pooled over scenes, cluster bootstrap: scenes resampled, seeds within them"


def _scene_title(scene: str) -> str:
    if scene == POOLED:
        return "pooled"
    if scene.startswith(POOLED + ":"):
        return f"pooled, {scene.split(':', 1)[1]} scenes"
    return scene_label(scene)


def _row_cells(row: ArmRow) -> list[str]:
    cells = []
    for m in METRICS:
        c = cell(row.means.get(m.key), m)
        if m.key in row.reached:
            c += f" ({row.reached[m.key]}/{row.runs})"
        cells.append(c)
    return cells


def comparison_lines(comp: Comparison) -> list[str]:
    """The table of means with intervals, per scene (and pooled), every arm."""
    head = ["scene", "arm", "runs"] + [m.title for m in METRICS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    pooled = sorted({r.scene for r in comp.rows if r.scene.startswith(POOLED + ":")})
    scenes = [*comp.scenes, *([POOLED] if len(comp.scenes) > 1 else []), *pooled]
    for scene in scenes:
        for arm in comp.arms:
            row = comp.row(arm, scene)
            if row is None:
                continue
            if row.runs == 0:
                lines.append(f"| {_scene_title(scene)} | {arm_title(arm)} | 0 | "
                             + " | ".join("no data" for _ in METRICS) + " |")
                continue
            lines.append(f"| {_scene_title(scene)} | {arm_title(arm)} | {row.runs} | "
                         + " | ".join(_row_cells(row)) + " |")
    lines.append("")
    lines.append("Path metrics per scene: " + "; ".join(
        f"{scene_label(s)}: {levels_text(comp, s)}" for s in comp.scenes) + ".")
    return lines


def difference_lines(comp: Comparison) -> list[str]:
    """Paired differences ``arm - reference`` (pooled over scenes, or the one scene)."""
    scene = POOLED if len(comp.scenes) > 1 else (comp.scenes[0] if comp.scenes else POOLED)
    head = ["arm"] + [m.title for m in METRICS]
    lines = [f"Paired differences to {arm_title(comp.reference)} "
             f"({_POOLED_NOTE if scene == POOLED else scene}; "
             "mean of arm - reference [95 % CI], the path metrics of each pair read at the "
             "level and path common to the two arms; better / worse when the interval "
             "excludes 0):",
             "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for arm in comp.arms:
        if arm == comp.reference:
            continue
        row = comp.row(arm, scene)
        if row is None:
            continue
        lines.append(f"| {arm_title(arm)} | "
                     + " | ".join(diff_cell(row.diffs.get(m.key), m) for m in METRICS) + " |")
    return lines


def bound_lines(results: Results, exp: Experiment, suite: SuiteConfig) -> list[str]:
    """The oracle bound's rows (views needed per level, and the proven lower bound)."""
    if not any(a.planner == BOUND_PLANNER for a in exp.arms):
        return []
    lines = ["Oracle bound (offline, the whole map known; views needed, proven lower bound):", ""]
    for scene in exp.scenes:
        if not results.has_bound(exp.id, scene):
            lines.append(f"- {scene_label(scene)}: no data")
            continue
        parts = []
        for lv in suite.oracle_levels:
            b = results.bound_row(exp.id, scene, lv)
            parts.append(f"{100 * lv:g} %: " + ("unknown" if b is None or b.views is None else
                                                f"{b.views} (lower bound {b.lower_bound})"))
        lines.append(f"- {scene_label(scene)}: " + ", ".join(parts))
    return lines
