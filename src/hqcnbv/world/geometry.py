"""Obstacle shapes (rectangles and simple polygons) and their rasterisation onto the grid."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import SceneError

__all__ = ["Rect", "Polygon", "Obstacle", "rasterise", "obstacle_from_dict", "polygon_defect"]

_PAIR_BATCH = 250_000  # edge pairs tested per vectorised batch (bounds the work arrays)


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
    """A simple polygon given by its vertices ``((x0, y0), (x1, y1), ...)`` [units].

    Raises
    ------
    SceneError
        If it is not simple or has zero area (see :func:`polygon_defect`).

    Notes
    -----
    Polygons must be simple (no two edges meet except neighbours at their shared vertex, each
    corner given once) and have a non-zero area; any other is refused.
    """

    points: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        why = polygon_defect(self.points)
        if why is not None:
            raise SceneError(why, field="polygon")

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

    Notes
    -----
    A rectangle marks every cell whose box overlaps its interior; rectangles on the grid's lines
    (the built-in scenes) therefore rasterise exactly. A polygon marks every cell whose centre lies
    inside it, plus every cell that contains one of its vertices or whose box a polygon edge
    crosses (so thin slanted walls stay closed).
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
        try:
            return Polygon(pts)  # type: ignore[arg-type]
        except SceneError as exc:
            raise SceneError(exc.message, source=source, field=f"{field}.polygon") from None
    raise SceneError(f"unknown obstacle kind {kind!r} (use 'rect' or 'polygon')",
                     source=source, field=field)


def _numbers(value: Any, n: int, *, source: str | None, field: str) -> list[float]:
    if not isinstance(value, list | tuple) or len(value) != n:
        raise SceneError(f"expected a list of {n} numbers", source=source, field=field)
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise SceneError(f"expected finite numbers, got {v!r}", source=source, field=field)
        out.append(float(v))
    return out


def _fmt(p: NDArray[np.float64]) -> str:
    return f"({p[0]:g}, {p[1]:g})"


def _orient(a: NDArray[np.float64], b: NDArray[np.float64],
            c: NDArray[np.float64]) -> NDArray[np.float64]:
    """Sign of the turn ``a -> b -> c`` per row: +1 left, -1 right, 0 collinear."""
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    return np.sign(cross)


def _on_box(a: NDArray[np.float64], b: NDArray[np.float64],
            c: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether ``c`` lies in the bounding box of segment ``a``-``b`` (per row)."""
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    return np.asarray(np.all((lo <= c) & (c <= hi), axis=1))


def _segments_meet(a: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64],
                   d: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether closed segments ``a``-``b`` and ``c``-``d`` share a point (per row)."""
    o1, o2 = _orient(a, b, c), _orient(a, b, d)
    o3, o4 = _orient(c, d, a), _orient(c, d, b)
    meet = (o1 * o2 < 0) & (o3 * o4 < 0)
    meet |= (o1 == 0) & _on_box(a, b, c)
    meet |= (o2 == 0) & _on_box(a, b, d)
    meet |= (o3 == 0) & _on_box(c, d, a)
    meet |= (o4 == 0) & _on_box(c, d, b)
    return np.asarray(meet)


def _first_contact(p: NDArray[np.float64]) -> tuple[int, int] | None:
    """The first pair of edges ``(i, j)``, ``i < j``, that meet where they should not.

    Edge ``i`` runs from point ``i`` to point ``i + 1`` (cyclically). Non-neighbouring edges
    must not share any point; neighbours must not overlap beyond their shared vertex (a
    spike: the second edge runs back along the first). Only pairs whose bounding boxes
    overlap in ``x`` are tested, in batches, so the work is proportional to those pairs.
    """
    n = p.shape[0]
    q = np.roll(p, -1, axis=0)
    lo, hi = np.minimum(p, q), np.maximum(p, q)
    order = np.argsort(lo[:, 0], kind="stable")
    stop = np.searchsorted(lo[order, 0], hi[order, 0], side="right")
    counts = np.maximum(stop - np.arange(n) - 1, 0)
    ends = np.cumsum(counts)
    hits: list[tuple[int, int]] = []
    k0 = 0
    while k0 < n and not hits:
        base = int(ends[k0 - 1]) if k0 else 0
        k1 = min(n, max(k0 + 1, int(np.searchsorted(ends, base + _PAIR_BATCH, side="right"))))
        c = counts[k0:k1]
        first = np.repeat(np.arange(k0, k1), c)
        second = first + 1 + np.arange(int(c.sum())) - np.repeat(np.cumsum(c) - c, c)
        i, j = order[first], order[second]
        i, j = np.minimum(i, j), np.maximum(i, j)
        keep = (lo[i, 1] <= hi[j, 1]) & (lo[j, 1] <= hi[i, 1])
        i, j = i[keep], j[keep]
        wrap = (i == 0) & (j == n - 1)
        neighbours = (j == i + 1) | wrap
        bad = ~neighbours & _segments_meet(p[i], q[i], p[j], q[j])
        # neighbours: edge ``a`` then edge ``b`` through their shared vertex
        a, b = np.where(wrap, j, i), np.where(wrap, i, j)
        da, db = q[a] - p[a], q[b] - p[b]
        spike = ((da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0]) == 0) & (
            (da * db).sum(axis=1) < 0)
        bad |= neighbours & spike
        hits = sorted(zip(i[bad].tolist(), j[bad].tolist(), strict=True))
        k0 = k1
    return hits[0] if hits else None


def polygon_defect(points: Any) -> str | None:
    """Why ``points`` is not a simple polygon with non-zero area, or ``None`` if it is.

    Parameters
    ----------
    points : sequence of (x, y)
        The vertices [units], each corner once (the polygon closes itself).

    Examples
    --------
    >>> polygon_defect([(0, 0), (2, 0), (2, 2), (0, 2)]) is None
    True
    >>> polygon_defect([(0, 0), (2, 2), (2, 0), (0, 2)])
    'not simple: edge 0 (0, 0)-(2, 2) meets edge 2 (2, 0)-(0, 2)'
    """
    p = np.asarray(points, dtype=np.float64)
    n = p.shape[0]
    if n < 3:
        return "a polygon needs at least 3 points"
    q = np.roll(p, -1, axis=0)
    same = np.flatnonzero(np.all(p == q, axis=1))
    if same.size:
        i = int(same[0])
        which = ("the last point repeats the first" if i == n - 1
                 else f"point {i + 1} repeats point {i}")
        return f"{which} {_fmt(q[i])} (give each corner once; the polygon closes itself)"
    extent = float(np.max(p.max(axis=0) - p.min(axis=0)))
    d = p - p[0]
    far = d[int(np.argmax((d * d).sum(axis=1)))]
    if float(np.max(np.abs(d[:, 0] * far[1] - d[:, 1] * far[0]))) <= 1e-12 * extent * extent:
        return "has zero area (every point on one line)"
    pair = _first_contact(p)
    if pair is not None:
        i, j = pair
        return (f"not simple: edge {i} {_fmt(p[i])}-{_fmt(q[i])} meets edge {j} "
                f"{_fmt(p[j])}-{_fmt(q[j])}")
    area = 0.5 * abs(float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1])))
    if area <= 1e-12 * extent * extent:
        return f"has zero area ({area:g} square units for an extent of {extent:g} units)"
    return None
