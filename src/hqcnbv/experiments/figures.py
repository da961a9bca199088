"""The figures of the reproduction (PNG), drawn from the results table and the run records.

Computation never plots: every function here takes results that exist and only draws them.
matplotlib is imported lazily and used through :class:`matplotlib.figure.Figure` (no pyplot
state, no display needed).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.experiments.results import SMOOTH_WINDOW, Results, RunSeries, smooth, trace_gaps
from hqcnbv.experiments.tasks import BOUND_PLANNER, Experiment, SuiteConfig, TaskSpec

__all__ = [
    "coverage_figure",
    "convergence_figure",
    "metrics_figure",
    "samples_figure",
    "convergence_curves",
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
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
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
            style = "--" if arm.label.endswith("exact") else "-"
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


def _fallback_strip(scene: Any, episode: Any, views: Sequence[int]) -> Any:
    """A minimal strip: obstacles red, observed cells green, FOV wedge blue, path black."""
    from matplotlib.patches import Wedge

    from hqcnbv.loop import replay

    states = replay(scene, episode)
    fig, axes = _figure(len(views), width=2.8, height=2.9)
    occ = np.asarray(scene.occupancy)
    cam = episode.settings.get("camera", {}) if episode.settings else {}
    fov = float(cam.get("fov", 2 * math.pi / 3))
    reach = float(cam.get("range", 8.0))
    extent = (0.0, scene.width, 0.0, scene.height)
    for ax, k in zip(axes, views, strict=True):
        k = min(max(1, k), len(states))
        img = np.ones(occ.shape + (3,))
        img[states[k - 1].observed] = (0.55, 0.85, 0.55)
        img[occ] = (0.85, 0.2, 0.2)
        ax.imshow(img, origin="lower", extent=extent, interpolation="nearest")
        pts = np.asarray([(v.x, v.y) for v in episode.views[:k]])
        ax.plot(pts[:, 0], pts[:, 1], "k.-", lw=0.8, ms=3)
        v = episode.views[k - 1]
        ax.add_patch(Wedge((v.x, v.y), reach, math.degrees(v.theta - fov / 2),
                           math.degrees(v.theta + fov / 2), color="tab:blue", alpha=0.25))
        ax.set_title(f"view {k}: {100 * v.coverage:.1f} %", fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    return fig


def samples_figure(scene: Any, episode: Any, views: Sequence[int], path: str | Path
                   ) -> tuple[Path, str]:
    """Panels after the chosen views; returns the path and which drawing was used.

    Uses ``hqcnbv.plotting.episode.plot_strip(scene, episode, views=[...])`` when it exists,
    else a minimal drawing of our own (``"fallback"``).
    """
    views = [k for k in views if 1 <= k <= len(episode.views)] or [len(episode.views)]
    fig = None
    used = "fallback"
    plot_strip: Any = None
    try:
        from hqcnbv.plotting.episode import plot_strip
    except ImportError:
        plot_strip = None
    if plot_strip is not None:
        try:
            out = plot_strip(scene, episode, views=list(views))
            fig = _as_figure(out)
            used = "plot_strip"
        except Exception as exc:  # noqa: BLE001 - a plotting problem must not lose the report
            log.warning("plot_strip failed (%s); using the fallback drawing", exc)
            fig = None
    if fig is None:
        fig = _fallback_strip(scene, episode, views)
        used = "fallback"
    _save(fig, Path(path))
    return Path(path), used


def _as_figure(out: Any) -> Any:
    """The Figure of whatever ``plot_strip`` returned (a Figure, an Axes or a list of them)."""
    cand = out
    if isinstance(out, tuple | list) and out:
        cand = next((o for o in out if hasattr(o, "savefig")), out[0])
        if isinstance(cand, np.ndarray | list | tuple):
            cand = np.ravel(np.asarray(cand, dtype=object))[0]
    if isinstance(cand, np.ndarray):
        cand = cand.ravel()[0]
    if hasattr(cand, "savefig"):
        return cand
    if hasattr(cand, "figure"):
        return cand.figure
    if hasattr(cand, "get_figure"):
        return cand.get_figure()
    raise TypeError(f"plot_strip returned {type(out).__name__}, not a figure")
