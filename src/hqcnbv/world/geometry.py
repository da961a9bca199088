"""Obstacle shapes and their rasterisation onto the grid.

Rasterisation rules (documented in ``docs/paper-mapping.md``):

- a rectangle marks every cell whose box overlaps its interior; rectangles on the grid's
  lines (the built-in scenes) therefore rasterise exactly;
- a polygon marks every cell whose centre lies inside it, plus every cell that contains one
  of its vertices or whose box a polygon edge crosses (so thin slanted walls stay closed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Rect", "Polygon", "Obstacle", "rasterise", "obstacle_from_dict"]


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle ``[xmin, xmax] x [ymin, ymax]`` [units]."""

    xmin: float
    ymin: float
    xmax: float
    ymax: float

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` [units]."""
        return (self.xmin, self.ymin, self.xmax, self.ymax)

    def contains(self, x: float, y: float) -> bool:
        """Whether the point ``(x, y)`` lies inside or on the rectangle."""
        return self.xmin <= x <= self.xmax and self.ymin <= y <= self.ymax

    def to_dict(self) -> dict[str, Any]:
        return {"rect": [self.xmin, self.ymin, self.xmax, self.ymax]}


@dataclass(frozen=True)
class Polygon:
    """A simple polygon given by its vertices ``((x0, y0), (x1, y1), ...)`` [units]."""

    points: tuple[tuple[float, float], ...]

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the vertices [units]."""
        xs = [p[0] for p in self.points]
        ys = [p[1] for p in self.points]
        return (min(xs), min(ys), max(xs), max(ys))

    def contains(self, x: float, y: float) -> bool:
        """Whether the point ``(x, y)`` lies inside the polygon (even-odd rule)."""
        from matplotlib.path import Path

        return bool(Path(np.asarray(self.points)).contains_point((x, y), radius=1e-9))

    def to_dict(self) -> dict[str, Any]:
        return {"polygon": [[px, py] for px, py in self.points]}


Obstacle = Rect | Polygon


def _mark_rect(grid: NDArray[np.bool_], r: Rect, res: float) -> None:
    n_rows, n_cols = grid.shape
    c0 = max(0, math.floor(r.xmin / res + 1e-9))
    c1 = min(n_cols, math.ceil(r.xmax / res - 1e-9))
    r0 = max(0, math.floor(r.ymin / res + 1e-9))
    r1 = min(n_rows, math.ceil(r.ymax / res - 1e-9))
    if c1 > c0 and r1 > r0:
        grid[r0:r1, c0:c1] = True


def _mark_polygon(grid: NDArray[np.bool_], poly: Polygon, res: float) -> None:
    from matplotlib.path import Path

    n_rows, n_cols = grid.shape
    xmin, ymin, xmax, ymax = poly.bounds()
    c0, c1 = max(0, math.floor(xmin / res)), min(n_cols, math.floor(xmax / res) + 1)
    r0, r1 = max(0, math.floor(ymin / res)), min(n_rows, math.floor(ymax / res) + 1)
    if c1 <= c0 or r1 <= r0:
        return
    cols, rows = np.meshgrid(np.arange(c0, c1), np.arange(r0, r1))
    pts = np.column_stack([((cols + 0.5) * res).ravel(), ((rows + 0.5) * res).ravel()])
    inside = Path(np.asarray(poly.points)).contains_points(pts).reshape(rows.shape)
    grid[r0:r1, c0:c1] |= inside
    # Edges: mark every cell an edge passes through (sampled finely enough to hit each cell).
    verts = list(poly.points) + [poly.points[0]]
    for (ax, ay), (bx, by) in zip(verts[:-1], verts[1:], strict=True):
        n = max(2, int(math.ceil(math.hypot(bx - ax, by - ay) / (res * 0.1))) + 1)
        t = np.linspace(0.0, 1.0, n)
        ex = np.floor((ax + t * (bx - ax)) / res).astype(int)
        ey = np.floor((ay + t * (by - ay)) / res).astype(int)
        ok = (ex >= 0) & (ex < n_cols) & (ey >= 0) & (ey < n_rows)
        grid[ey[ok], ex[ok]] = True


def rasterise(
    obstacles: tuple[Obstacle, ...], shape: tuple[int, int], resolution: float
) -> NDArray[np.bool_]:
    """Ground-truth occupancy (``True`` = occupied) of ``obstacles`` on a grid.

    Parameters
    ----------
    obstacles : tuple of Rect or Polygon
        The obstacles [units].
    shape : (int, int)
        ``(n_rows, n_cols)`` of the grid.
    resolution : float
        Cell size [units/cell].
    """
    grid = np.zeros(shape, dtype=bool)
    for ob in obstacles:
        if isinstance(ob, Rect):
            _mark_rect(grid, ob, resolution)
        else:
            _mark_polygon(grid, ob, resolution)
    return grid


def obstacle_from_dict(d: Any, *, source: str | None = None, field: str = "obstacle") -> Obstacle:
    """Parse ``{"rect": [xmin, ymin, xmax, ymax]}`` or ``{"polygon": [[x, y], ...]}``."""
    from hqcnbv.errors import SceneError

    if not isinstance(d, dict) or len(d) != 1:
        raise SceneError("expected one key, 'rect' or 'polygon'", source=source, field=field)
    (kind, value), = d.items()
    if kind == "rect":
        vals = _numbers(value, 4, source=source, field=f"{field}.rect")
        xmin, ymin, xmax, ymax = vals
        if not (xmax > xmin and ymax > ymin):
            raise SceneError("needs xmin < xmax and ymin < ymax", source=source,
                             field=f"{field}.rect")
        return Rect(xmin, ymin, xmax, ymax)
    if kind == "polygon":
        if not isinstance(value, list) or len(value) < 3:
            raise SceneError("a polygon needs at least 3 points", source=source,
                             field=f"{field}.polygon")
        pts = tuple(
            tuple(_numbers(p, 2, source=source, field=f"{field}.polygon[{i}]"))
            for i, p in enumerate(value)
        )
        return Polygon(pts)  # type: ignore[arg-type]
    raise SceneError(f"unknown obstacle kind {kind!r} (use 'rect' or 'polygon')",
                     source=source, field=field)


def _numbers(value: Any, n: int, *, source: str | None, field: str) -> list[float]:
    from hqcnbv.errors import SceneError

    if not isinstance(value, list | tuple) or len(value) != n:
        raise SceneError(f"expected a list of {n} numbers", source=source, field=field)
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise SceneError(f"expected finite numbers, got {v!r}", source=source, field=field)
        out.append(float(v))
    return out
