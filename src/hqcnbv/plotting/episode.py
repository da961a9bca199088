"""Drawing an episode as in the paper's Fig. 5: red obstacles, blue FOV wedges, green observed
cells (recomputed by replaying the views, :func:`hqcnbv.loop.replay`, exactly what the run
observed since the sensor is deterministic), and the executed path (a team's: each robot's in
its own colour, its start a square).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.validation import check_int
from hqcnbv.loop.episode import Episode
from hqcnbv.loop.explore import replay
from hqcnbv.loop.world import World
from hqcnbv.plotting._base import FOV, OBSERVED, PATH, TEAM_COLOURS, new_axes
from hqcnbv.plotting.scene import (
    draw_border,
    draw_obstacles,
    figure_size,
    scene_view,
    set_scene_limits,
)
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.scene import Scene

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_episode", "plot_strip", "draw_episode", "check_episode_scene", "DOT_LIMIT"]

#: Above this many observed cells they are drawn as a green overlay instead of dots.
DOT_LIMIT = 20000


def check_episode_scene(scene: Scene, episode: Episode) -> None:
    """Raise :class:`ConfigError` unless ``episode`` was recorded on ``scene`` (same hash)."""
    want = episode.scene.get("hash")
    if want is not None and want != scene.geometry_hash:
        raise ConfigError(f"the episode was recorded on scene {episode.scene.get('name')!r} "
                          f"(hash {want}), not on {scene.name!r} (hash {scene.geometry_hash})",
                          field="scene")


def _camera(episode: Episode) -> Camera:
    cam = episode.settings.get("camera")
    return Camera.from_dict(dict(cam)) if cam else Camera()


def _upto(episode: Episode, upto: int | None) -> int:
    n = len(episode.views)
    if upto is None:
        return n
    check_int(upto, "upto", minimum=1, maximum=n)
    return int(upto)


def _tracks(episode: Episode, upto: int) -> list[list[int]]:
    """The views of each robot among the first ``upto`` (one track for one robot)."""
    if episode.team is None:
        return [list(range(upto))]
    return [[i for i in t if i < upto] for t in episode.team.tracks if t and t[0] < upto]


def draw_episode(ax: Axes, scene: Scene, episode: Episode, upto: int, world: World) -> list[Artist]:
    """Draw the first ``upto`` views of ``episode`` given the replayed ``world`` after them."""
    from matplotlib.patches import Wedge

    camera = _camera(episode)
    views = episode.views[:upto]
    artists: list[Artist] = list(draw_obstacles(ax, scene))
    # Observed cells (green).
    obs_rows, obs_cols = np.nonzero(world.observed)
    res = scene.resolution
    if obs_rows.size > DOT_LIMIT:
        rgba = np.zeros(world.observed.shape + (4,), dtype=np.float32)
        rgba[world.observed] = (44 / 255, 160 / 255, 44 / 255, 0.45)
        artists.append(ax.imshow(rgba, origin="lower", interpolation="nearest",
                                 extent=(0.0, scene.width, 0.0, scene.height), zorder=2))
    elif obs_rows.size:
        x0, x1, y0, y1 = scene_view(scene)
        n = max(x1 - x0, y1 - y0) / res  # cells across the view
        artists.append(ax.scatter((obs_cols + 0.5) * res, (obs_rows + 0.5) * res,
                                  s=max(0.3, min(6.0, 480.0 / n)) ** 2 / 4.0, c=OBSERVED,
                                  marker="o", linewidths=0, zorder=2))
    # Field of view of every viewpoint (blue wedges); the latest one stronger.
    half = math.degrees(camera.fov) / 2.0
    for i, v in enumerate(views):
        last = i == len(views) - 1
        t = math.degrees(v.theta)
        wedge = Wedge((v.x, v.y), camera.range, t - half, t + half,
                      facecolor=FOV, alpha=0.28 if last else 0.08,
                      edgecolor=FOV, linewidth=1.0 if last else 0.4, zorder=3)
        wedge.set_clip_on(True)
        artists.append(ax.add_patch(wedge))
    # Executed path and viewpoints, per robot of a team in the robot's own colour.
    for r, track in enumerate(_tracks(episode, upto)):
        tv = [views[i] for i in track]
        path_colour, point_colour = (PATH, FOV) if episode.team is None else (
            (TEAM_COLOURS[r % len(TEAM_COLOURS)],) * 2)
        xs = [px for v in tv for px, _ in v.path]
        ys = [py for v in tv for _, py in v.path]
        if len(xs) > 1:
            (line,) = ax.plot(xs, ys, color=path_colour, linewidth=1.2, zorder=4)
            artists.append(line)
        (pts,) = ax.plot([v.x for v in tv], [v.y for v in tv], linestyle="none",
                         marker="o", markersize=3.5, color=point_colour,
                         markeredgecolor="white", markeredgewidth=0.5, zorder=6)
        artists.append(pts)
        (start,) = ax.plot([tv[0].x], [tv[0].y], linestyle="none", marker="s", markersize=5,
                           color="black" if episode.team is None else path_colour,
                           markeredgecolor="black", zorder=6)
        artists.append(start)
    artists += draw_border(ax, scene)
    set_scene_limits(ax, scene)
    name = episode.planner.get("name", "?")
    artists.append(ax.set_title(f"{scene.name} | {name} | view {upto}/{len(episode.views)} | "
                                f"coverage {100 * views[-1].coverage:.1f} %", fontsize=9))
    return artists


def plot_episode(scene: Scene, episode: Episode, *, upto: int | None = None,
                 ax: Axes | None = None) -> list[Artist]:
    """Draw ``episode`` after view ``upto`` (default: all views).

    Parameters
    ----------
    scene : Scene
        The scene the episode was recorded on (checked by its geometry hash).
    episode : Episode
        The record.
    upto : int, optional
        Show the state after this view (1 = the start observation).
    ax : matplotlib Axes, optional
        Where to draw; default a new Agg figure.

    Returns
    -------
    list of Artist
        Everything drawn.
    """
    check_episode_scene(scene, episode)
    k = _upto(episode, upto)
    world = replay(scene, dataclasses.replace(episode, views=episode.views[:k]))[-1]
    return draw_episode(new_axes(ax, figsize=figure_size(scene)), scene, episode, k, world)


def plot_strip(scene: Scene, episode: Episode, views: Sequence[int], *,
               panel_size: float = 3.2) -> Figure:
    """A row of panels, the state after each of the chosen ``views`` (view numbers from 1).

    Parameters
    ----------
    scene, episode
        As in :func:`plot_episode`.
    views : sequence of int
        View numbers, e.g. ``[2, 4, 6, 8]``.
    panel_size : float
        Width of one panel [inches].

    Returns
    -------
    Figure
        An Agg-backed figure (save it with :func:`hqcnbv.plotting.save_figure`).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    check_episode_scene(scene, episode)
    chosen = [_upto(episode, v) for v in views]
    if not chosen:
        raise ConfigError("choose at least one view", field="views")
    worlds = replay(scene, dataclasses.replace(episode, views=episode.views[:max(chosen)]))
    aspect = scene.height / scene.width
    fig = Figure(figsize=(panel_size * len(chosen), panel_size * aspect + 0.6))
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(chosen), squeeze=False)[0]
    for ax, k in zip(axes, chosen, strict=True):
        draw_episode(ax, scene, episode, k, worlds[k - 1])
        ax.set_title(f"view {k}: {100 * episode.views[k - 1].coverage:.1f} %", fontsize=9)
    fig.suptitle(f"{scene.name} | {episode.planner.get('name', '?')}", fontsize=10)
    fig.tight_layout()
    return fig
