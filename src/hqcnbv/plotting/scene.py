"""Drawing a scene: obstacles in red, the area border and the start pose (the paper's Fig. 5)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from hqcnbv.plotting._base import OBSTACLE, new_axes
from hqcnbv.world.geometry import Rect
from hqcnbv.world.scene import Scene

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes

__all__ = ["plot_scene", "draw_obstacles", "draw_border", "draw_start", "set_scene_limits",
           "scene_view", "figure_size"]


def draw_obstacles(ax: Axes, scene: Scene) -> list[Artist]:
    """Obstacles in red: rectangles and polygons as drawn shapes, real maps as their cells."""
    from matplotlib.patches import Patch, Rectangle
    from matplotlib.patches import Polygon as MplPolygon

    artists: list[Artist] = []
    if scene.raster is not None or not scene.obstacles:
        occ = np.asarray(scene.occupancy)
        if occ.any():
            # Occupied cells that touch free space (8-neighbourhood) are the obstacles' faces,
            # drawn red; occupied cells deep inside solid or unknown space are light grey.
            from scipy.ndimage import binary_dilation

            face = occ & binary_dilation(~occ, structure=np.ones((3, 3), dtype=bool))
            rgba = np.zeros(occ.shape + (4,), dtype=np.float32)
            rgba[occ] = (0.87, 0.87, 0.87, 1.0)
            rgba[face] = (214 / 255, 39 / 255, 40 / 255, 1.0)
            artists.append(ax.imshow(rgba, origin="lower", interpolation="nearest",
                                     extent=(0.0, scene.width, 0.0, scene.height), zorder=1))
        return artists
    for ob in scene.obstacles:
        patch: Patch
        if isinstance(ob, Rect):
            patch = Rectangle((ob.xmin, ob.ymin), ob.xmax - ob.xmin, ob.ymax - ob.ymin,
                              facecolor=OBSTACLE, edgecolor=OBSTACLE, zorder=1)
        else:
            patch = MplPolygon(np.asarray(ob.points), closed=True, facecolor=OBSTACLE,
                               edgecolor=OBSTACLE, zorder=1)
        artists.append(ax.add_patch(patch))
    return artists


def draw_border(ax: Axes, scene: Scene) -> list[Artist]:
    """The area border ``[0, W] x [0, H]`` (a wall)."""
    from matplotlib.patches import Rectangle

    return [ax.add_patch(Rectangle((0.0, 0.0), scene.width, scene.height, fill=False,
                                   edgecolor="black", linewidth=1.5, zorder=5))]


def draw_start(ax: Axes, scene: Scene) -> list[Artist]:
    """The start pose: a black square and an arrow along its heading."""
    x, y, theta = scene.start
    size = 0.04 * max(scene.width, scene.height)
    (marker,) = ax.plot([x], [y], marker="s", color="black", markersize=6, zorder=7,
                        linestyle="none", label="start")
    arrow = ax.arrow(x, y, size * math.cos(theta), size * math.sin(theta), width=size * 0.08,
                     color="black", length_includes_head=True, zorder=7)
    return [marker, arrow]


def scene_view(scene: Scene) -> tuple[float, float, float, float]:
    """The region shown, ``(xmin, xmax, ymin, ymax)`` [units].

    The whole area for drawn scenes; for real maps (``raster``) the bounding box of the free
    cells with a margin of 5 % of the area's larger side (clipped to the area), so that a
    small arena in a large unknown image fills the figure.
    """
    pad = 0.01 * max(scene.width, scene.height)
    box = (-pad, scene.width + pad, -pad, scene.height + pad)
    if scene.raster is None:
        return box
    rows, cols = np.nonzero(~np.asarray(scene.occupancy))
    if rows.size == 0:
        return box
    res = scene.resolution
    m = 0.05 * max(scene.width, scene.height)
    return (max(box[0], cols.min() * res - m), min(box[1], (cols.max() + 1) * res + m),
            max(box[2], rows.min() * res - m), min(box[3], (rows.max() + 1) * res + m))


def set_scene_limits(ax: Axes, scene: Scene) -> None:
    """Equal aspect, :func:`scene_view` as the view, labelled axes [units]."""
    x0, x1, y0, y1 = scene_view(scene)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [units]")
    ax.set_ylabel("y [units]")


def figure_size(scene: Scene, width: float = 7.0) -> tuple[float, float]:
    """A figure size [inches] that fits the shown region's aspect ratio."""
    x0, x1, y0, y1 = scene_view(scene)
    return (width, min(2.0 * width, max(2.5, width * (y1 - y0) / (x1 - x0) + 0.6)))


def plot_scene(scene: Scene, ax: Axes | None = None) -> list[Artist]:
    """Draw ``scene``: obstacles in red, the area border and the start pose.

    Parameters
    ----------
    scene : Scene
        The scene (built-in, YAML or real map).
    ax : matplotlib Axes, optional
        Where to draw; default a new Agg figure (``artists[0].figure``).

    Returns
    -------
    list of Artist
        Everything drawn.
    """
    ax = new_axes(ax, figsize=figure_size(scene))
    artists = draw_obstacles(ax, scene) + draw_border(ax, scene) + draw_start(ax, scene)
    set_scene_limits(ax, scene)
    title = f"{scene.name}: {scene.width:g} x {scene.height:g} units"
    if scene.obstacles:
        title += f", {len(scene.obstacles)} obstacles"
    artists.append(ax.set_title(title))
    return artists
