"""Trajectory validation and the paper's classical fallback strategy.

A straight segment is valid iff it stays in the area (the robot's clearance disk inside
``[0, W] x [0, H]`` at both ends, hence all along) and every cell whose centre lies within
the robot's clearance radius of the segment is *known free* in the robot's map ``M``. The
radius used is ``max(clearance, resolution/sqrt(2))``: a segment that crosses a cell's interior
passes within half a diagonal of its centre, so a valid segment never crosses a cell that is
not known free (and known-free cells are free in the ground truth).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.world.grid import FREE
from hqcnbv.world.pose import Pose

__all__ = ["MotionModel", "Execution", "polyline_length"]

Point = tuple[float, float]


def polyline_length(points: list[Point] | tuple[Point, ...]) -> float:
    """Length of a polyline [units]."""
    return float(sum(math.hypot(b[0] - a[0], b[1] - a[1])
                     for a, b in zip(points[:-1], points[1:], strict=True)))


@dataclass(frozen=True)
class Execution:
    """What the robot actually did for one proposal.

    Attributes
    ----------
    pose : Pose
        Where it ended, with the orientation it turned to.
    path : tuple of (x, y)
        The executed polyline, from the start position to ``pose`` [units].
    fallback : bool
        Whether the planned motion was invalid and the fallback was applied.
    """

    pose: Pose
    path: tuple[Point, ...]
    fallback: bool

    @property
    def length(self) -> float:
        """Executed path length [units]."""
        return polyline_length(self.path)


@dataclass(frozen=True)
class MotionModel:
    """The robot's motion rules in an area ``[0, width] x [0, height]``.

    Parameters
    ----------
    width, height : float
        Area size [units].
    resolution : float
        Grid cell size [units/cell].
    clearance : float
        Robot clearance radius [units].
    min_move : float
        Below this executed distance [units] the fallback stays and only turns; ``None``
        means one cell.
    """

    width: float
    height: float
    resolution: float
    clearance: float = 0.25
    min_move: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.clearance) and self.clearance >= 0.0):
            raise ConfigError(f"must be a non-negative number, got {self.clearance!r}",
                              field="clearance")

    @property
    def radius(self) -> float:
        """Effective clearance radius [units]: ``max(clearance, resolution / sqrt(2))``."""
        return max(self.clearance, self.resolution / math.sqrt(2.0) + 1e-9)

    @property
    def stay_threshold(self) -> float:
        """Executed distance [units] below which the fallback stays in place."""
        return self.resolution if self.min_move is None else self.min_move

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def in_area(self, x: float, y: float) -> bool:
        """Whether a robot of radius :attr:`clearance` at ``(x, y)`` lies inside the area."""
        r = self.clearance
        return r <= x <= self.width - r and r <= y <= self.height - r

    def swept_cells(self, a: Point, b: Point) -> tuple[NDArray[np.intp], NDArray[np.intp], bool]:
        """Cells whose centre is within :attr:`radius` of segment ``a``-``b``.

        Returns
        -------
        rows, cols : ndarray of int
            The cells inside the grid.
        outside : bool
            Whether some such cell lies outside the grid.
        """
        res = self.resolution
        rad = self.radius
        n_rows = int(round(self.height / res))
        n_cols = int(round(self.width / res))
        xmin, xmax = min(a[0], b[0]) - rad, max(a[0], b[0]) + rad
        ymin, ymax = min(a[1], b[1]) - rad, max(a[1], b[1]) + rad
        cols = np.arange(math.floor(xmin / res - 0.5), math.ceil(xmax / res - 0.5) + 1)
        rows = np.arange(math.floor(ymin / res - 0.5), math.ceil(ymax / res - 0.5) + 1)
        cx = (cols + 0.5) * res
        cy = (rows + 0.5) * res
        xx, yy = np.meshgrid(cx, cy)
        dx, dy = b[0] - a[0], b[1] - a[1]
        l2 = dx * dx + dy * dy
        if l2 > 0.0:
            t = np.clip(((xx - a[0]) * dx + (yy - a[1]) * dy) / l2, 0.0, 1.0)
        else:
            t = np.zeros_like(xx)
        ex = xx - (a[0] + t * dx)
        ey = yy - (a[1] + t * dy)
        near = ex * ex + ey * ey <= rad * rad
        rr, cc = np.nonzero(near)
        rr = rows[rr]
        cc = cols[cc]
        inside = (rr >= 0) & (rr < n_rows) & (cc >= 0) & (cc < n_cols)
        return rr[inside].astype(np.intp), cc[inside].astype(np.intp), bool((~inside).any())

    def segment_is_valid(self, m: NDArray[np.int8], a: Point, b: Point) -> bool:
        """Whether the straight move ``a`` -> ``b`` is valid in map ``m``."""
        if not (self.in_area(*a) and self.in_area(*b)):
            return False
        rows, cols, outside = self.swept_cells(a, b)
        if outside:
            return False
        return bool(np.all(m[rows, cols] == FREE))

    def path_is_valid(self, m: NDArray[np.int8], points: tuple[Point, ...] | list[Point]) -> bool:
        """Whether every segment of the polyline ``points`` is valid."""
        if len(points) == 1:
            return self.segment_is_valid(m, points[0], points[0])
        return all(self.segment_is_valid(m, a, b)
                   for a, b in zip(points[:-1], points[1:], strict=True))

    def furthest_valid(self, m: NDArray[np.int8], a: Point, b: Point, *,
                       tol: float | None = None) -> Point:
        """The furthest point ``p`` on ``a``-``b`` such that ``a``-``p`` is valid.

        Validity of a prefix is monotone (a shorter prefix sweeps a subset of the cells), so a
        bisection on the fraction finds it to within ``tol`` [units] (default resolution / 8).
        Returns ``a`` if even standing at ``a`` is invalid.
        """
        if self.segment_is_valid(m, a, b):
            return b
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        tol = self.resolution / 8.0 if tol is None else tol
        lo, hi = 0.0, 1.0
        if not self.segment_is_valid(m, a, a):
            return a
        while (hi - lo) * length > tol:
            mid = 0.5 * (lo + hi)
            p = (a[0] + mid * (b[0] - a[0]), a[1] + mid * (b[1] - a[1]))
            if self.segment_is_valid(m, a, p):
                lo = mid
            else:
                hi = mid
        return (a[0] + lo * (b[0] - a[0]), a[1] + lo * (b[1] - a[1]))

    def execute(self, m: NDArray[np.int8], start: Pose, target: Pose,
                via: tuple[Point, ...] = ()) -> Execution:
        """Validate the planned motion ``start`` -> ``via`` -> ``target`` and apply the fallback.

        The classical fallback of the paper: if the planned polyline is invalid, go to the
        furthest valid position along it (along the moving direction of the first invalid
        segment); if that is less than :attr:`stay_threshold` of movement, stay. Either way
        the camera turns to the planned orientation ``target.theta``.
        """
        pts: list[Point] = [(start.x, start.y), *via, (target.x, target.y)]
        for x, y in pts:
            if not (math.isfinite(x) and math.isfinite(y)):
                return Execution(Pose(start.x, start.y, start.theta), ((start.x, start.y),), True)
        theta = target.theta if math.isfinite(target.theta) else start.theta
        executed: list[Point] = [pts[0]]
        fallback = False
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            if self.segment_is_valid(m, a, b):
                executed.append(b)
                continue
            fallback = True
            p = self.furthest_valid(m, a, b)
            if p != a:
                executed.append(p)
            break
        if fallback and polyline_length(executed) < self.stay_threshold:
            executed = [pts[0]]
        if len(executed) == 1:
            executed.append(executed[0])
        end = executed[-1]
        return Execution(Pose(float(end[0]), float(end[1]), float(theta)), tuple(executed),
                         fallback)
