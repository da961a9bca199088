"""Figures in the look of the paper's Fig. 5 (red obstacles, blue field-of-view wedges, green
observed cells and the executed path); matplotlib is imported lazily, Agg only, and plot
functions take ``ax=None`` and return their artists.
"""

from __future__ import annotations

from hqcnbv.plotting._base import atomic_path, new_axes, save_figure
from hqcnbv.plotting.animation import render_frames, save_gif
from hqcnbv.plotting.episode import plot_episode, plot_strip
from hqcnbv.plotting.scene import plot_scene

__all__ = [
    "atomic_path",
    "new_axes",
    "plot_episode",
    "plot_scene",
    "plot_strip",
    "render_frames",
    "save_figure",
    "save_gif",
]
