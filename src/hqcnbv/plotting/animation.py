"""An animated GIF of a whole episode, one frame per view (rendered with Agg, saved with
Pillow, written atomically)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hqcnbv.loop.episode import Episode
from hqcnbv.loop.explore import replay
from hqcnbv.plotting._base import atomic_path
from hqcnbv.plotting.episode import check_episode_scene, draw_episode
from hqcnbv.world.scene import Scene

__all__ = ["save_gif", "render_frames"]


def render_frames(scene: Scene, episode: Episode, *, size: float = 5.0,
                  dpi: float = 80.0) -> list[np.ndarray]:
    """One RGB image per view (``uint8``, shape ``(h, w, 3)``), the state after that view.

    Parameters
    ----------
    size : float
        Figure width [inches].
    dpi : float
        Resolution [dots/inch].
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    check_episode_scene(scene, episode)
    worlds = replay(scene, episode)
    fig = Figure(figsize=(size, size * scene.height / scene.width + 0.5), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    frames = []
    for k, world in enumerate(worlds, start=1):
        ax.clear()
        draw_episode(ax, scene, episode, k, world)
        fig.tight_layout()
        canvas.draw()
        frames.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    return frames


def save_gif(scene: Scene, episode: Episode, path: str | Path, *, fps: float = 2.0,
             size: float = 5.0, dpi: float = 80.0) -> Path:
    """Write an animated GIF of ``episode`` to ``path`` atomically; returns ``path``.

    Parameters
    ----------
    fps : float
        Frames (views) per second [1/s]; the last frame is held three times as long.
    size : float
        Figure width [inches].
    dpi : float
        Resolution [dots/inch].
    """
    from PIL import Image

    path = Path(path)
    frames = [Image.fromarray(f) for f in render_frames(scene, episode, size=size, dpi=dpi)]
    durations = [int(round(1000.0 / fps))] * len(frames)
    durations[-1] *= 3
    with atomic_path(path) as tmp:
        frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:],
                       duration=durations, loop=0)
    return path
