"""The figures of the reproduction report (PNG), drawn from the results table alone through
:class:`matplotlib.figure.Figure` (imported lazily; no pyplot state, no display needed).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.experiments.compare import Comparison, compare
from hqcnbv.experiments.experiment_table import (
    BOUND_PLANNER,
    CONTROL_ARMS,
    FIGURE_NAMES,
    TEAM_PLANNERS,
    Experiment,
    arm_title,
)
from hqcnbv.experiments.metrics import efficiency_at, path_to
from hqcnbv.experiments.reportdata import ReportData, ReportFigures
from hqcnbv.experiments.results import Results, RunSeries
from hqcnbv.experiments.scenes import resolve_scene, scene_label
from hqcnbv.experiments.stats import SMOOTH_WINDOW
from hqcnbv.experiments.tasks import SuiteConfig
from hqcnbv.experiments.team import makespan_summary, team_sizes
from hqcnbv.foundation.io import atomic_path
from hqcnbv.loop.episode import Episode
from hqcnbv.plotting.episode import plot_strip
from hqcnbv.world.scene import Scene

__all__ = [
    "coverage_figure",
    "convergence_figure",
    "metrics_figure",
    "samples_figure",
    "team_figure",
    "convergence_curves",
    "write_report_figures",
]

log = logging.getLogger(__name__)

_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f")


#: Panels per row of a figure; more panels wrap onto further rows.
MAX_COLUMNS = 4


def _figure(n_panels: int, *, width: float = 4.2, height: float = 3.4) -> tuple[Any, list[Any]]:
    from matplotlib.figure import Figure

    cols = max(1, min(n_panels, MAX_COLUMNS))
    rows = max(1, -(-n_panels // cols))
    fig = Figure(figsize=(width * cols, height * rows))
    axes = list(fig.subplots(rows, cols, squeeze=False).ravel())
    for ax in axes[n_panels:]:
        ax.set_visible(False)
    # fixed margins: a layout engine costs seconds per figure on a busy machine
    top = 1 - 0.56 / (height * rows)
    fig.subplots_adjust(left=0.6 / (width * cols), right=1 - 0.15 / (width * cols),
                        bottom=0.5 / (height * rows), top=top, wspace=0.3,
                        hspace=0.45 if rows > 1 else 0.2)
    return fig, axes[:n_panels]


def _save(fig: Any, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=100)
    return path


def _band(ax: Any, x: np.ndarray, curves: np.ndarray, color: str, label: str,
          style: str = "-") -> None:
    mean = curves.mean(axis=0)
    std = curves.std(axis=0, ddof=1) if curves.shape[0] > 1 else np.zeros_like(mean)
    ax.plot(x, mean, style, color=color, label=f"{label} (n={curves.shape[0]})", lw=1.6)
    ax.fill_between(x, mean - std, mean + std, color=color, alpha=0.18, lw=0)


def coverage_figure(results: Results, experiment: Experiment, suite: SuiteConfig,
                    path: str | Path, *, level_line: float | None = 0.9) -> Path:
    """Coverage [%] against views, mean and a one-std band over seeds, one panel per scene.

    Arms without finished runs are listed in the legend as missing; the oracle bound (if the
    experiment has one) is drawn as vertical lines at the views it needs for each level.
    """
    fig, axes = _figure(len(experiment.scenes))
    for ax, scene in zip(axes, experiment.scenes, strict=True):
        n = suite.views_for(scene, experiment)
        x = np.arange(1, n + 1)
        ci = 0
        for arm in experiment.arms:
            if arm.planner == BOUND_PLANNER:
                for j, level in enumerate(suite.oracle_levels):
                    v = results.bound_views(experiment.id, scene, level)
                    if v is not None:
                        ax.axvline(v, color="k", ls=(0, (1, 1 + j)), lw=1.0,
                                   label=f"oracle {100 * level:g} %: {v} views")
                continue
            color = _COLORS[ci % len(_COLORS)]
            ci += 1
            runs = results.select(experiment.id, arm.label, scene)
            if not runs:
                ax.plot([], [], color=color, label=f"{arm.label} (missing)")
                continue
            curves = 100.0 * np.asarray([r.curve(n) for r in runs])
            style = "--" if arm.label in CONTROL_ARMS else "-"
            _band(ax, x, curves, color, arm_title(arm.label), style)
        if level_line is not None:
            ax.axhline(100 * level_line, color="0.6", lw=0.8, ls=":")
        ax.set_title(f"{experiment.id} {scene_label(scene)}")
        ax.set_xlabel("views")
        ax.set_ylabel("coverage [%]")
        ax.set_ylim(0, 100)
        ax.set_xlim(1, n)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle(f"{experiment.title} ({experiment.figure})" if experiment.figure
                 else experiment.title, fontsize=10)
    return _save(fig, Path(path))


def convergence_curves(results: Results, experiment: str, arm: str, scene: str
                       ) -> np.ndarray:
    """Per-run mean smoothed normalised gap against iteration, shape ``(runs, iterations)``.

    Each run's curve (:func:`~hqcnbv.experiments.stats.run_gap_curve`, stored in the results
    table) is padded with its last value to the longest run's.
    """
    per_run = [r.gap_curve for r in results.select(experiment, arm, scene)
               if r.gap_curve is not None and r.gap_curve.size]
    if not per_run:
        return np.zeros((0, 0))
    n = max(len(c) for c in per_run)
    return np.asarray([np.pad(c, (0, n - len(c)), mode="edge") for c in per_run])


def convergence_figure(results: Results, experiment: Experiment, path: str | Path) -> Path:
    """Smoothed normalised gap against iteration, mean and one-std band over runs."""
    fig, axes = _figure(len(experiment.scenes))
    for ax, scene in zip(axes, experiment.scenes, strict=True):
        for i, arm in enumerate(experiment.arms):
            color = _COLORS[i % len(_COLORS)]
            curves = convergence_curves(results, experiment.id, arm.label, scene)
            if curves.size == 0:
                ax.plot([], [], color=color, label=f"{arm.label} (no traces)")
                continue
            _band(ax, np.arange(1, curves.shape[1] + 1), curves, color, arm.label)
        ax.set_title(f"{experiment.id} {scene}")
        ax.set_xlabel("iteration")
        ax.set_ylabel("normalised gap (c - E0)/(c0 - E0)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{experiment.title} ({experiment.figure}); smoothing window "
                 f"{SMOOTH_WINDOW}", fontsize=10)
    return _save(fig, Path(path))


def metrics_figure(results: Results, experiment: Experiment, suite: SuiteConfig,
                   path: str | Path, comparison: Comparison | None = None) -> Path:
    """Bars of path length [units] and efficiency [%/unit] at each scene's common coverage
    level (:mod:`hqcnbv.experiments.metrics`), mean and one std over seeds, per arm."""
    fig, axes = _figure(2, width=max(5.5, 1.4 * len(experiment.scenes)))
    arms = [a for a in experiment.arms if a.planner != BOUND_PLANNER]
    width = 0.8 / max(1, len(arms))
    comp = comparison or compare(results, experiment, stop_level=suite.stop_level)

    def metric(r: RunSeries, which: int, level: float | None) -> float:
        v = None if level is None else (path_to(r, level) if which == 0
                                        else efficiency_at(r, level))
        return math.nan if v is None else v

    for which, ax in enumerate(axes):
        for i, arm in enumerate(arms):
            means, stds = [], []
            for scene in experiment.scenes:
                level = comp.levels[scene].level if scene in comp.levels else None
                vals = [metric(r, which, level)
                        for r in results.select(experiment.id, arm.label, scene)]
                vals = [v for v in vals if math.isfinite(v)]
                means.append(float(np.mean(vals)) if vals else math.nan)
                stds.append(float(np.std(vals, ddof=1)) if len(vals) > 1 else 0.0)
            xs = np.arange(len(experiment.scenes)) + (i - (len(arms) - 1) / 2) * width
            ax.bar(xs, np.nan_to_num(means), width, yerr=stds, capsize=2,
                   color=_COLORS[i % len(_COLORS)], label=arm_title(arm.label))
        ax.set_xticks(np.arange(len(experiment.scenes)),
                      [scene_label(s) for s in experiment.scenes])
        ax.set_ylabel("path length [units]" if which == 0 else "efficiency [% coverage / unit]")
        ax.set_title(("(a) path length" if which == 0 else "(b) exploration efficiency")
                     + " at the common coverage level")
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=7)
    levels = ", ".join(f"{scene_label(s)} {100 * lv.level:.1f} %"
                       for s, lv in comp.levels.items() if lv.level is not None)
    fig.suptitle(f"{experiment.id}: path length and efficiency (Fig. 7); levels {levels}",
                 fontsize=9)
    return _save(fig, Path(path))


def team_figure(results: Results, experiment: Experiment, path: str | Path, *,
                level: float = 0.95) -> Path:
    """The team experiment: per team planner, the median makespan to ``level`` over the runs
    that reach it (left) and the share of runs that reach it (right), against team size."""
    sizes = team_sizes(results, experiment)
    fig, (left, right) = _figure(2)
    for i, name in enumerate(TEAM_PLANNERS):
        rows = [(k, *makespan_summary(results, experiment, name, k, level)) for k in sizes]
        rows = [r for r in rows if r[1]]
        if not rows:
            continue
        color = _COLORS[i % len(_COLORS)]
        ks = [k for k, *_ in rows]
        left.plot(ks, [np.nan if m is None else m for *_, m in rows], "o-", color=color,
                  label=name)
        right.plot(ks, [100.0 * hit / n for _, n, hit, _ in rows], "o-", color=color,
                   label=name)
    for ax, ylabel in ((left, f"median makespan to {100 * level:g} % [units]"),
                       (right, f"runs reaching {100 * level:g} % [%]")):
        ax.set_xscale("log", base=2)
        ax.set_xticks(sizes, [str(k) for k in sizes])
        ax.set_xlabel("robots K")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    left.legend(fontsize=7)
    fig.suptitle(experiment.title, fontsize=10)
    return _save(fig, Path(path))


def samples_figure(scene: Scene, episode: Episode, views: Sequence[int], path: str | Path
                   ) -> Path:
    """Panels after the chosen views (:func:`hqcnbv.plotting.plot_strip`); views beyond the
    episode are left out (its last view if none is left)."""
    views = [k for k in views if 1 <= k <= len(episode.views)] or [len(episode.views)]
    return _save(plot_strip(scene, episode, views=list(views)), Path(path))


def _samples(data: ReportData, exp: Experiment, figures: list[tuple[str, Path]]) -> str | None:
    """Draw the sample panels of every arm and scene of ``exp`` (each arm's first seed)."""
    views = [v for group in data.suite.sample_views for v in group]
    used = None
    for scene in exp.scenes:
        for arm in exp.arms:
            runs = [r for r in data.results.select(exp.id, arm.label, scene)
                    if r.run_id in data.results.episodes]
            if not runs:
                continue
            run = min(runs, key=lambda r: r.seed_index)
            ep = Episode.from_dict(data.results.episodes[run.run_id])
            task = next((t for t in data.tasks if t.id == run.run_id), None)
            resolution = None if task is None else task.config.get("resolution")
            sc = resolve_scene(scene, resolution)
            name = FIGURE_NAMES.get(exp.id, "{scene}_samples.png").format(scene=scene)
            if len(exp.arms) > 1:
                name = name.replace(".png", f"_{arm.label}.png")
            figures.append((exp.id, samples_figure(sc, ep, views, data.out_dir / name)))
            used = "plot_strip"
    return used


def write_report_figures(data: ReportData) -> ReportFigures:
    """Draw the figures of every selected experiment into ``data.out_dir``.

    A figure that fails is logged and left out, so that the report is still written.

    Notes
    -----
    This is the ``figures`` argument that ``hqcnbv report`` and ``hqcnbv reproduce`` pass to
    :func:`hqcnbv.experiments.report.build_report`. File names come from
    :data:`hqcnbv.experiments.experiment_table.FIGURE_NAMES`.
    """
    out, suite, results = data.out_dir, data.suite, data.results
    figures: list[tuple[str, Path]] = []
    samples_used = "none"
    for exp in suite.selected():
        try:
            if exp.kind == "coverage":
                name = FIGURE_NAMES.get(exp.id, f"{exp.id}_coverage.png")
                figures.append((exp.id, coverage_figure(results, exp, suite, out / name)))
                metrics = FIGURE_NAMES.get(f"{exp.id}-metrics")
                if metrics is not None:
                    figures.append((exp.id, metrics_figure(results, exp, suite, out / metrics,
                                                           data.comparisons.get(exp.id))))
            elif exp.kind == "convergence":
                name = FIGURE_NAMES.get(exp.id, f"{exp.id}_convergence.png")
                figures.append((exp.id, convergence_figure(results, exp, out / name)))
            elif exp.kind == "samples":
                samples_used = _samples(data, exp, figures) or samples_used
            elif exp.kind == "team" and team_sizes(results, exp):
                name = FIGURE_NAMES.get(exp.id, f"{exp.id}_team.png")
                figures.append((exp.id, team_figure(results, exp, out / name)))
        except Exception:  # noqa: BLE001 - a broken figure must not lose the report
            log.exception("figure of %s failed", exp.id)
    return ReportFigures(tuple(figures), samples_used)
