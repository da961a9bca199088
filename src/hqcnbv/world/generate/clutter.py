"""The ``clutter`` kind: a hall with random rectangles and polygons."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hqcnbv.world.generate.layout import Draft, Grid, cell_rect
from hqcnbv.world.geometry import Obstacle, Polygon, polygon_defect, rasterise

__all__ = ["draw", "fits", "finish", "summary"]

_TRIES = 400


def fits(grid: Grid) -> str | None:
    """Why a hall does not fit ``grid`` (room for the start's clear disk), or ``None``."""
    need = 2 * (grid.passage + grid.cells(0.5)) + 1
    if min(grid.n_rows, grid.n_cols) >= need:
        return None
    return f"too small for clutter: needs at least {need * grid.resolution:g} units a side"


def _disk(radius: int) -> NDArray[np.bool_]:
    d = np.arange(-radius, radius + 1)
    return np.asarray(d[:, None] ** 2 + d[None, :] ** 2 <= radius * radius, dtype=bool)


def _rect(rng: np.random.Generator, grid: Grid) -> Obstacle:
    if rng.random() < 1.0 / 3.0:
        thin = int(rng.integers(1, max(1, grid.cells(0.5)) + 1))
        long = int(rng.integers(grid.cells(2.0), grid.cells(5.0) + 1))
        h, w = (thin, long) if rng.random() < 0.5 else (long, thin)
    else:
        h, w = (int(rng.integers(grid.cells(0.5), grid.cells(3.0) + 1)) for _ in range(2))
    h, w = min(h, grid.n_rows), min(w, grid.n_cols)
    r0 = int(rng.integers(0, grid.n_rows - h + 1))
    c0 = int(rng.integers(0, grid.n_cols - w + 1))
    return cell_rect(r0, c0, r0 + h, c0 + w, grid.resolution)


def _polygon(rng: np.random.Generator, grid: Grid) -> Obstacle | None:
    width, height = grid.n_cols * grid.resolution, grid.n_rows * grid.resolution
    n = int(rng.integers(3, 9))
    radius = float(rng.uniform(0.5, 2.0))
    cx, cy = float(rng.uniform(0.0, width)), float(rng.uniform(0.0, height))
    base = float(rng.uniform(0.0, 2.0 * math.pi))
    step = 2.0 * math.pi / n
    angles = base + step * (np.arange(n) + rng.uniform(-0.35, 0.35, size=n))
    radii = radius * rng.uniform(0.55, 1.0, size=n)
    pts = [(round(cx + r * math.cos(a), 3) + 0.0, round(cy + r * math.sin(a), 3) + 0.0)
           for a, r in zip(angles, radii, strict=True)]
    if any(not (0.0 <= x <= width and 0.0 <= y <= height) for x, y in pts):
        return None
    if polygon_defect(pts) is not None:
        return None
    return Polygon(tuple(pts))


def _start(rng: np.random.Generator, grid: Grid) -> tuple[int, int]:
    m = grid.passage + grid.cells(0.5)
    return (int(rng.integers(m, grid.n_rows - m)), int(rng.integers(m, grid.n_cols - m)))


def draw(rng: np.random.Generator, grid: Grid) -> Draft:
    """Draw a cluttered hall.

    Notes
    -----
    The start cell is drawn first (at least a passage and half a unit from the border) and keeps
    a disk of ``max(1 unit, one passage)`` clear. Obstacles are then drawn one by one until their
    cells cover a drawn fraction in ``[0.08, 0.22]`` of the hall (or 400 tries):

    - a rectangle (probability 0.45): a block 0.5 to 3 units a side, or (one in three) a wall
      piece one cell to 0.5 units thick and 2 to 5 units long, on grid lines;
    - otherwise a star-shaped polygon: 3 to 8 vertices at jittered even angles around a centre,
      each at 0.55 to 1 times a radius of 0.5 to 2 units, coordinates rounded to 1 mm (simple by
      construction; :func:`~hqcnbv.world.geometry.polygon_defect` is checked anyway).

    An obstacle is kept when it is *separate* (no cell within one passage,
    :meth:`Grid.door`, of another obstacle or of the border) or, with probability 0.25, when it
    is *attached* (it touches or overlaps another obstacle or the border). Attached obstacles
    build walls and clusters; where a cluster closes off space, the repair removes the latest
    obstacle at its edge (:func:`hqcnbv.world.generate.core.repair`).
    """
    shape = (grid.n_rows, grid.n_cols)
    start = _start(rng, grid)
    keep_out = np.zeros(shape, dtype=bool)
    keep_out[start] = True
    clear = max(grid.cells(1.0), grid.passage)
    keep_out = ndimage.binary_dilation(keep_out, structure=_disk(clear))
    near = _disk(grid.door())
    touch = ndimage.generate_binary_structure(2, 2)
    # the border as an obstacle: a frame of one cell around the grid
    occupied = np.pad(np.zeros(shape, dtype=bool), 1, constant_values=True)
    target = float(rng.uniform(0.08, 0.22)) * grid.n_rows * grid.n_cols
    obstacles: list[Obstacle] = []
    attached = 0
    kinds = [0, 0]  # rectangles, polygons kept
    for _ in range(_TRIES):
        if np.count_nonzero(occupied[1:-1, 1:-1]) >= target and min(kinds) > 0:
            break
        want_rect = rng.random() < 0.45
        ob = _rect(rng, grid) if want_rect else _polygon(rng, grid)
        attach = rng.random() < 0.25
        if ob is None:
            continue
        cells = rasterise((ob,), shape, grid.resolution)
        if (cells & keep_out).any():
            continue
        padded = np.pad(cells, 1)
        if attach:
            ok = bool((ndimage.binary_dilation(occupied, structure=touch) & padded).any())
        else:
            ok = not (ndimage.binary_dilation(occupied, structure=near) & padded).any()
        if ok:
            obstacles.append(ob)
            occupied |= padded
            attached += int(attach)
            kinds[0 if want_rect else 1] += 1
    n_poly = sum(isinstance(o, Polygon) for o in obstacles)
    features = {
        "rects": len(obstacles) - n_poly,
        "polygons": n_poly,
        "attached": attached,
        "occupied": round(float(np.count_nonzero(occupied[1:-1, 1:-1])) / (
            grid.n_rows * grid.n_cols), 4),
    }
    theta = round(float(rng.uniform(-math.pi, math.pi)), 4)
    return Draft(obstacles, start, theta, features, removable=set(range(len(obstacles))))



def finish(draft: Draft, kept: list[int]) -> dict[str, Any] | None:
    """The features of the obstacles the repair kept; ``None`` (redraw) if no rectangle or
    no polygon is left."""
    obs = [draft.obstacles[i] for i in kept]
    n_poly = sum(isinstance(o, Polygon) for o in obs)
    if n_poly == 0 or n_poly == len(obs):
        return None
    return dict(draft.features, rects=len(obs) - n_poly, polygons=n_poly)


def summary(f: dict[str, Any]) -> str:
    """One line for the scene's description."""
    return f"{f['rects']} rectangle(s), {f['polygons']} polygon(s)"
