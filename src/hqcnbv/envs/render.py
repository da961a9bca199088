"""Rendering the environment's state with the package's episode figure (Fig. 5 look)."""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.loop.episode import Episode
from hqcnbv.loop.world import World
from hqcnbv.world.scene import Scene

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["FrameRenderer", "HumanWindow", "NON_INTERACTIVE_BACKENDS"]

log = logging.getLogger(__name__)

NON_INTERACTIVE_BACKENDS: frozenset[str] = frozenset(
    {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"})
"""matplotlib's built-in backends that cannot open a window."""


def _figure_size(scene: Scene, width: float) -> tuple[float, float]:
    return (width, width * scene.height / scene.width + 0.5)


def _draw(fig: Figure, scene: Scene, episode: Episode, world: World) -> None:
    from hqcnbv.plotting.episode import draw_episode

    ax = fig.axes[0] if fig.axes else fig.add_subplot()
    ax.clear()
    draw_episode(ax, scene, episode, len(episode.views), world)
    fig.tight_layout()


class FrameRenderer:
    """RGB frames of the state after the last view, drawn with Agg.

    Parameters
    ----------
    scene : Scene
        The scene (its size fixes the frame's aspect ratio).
    width : float
        Figure width [inches].
    dpi : float
        Resolution [dots/inch]; the frame is about ``width * dpi`` pixels wide.

    Notes
    -----
    ``"rgb_array"`` draws with Agg into a figure kept between frames and returns the pixels.
    """

    def __init__(self, scene: Scene, *, width: float = 5.0, dpi: float = 80.0):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.scene = scene
        self.figure = Figure(figsize=_figure_size(scene, width), dpi=dpi)
        self._canvas = FigureCanvasAgg(self.figure)

    def frame(self, episode: Episode, world: World) -> NDArray[np.uint8]:
        """The picture of ``episode`` so far as an RGB ``uint8`` array ``(h, w, 3)``."""
        _draw(self.figure, self.scene, episode, world)
        self._canvas.draw()
        return np.asarray(self._canvas.buffer_rgba())[..., :3].copy()


class HumanWindow:
    """A matplotlib window showing the state after the last view.

    Parameters
    ----------
    scene : Scene
        The scene.
    fps : float
        Frames per second [1/s]: each frame is shown for ``1 / fps`` seconds.

    Notes
    -----
    ``"human"`` shows the same drawing in a matplotlib window through pyplot, the one place the
    package uses pyplot: a window needs a GUI backend. Without one (no display, or a
    non-interactive backend such as Agg chosen by ``MPLBACKEND``) it logs one warning and draws
    nothing.
    """

    def __init__(self, scene: Scene, *, fps: float):
        self.scene = scene
        self.fps = fps
        self._figure: Any = None
        self._unavailable = False

    @property
    def available(self) -> bool:
        """Whether a window can be opened (matplotlib's backend is interactive)."""
        if self._unavailable:
            return False
        import matplotlib

        backend = str(matplotlib.get_backend()).lower()
        if backend in NON_INTERACTIVE_BACKENDS:
            log.warning("render_mode 'human': matplotlib's backend %r cannot open a window "
                        "(no display?); nothing is shown (use render_mode='rgb_array')",
                        backend)
            self._unavailable = True
            return False
        return True

    def show(self, episode: Episode, world: World) -> None:
        """Draw ``episode`` so far in the window (opened on the first call)."""
        if not self.available:
            return
        import matplotlib.pyplot as plt

        if self._figure is None or not plt.fignum_exists(self._figure.number):
            self._figure = plt.figure(figsize=_figure_size(self.scene, 6.0))
        _draw(self._figure, self.scene, episode, world)
        self._figure.canvas.draw_idle()
        plt.pause(1.0 / self.fps)

    def close(self) -> None:
        """Close the window, if one is open."""
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None
