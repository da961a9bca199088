"""Shared plotting helpers: new axes without pyplot, atomic saving, the colour scheme."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from hqcnbv.foundation.io import atomic_path, default_file_mode

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["new_axes", "save_figure", "atomic_path", "default_mode", "OBSTACLE", "FOV",
           "OBSERVED", "PATH", "TEAM_COLOURS"]

OBSTACLE = "#d62728"  # red, as in the paper's Fig. 5
FOV = "#1f77b4"  # blue wedges
OBSERVED = "#2ca02c"  # green dots
PATH = "#222222"
#: A team's robots, in order (none is the obstacles' red, the wedges' blue or the cells' green).
TEAM_COLOURS: tuple[str, ...] = ("#222222", "#ff7f0e", "#9467bd", "#17becf", "#8c564b",
                                 "#e377c2", "#bcbd22", "#7f7f7f")


def new_axes(ax: Axes | None = None, *, figsize: tuple[float, float] = (6.0, 6.0)) -> Axes:
    """``ax`` itself, or the axes of a new Agg-backed figure (no pyplot, no display)."""
    if ax is not None:
        return ax
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig.add_subplot()


default_mode = default_file_mode


def save_figure(fig: Figure, path: str | Path, *, dpi: float = 120.0) -> Path:
    """Save ``fig`` to ``path`` atomically (temporary file, then rename) with Agg.

    The format follows the suffix (``.png`` by default).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    path = Path(path)
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fmt = path.suffix[1:].lower() or "png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi, bbox_inches="tight", pad_inches=0.1)
    return path
