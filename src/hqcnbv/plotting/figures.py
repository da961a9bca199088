"""The figures of the reproduction report (PNG), drawn from the results table and run records.

:func:`write_report_figures` draws every figure of a report into the sweep directory; it is
the ``figures`` argument that ``hqcnbv report`` and ``hqcnbv reproduce`` pass to
:func:`hqcnbv.experiments.report.build_report`. File names come from
:data:`hqcnbv.experiments.table.FIGURE_NAMES`. matplotlib is imported lazily and used through
:class:`matplotlib.figure.Figure` (no pyplot state, no display needed).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.experiments.report import ReportData, ReportFigures
from hqcnbv.experiments.results import Results, RunSeries
from hqcnbv.experiments.stats import SMOOTH_WINDOW, smooth, trace_gaps
from hqcnbv.experiments.table import BOUND_PLANNER, CONTROL_ARMS, FIGURE_NAMES, Experiment
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec
from hqcnbv.foundation.io import atomic_path
from hqcnbv.loop.episode import Episode
from hqcnbv.plotting.episode import plot_strip
from hqcnbv.world.scene import Scene, load_scene

__all__ = [
    "coverage_figure",
    "convergence_figure",
    "metrics_figure",
    "samples_figure",
    "convergence_curves",
    "write_report_figures",
]

log = logging.getLogger(__name__)

_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f")


def _figure(n_panels: int, *, width: float = 4.2, height: float = 3.4) -> tuple[Any, list[Any]]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * n_panels, height))
    axes = fig.subplots(1, n_panels, squeeze=False)[0]
    # fixed margins: a layout engine costs seconds per figure on a busy machine
    fig.subplots_adjust(left=0.6 / (width * n_panels), right=1 - 0.15 / (width * n_panels),
                        bottom=0.15, top=0.84, wspace=0.3)
    return fig, list(axes)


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
            _band(ax, x, curves, color, arm.label, style)
        if level_line is not None:
            ax.axhline(100 * level_line, color="0.6", lw=0.8, ls=":")
        ax.set_title(f"{experiment.id} {scene}")
        ax.set_xlabel("views")
        ax.set_ylabel("coverage [%]")
        ax.set_ylim(0, 100)
        ax.set_xlim(1, n)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle(f"{experiment.title} ({experiment.figure})" if experiment.figure
                 else experiment.title, fontsize=10)
    return _save(fig, Path(path))


def convergence_curves(records: Mapping[str, Mapping[str, Any]], tasks: Sequence[TaskSpec],
                       experiment: str, arm: str, scene: str) -> np.ndarray:
    """Per-run mean smoothed normalised gap against iteration, shape ``(runs, iterations)``.

    Every planning step's cost trace is normalised (:func:`~.results.trace_gaps`), smoothed
    (trailing window :data:`~.results.SMOOTH_WINDOW`), padded with its last value to the
    longest trace, and averaged over the steps of a run.
    """
    per_run = []
    for t in tasks:
        if (experiment, arm) not in t.memberships or t.scene != scene:
            continue
        rec = records.get(t.id)
        if not rec or rec.get("status") != "ok" or not rec.get("episode"):
            continue
        traces = []
        for v in rec["episode"]["views"]:
            d = v.get("diagnostics") or {}
            if d.get("cost_trace") and d.get("ground_energy") is not None:
                g = trace_gaps(d["cost_trace"], float(d["ground_energy"]))
                if g is not None and np.all(np.isfinite(g)):
                    traces.append(smooth(g, SMOOTH_WINDOW))
        if traces:
            n = max(len(tr) for tr in traces)
            padded = np.asarray([np.pad(tr, (0, n - len(tr)), mode="edge") for tr in traces])
            per_run.append(padded.mean(axis=0))
    if not per_run:
        return np.zeros((0, 0))
    n = max(len(c) for c in per_run)
    return np.asarray([np.pad(c, (0, n - len(c)), mode="edge") for c in per_run])


def convergence_figure(records: Mapping[str, Mapping[str, Any]], tasks: Sequence[TaskSpec],
                       experiment: Experiment, path: str | Path) -> Path:
    """Smoothed normalised gap against iteration, mean and one-std band over runs."""
    fig, axes = _figure(len(experiment.scenes))
    for ax, scene in zip(axes, experiment.scenes, strict=True):
        for i, arm in enumerate(experiment.arms):
            color = _COLORS[i % len(_COLORS)]
            curves = convergence_curves(records, tasks, experiment.id, arm.label, scene)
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
                   path: str | Path) -> Path:
    """Bars of total path length [units] and efficiency [%/unit] per scene and arm."""
    fig, axes = _figure(2, width=5.5)
    arms = [a for a in experiment.arms if a.planner != BOUND_PLANNER]
    width = 0.8 / max(1, len(arms))
    level = suite.stop_level

    def metric(r: RunSeries, which: int) -> float:
        if which == 0:
            return r.path_at_stop(level)
        e = r.efficiency(level)
        return math.nan if e is None else e

    for which, ax in enumerate(axes):
        for i, arm in enumerate(arms):
            means, stds = [], []
            for scene in experiment.scenes:
                vals = [metric(r, which) for r in results.select(experiment.id, arm.label, scene)]
                vals = [v for v in vals if math.isfinite(v)]
                means.append(float(np.mean(vals)) if vals else math.nan)
                stds.append(float(np.std(vals, ddof=1)) if len(vals) > 1 else 0.0)
            xs = np.arange(len(experiment.scenes)) + (i - (len(arms) - 1) / 2) * width
            ax.bar(xs, np.nan_to_num(means), width, yerr=stds, capsize=2,
                   color=_COLORS[i % len(_COLORS)], label=arm.label)
        ax.set_xticks(np.arange(len(experiment.scenes)), list(experiment.scenes))
        ax.set_ylabel("path length [units]" if which == 0 else "efficiency [% coverage / unit]")
        ax.set_title(("(a) total path length" if which == 0 else "(b) exploration efficiency")
                     + f" at {100 * level:g} % or the end")
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=7)
    fig.suptitle(f"{experiment.id}: path length and efficiency (Fig. 7)", fontsize=10)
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
            cands = [t for t in data.tasks if (exp.id, arm.label) in t.memberships
                     and t.scene == scene and data.records.get(t.id, {}).get("status") == "ok"]
            if not cands:
                continue
            t = min(cands, key=lambda t: t.seed_index)
            ep = Episode.from_dict(data.records[t.id]["episode"])
            sc = load_scene(scene, resolution=t.config.get("resolution"))
            name = FIGURE_NAMES.get(exp.id, "{scene}_samples.png").format(scene=scene)
            if len(exp.arms) > 1:
                name = name.replace(".png", f"_{arm.label}.png")
            figures.append((exp.id, samples_figure(sc, ep, views, data.out_dir / name)))
            used = "plot_strip"
    return used


def write_report_figures(data: ReportData) -> ReportFigures:
    """Draw the figures of every selected experiment into ``data.out_dir``.

    A figure that fails is logged and left out, so that the report is still written.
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
                    figures.append((exp.id, metrics_figure(results, exp, suite, out / metrics)))
            elif exp.kind == "convergence":
                name = FIGURE_NAMES.get(exp.id, f"{exp.id}_convergence.png")
                figures.append((exp.id, convergence_figure(data.records, data.tasks, exp,
                                                           out / name)))
            elif exp.kind == "samples":
                samples_used = _samples(data, exp, figures) or samples_used
        except Exception:  # noqa: BLE001 - a broken figure must not lose the report
            log.exception("figure of %s failed", exp.id)
    return ReportFigures(tuple(figures), samples_used)
