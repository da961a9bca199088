"""Trajectory validation and the paper's classical fallback strategy. Longer than 400 lines: the
three validity rules (:meth:`MotionModel.segment_is_valid`), their exact vectorised reach
(:meth:`MotionModel.ray_reach`) and the fallback must share one arithmetic, so they live in one
class.
"""

from __future__ import annotations

import math
from dataclasses import KW_ONLY, InitVar, dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.jit import jit
from hqcnbv.foundation.limits import DEFAULT_LIMITS, Limits
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_positive
from hqcnbv.world.grid import FREE
from hqcnbv.world.pose import Pose
from hqcnbv.world.standing import clearance_disk, clearance_radius

__all__ = ["MotionModel", "Execution", "polyline_length"]

Point = tuple[float, float]

_TOUCH = 1e-9
"""Tolerance [cells] towards counting a square as touched by a segment."""


@lru_cache(maxsize=32)
def _disk_offsets(clearance: float, resolution: float) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Row and column offsets of :func:`clearance_disk`."""
    disk = clearance_disk(clearance, resolution)
    k = disk.shape[0] // 2
    dr, dc = np.nonzero(disk)
    return (dr - k).astype(np.intp), (dc - k).astype(np.intp)


@jit()
def _standable(m: NDArray[np.int8], r: int, c: int, x_lo: float, x_hi: float, y_lo: float,
               y_hi: float, res: float, dr: NDArray[np.intp], dc: NDArray[np.intp]) -> bool:
    """:meth:`MotionModel.standable_at` of one cell, with its arithmetic."""
    x = (c + 0.5) * res
    y = (r + 0.5) * res
    if not (x_lo <= x and x <= x_hi and y_lo <= y and y <= y_hi):
        return False
    n_rows, n_cols = m.shape
    for k in range(dr.size):
        rr = r + dr[k]
        cc = c + dc[k]
        if rr < 0 or rr >= n_rows or cc < 0 or cc >= n_cols or m[rr, cc] != FREE:
            return False
    return True


@jit()
def _touched_standable(m: NDArray[np.int8], ax: float, ay: float, bx: float, by: float,
                       res: float, x_lo: float, x_hi: float, y_lo: float, y_hi: float,
                       dr: NDArray[np.intp], dc: NDArray[np.intp]) -> bool:
    """Whether every cell :meth:`MotionModel.touched_cells` gives for ``a``-``b`` [units] is
    standable (the same arithmetic, cell by cell)."""
    ax, ay, bx, by = ax / res, ay / res, bx / res, by / res
    c0 = math.floor(min(ax, bx) - _TOUCH)
    c1 = math.floor(max(ax, bx) + _TOUCH) + 1
    r0 = math.floor(min(ay, by) - _TOUCH)
    r1 = math.floor(max(ay, by) + _TOUCH) + 1
    dx, dy = bx - ax, by - ay
    norm = math.hypot(dx, dy)
    nx = ny = 0.0
    if norm > 0.0:
        nx, ny = -dy / norm, dx / norm
    for r in range(r0, r1):
        for c in range(c0, c1):
            if norm > 0.0:
                base = (c - ax) * nx + (r - ay) * ny
                e1 = base + nx
                e2 = base + ny
                e3 = base + nx + ny
                lo = min(min(base, e1), min(e2, e3))
                hi = max(max(base, e1), max(e2, e3))
                if not (lo <= _TOUCH and hi >= -_TOUCH):
                    continue
            if not _standable(m, r, c, x_lo, x_hi, y_lo, y_hi, res, dr, dc):
                return False
    return True


@jit()
def _swept_free(m: NDArray[np.int8], ax: float, ay: float, bx: float, by: float, res: float,
                rad: float, n_rows: int, n_cols: int) -> bool:
    """Whether every cell :meth:`MotionModel.swept_cells` gives for ``a``-``b`` [units] lies
    in the grid and is known free in ``m`` (the same arithmetic, cell by cell)."""
    xmin, xmax = min(ax, bx) - rad, max(ax, bx) + rad
    ymin, ymax = min(ay, by) - rad, max(ay, by) + rad
    c0 = math.floor(xmin / res - 0.5)
    c1 = math.ceil(xmax / res - 0.5) + 1
    r0 = math.floor(ymin / res - 0.5)
    r1 = math.ceil(ymax / res - 0.5) + 1
    dx, dy = bx - ax, by - ay
    l2 = dx * dx + dy * dy
    rad2 = rad * rad
    for r in range(r0, r1):
        yy = (r + 0.5) * res
        for c in range(c0, c1):
            xx = (c + 0.5) * res
            t = 0.0
            if l2 > 0.0:
                t = min(max(((xx - ax) * dx + (yy - ay) * dy) / l2, 0.0), 1.0)
            ex = xx - (ax + t * dx)
            ey = yy - (ay + t * dy)
            if ex * ex + ey * ey <= rad2:
                if r < 0 or r >= n_rows or c < 0 or c >= n_cols or m[r, c] != FREE:
                    return False
    return True


def polyline_length(points: list[Point] | tuple[Point, ...]) -> float:
    """Length of a polyline [units]."""
    return float(sum(math.hypot(b[0] - a[0], b[1] - a[1])
                     for a, b in zip(points[:-1], points[1:], strict=True)))


def _axis_limit(a: float, u: float, lo: float, hi: float, length: float) -> float:
    """Largest ``t`` in ``[0, length]`` with ``lo <= a + t*u <= hi`` as computed in floating
    point, for ``a`` in ``[lo, hi]`` (the coordinate is monotone in ``t``). The closed form
    ``(hi - a) / u`` (or ``(lo - a) / u``) is exact up to rounding unless ``|u|`` is tiny (a
    bearing a rounding error off an axis), where the coordinate moves by whole ulps only:
    bisection on the floating-point test then."""
    if lo <= a + length * u <= hi:
        return length
    t = ((hi - a) if u > 0.0 else (lo - a)) / u
    if abs(u) >= 1e-6:
        return min(max(t, 0.0), length)
    ok, bad = 0.0, length
    while bad - ok > 1e-12 * max(length, 1.0):
        mid = 0.5 * (ok + bad)
        if lo <= a + mid * u <= hi:
            ok = mid
        else:
            bad = mid
    return ok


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
class MotionModel(OptionsMixin):
    """The robot's motion rules in an area ``[0, width] x [0, height]``.

    Parameters
    ----------
    width, height : float
        Area size [units].
    resolution : float
        Grid cell size [units/cell].
    clearance : float
        Robot clearance radius [units], at most ``Limits.max_clearance_cells`` cells: every
        motion check allocates the clearance disk's bounding square.
    min_move : float
        Below this executed distance [units] the fallback stays and only turns; ``None``
        means one cell.
    limits : Limits, optional
        Keyword only, not stored: the limits ``clearance`` is checked against (default
        :data:`~hqcnbv.foundation.limits.DEFAULT_LIMITS`).

    Raises
    ------
    ConfigError
        Naming the field at fault.
    """

    width: float
    height: float
    resolution: float
    clearance: float = 0.25
    min_move: float | None = None
    _: KW_ONLY
    limits: InitVar[Limits | None] = None

    def __post_init__(self, limits: Limits | None) -> None:
        for name in ("width", "height", "resolution"):
            check_positive(getattr(self, name), name)
        check_positive(self.clearance, "clearance", allow_zero=True)
        if self.min_move is not None:
            check_positive(self.min_move, "min_move", allow_zero=True)
        lim = DEFAULT_LIMITS if limits is None else limits
        cells = self.clearance / self.resolution
        if not cells <= lim.max_clearance_cells:
            raise ConfigError(f"{self.clearance:g} [units] is {cells:.6g} cells at resolution "
                              f"{self.resolution:g}, above the limit of "
                              f"{lim.max_clearance_cells:g} cells (Limits.max_clearance_cells)",
                              field="clearance")

    @property
    def radius(self) -> float:
        """Effective clearance radius [units]: ``max(clearance, resolution / sqrt(2))``."""
        return clearance_radius(self.clearance, self.resolution)

    @property
    def stay_threshold(self) -> float:
        """Executed distance [units] below which the fallback stays in place."""
        return self.resolution if self.min_move is None else self.min_move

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

    def touched_cells(self, a: Point, b: Point) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """Cells whose closed square the segment ``a``-``b`` touches (a tolerance of 1e-9
        cells towards touching), inside the grid or not.

        Returns
        -------
        rows, cols : ndarray of int
        """
        res = self.resolution
        ax, ay, bx, by = a[0] / res, a[1] / res, b[0] / res, b[1] / res
        cols = np.arange(math.floor(min(ax, bx) - _TOUCH), math.floor(max(ax, bx) + _TOUCH) + 1)
        rows = np.arange(math.floor(min(ay, by) - _TOUCH), math.floor(max(ay, by) + _TOUCH) + 1)
        cc, rr = np.meshgrid(cols, rows)
        dx, dy = bx - ax, by - ay
        norm = math.hypot(dx, dy)
        if norm > 0.0:
            # signed distances [cells] of the square's corners from the segment's line
            nx, ny = -dy / norm, dx / norm
            base = (cc - ax) * nx + (rr - ay) * ny
            corners = np.stack([base, base + nx, base + ny, base + nx + ny])
            keep = (corners.min(axis=0) <= _TOUCH) & (corners.max(axis=0) >= -_TOUCH)
            rr, cc = rr[keep], cc[keep]
        return rr.ravel().astype(np.intp), cc.ravel().astype(np.intp)

    def footprint(self, p: Point) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """The cells the standing rule checks for a robot at ``p``: the clearance disks of the
        cells whose closed square holds ``p``, and the cells within :attr:`radius` of ``p``;
        only those inside the grid, without repeats.

        Returns
        -------
        rows, cols : ndarray of int
        """
        tr, tc = self.touched_cells(p, p)
        dr, dc = _disk_offsets(self.clearance, self.resolution)
        sr, sc, _ = self.swept_cells(p, p)
        rr = np.concatenate([(tr[:, None] + dr[None, :]).ravel(), sr])
        cc = np.concatenate([(tc[:, None] + dc[None, :]).ravel(), sc])
        n_rows = int(round(self.height / self.resolution))
        n_cols = int(round(self.width / self.resolution))
        keep = (rr >= 0) & (rr < n_rows) & (cc >= 0) & (cc < n_cols)
        flat = np.unique(rr[keep] * n_cols + cc[keep])
        return (flat // n_cols).astype(np.intp), (flat % n_cols).astype(np.intp)

    def standable_at(self, m: NDArray[np.int8], rows: NDArray[np.intp],
                     cols: NDArray[np.intp]) -> NDArray[np.bool_]:
        """Whether each cell ``(rows[k], cols[k])`` is standable in map ``m`` (the module's
        rule 3; cells outside the grid are not)."""
        n_rows, n_cols = m.shape
        res, cl = self.resolution, self.clearance
        x = (cols + 0.5) * res
        y = (rows + 0.5) * res
        ok = (cl <= x) & (x <= self.width - cl) & (cl <= y) & (y <= self.height - cl)
        dr, dc = _disk_offsets(cl, res)
        rr = rows[:, None] + dr[None, :]
        cc = cols[:, None] + dc[None, :]
        inside = (rr >= 0) & (rr < n_rows) & (cc >= 0) & (cc < n_cols)
        free = np.zeros(rr.shape, dtype=bool)
        free[inside] = m[rr[inside], cc[inside]] == FREE
        return np.asarray(ok & free.all(axis=1), dtype=bool)

    def segment_is_valid(self, m: NDArray[np.int8], a: Point, b: Point) -> bool:
        """Whether the straight move ``a`` -> ``b`` is valid in map ``m`` (rules 1-3 of
        the Notes).

        Notes
        -----
        A straight segment is valid iff

        1. it stays in the area (the robot's clearance disk inside ``[0, W] x [0, H]`` at both
           ends, hence all along);
        2. every cell whose centre lies within the robot's clearance radius of the segment is
           *known free* in the robot's map ``M`` (the *sweep*). The radius used is
           ``max(clearance, resolution/sqrt(2))``: a segment that crosses a cell's interior
           passes within half a diagonal of its centre, so a valid segment never crosses a
           cell that is not known free (and known-free cells are free in the ground truth);
        3. every cell whose closed square the segment touches is *standable* in ``M``
           (:func:`hqcnbv.world.standing.standable_cells` on the known-free cells: its whole
           clearance disk about its centre is known free and inside the grid, and its centre
           is at least ``clearance`` from the area's border).

        Rule 3 is the standing rule the planners' grid graph, the scene generator and the
        coverage ceiling use, applied to every point of a move: the robot is somewhere only
        when it is on a cell where it may stand. Without it, the sweep alone lets a robot whose
        disk is as wide as a two-cell gap slip through the gap off the cell centres (the disk
        then holds no blocked centre), where no standable cell, hence no grid path and no
        ceiling pose, exists. With it, the positions a sequence of valid moves reaches are
        exactly the cells 4-connected through standable cells to the start's (a segment's
        touched squares form a 4-connected chain, and an axis step between two standable
        centres is valid).
        """
        if not (self.in_area(*a) and self.in_area(*b)):
            return False
        # compiled: the arithmetic of touched_cells, standable_at and swept_cells, cell by
        # cell (tested equal to the array path, _segment_is_valid_numpy)
        mm = np.ascontiguousarray(m, dtype=np.int8)
        res, cl = float(self.resolution), float(self.clearance)
        dr, dc = _disk_offsets(self.clearance, self.resolution)
        box = (cl, float(self.width - cl), cl, float(self.height - cl))
        ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
        if not _touched_standable(mm, bx, by, bx, by, res, *box, dr, dc):
            return False  # the cheap test that rejects most moves first
        if not _swept_free(mm, ax, ay, bx, by, res, float(self.radius),
                           int(round(self.height / res)), int(round(self.width / res))):
            return False
        return bool(_touched_standable(mm, ax, ay, bx, by, res, *box, dr, dc))

    def _segment_is_valid_numpy(self, m: NDArray[np.int8], a: Point, b: Point) -> bool:
        """:meth:`segment_is_valid` by the array methods: the reference of the compiled
        path (tests)."""
        if not (self.in_area(*a) and self.in_area(*b)):
            return False
        rows, cols = self.touched_cells(b, b)
        if not bool(self.standable_at(m, rows, cols).all()):
            return False
        rows, cols, outside = self.swept_cells(a, b)
        if outside or not bool(np.all(m[rows, cols] == FREE)):
            return False
        rows, cols = self.touched_cells(a, b)
        return bool(self.standable_at(m, rows, cols).all())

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

    def ray_reach(self, m: NDArray[np.int8], a: Point, angles: NDArray[np.float64] | list[float]
                  | tuple[float, ...], length: float) -> NDArray[np.float64]:
        """Length of the longest valid straight move from ``a`` along each bearing, capped.

        The exact, vectorised counterpart of :meth:`furthest_valid` for many bearings at once.
        The move of length ``t`` along bearing ``phi`` ends at
        ``(a[0] + t * math.cos(phi), a[1] + t * math.sin(phi))``; the returned ``t`` is itself
        valid under :meth:`segment_is_valid` (checked with its own arithmetic) and lies at most
        about ``1e-5`` [units] below the true boundary of the valid prefix (typically ``1e-9``),
        where :meth:`furthest_valid`'s bisection stops up to ``resolution / 8`` below it.

        Parameters
        ----------
        m : ndarray of int8, shape (n_rows, n_cols)
            The robot's map ``M``.
        a : (x, y)
            Start position [units].
        angles : array_like of float, shape (n,)
            Bearings [rad] from +x, counter-clockwise.
        length : float
            Cap [units]: the longest move considered.

        Returns
        -------
        ndarray of float, shape (n,)
            Reach per bearing [units], in ``[0, length]``; all 0 when standing at ``a`` is
            invalid.

        Notes
        -----
        Closed form: the distance from a fixed cell centre ``c`` to the segment ``a``-``a+t*u``
        does not increase with ``t``, so the valid lengths form a prefix. With ``s`` the
        along-bearing and ``h`` the perpendicular offset of ``c`` from ``a``, a blocking centre
        (not known free, or outside the grid) first comes within :attr:`radius` at
        ``t = s - sqrt(radius**2 - h**2)`` (when ``s > 0`` and ``|h| <= radius``); the area
        limits of :meth:`in_area` bound ``t`` linearly. Only blocking cells with a free
        4-neighbour need testing: when ``radius > resolution / sqrt(2)`` (always, see
        :attr:`radius`), the disk that first touches a blocking centre already holds that
        centre's 4-neighbour nearest to the disk's centre strictly inside, so that neighbour is
        free. The radius is inflated by ``1e-10`` [units^2] in the closed form (a margin far
        above rounding); the end points are then re-checked with :meth:`swept_cells`'
        arithmetic and shortened in the rare case rounding still fails them. Rule 3 (the
        standing rule) bounds ``t`` by the entry distance of the ray into the closed square of
        the first cell that is not standable (a slab test), re-checked the same way with
        :meth:`segment_is_valid`.
        """
        ang = np.atleast_1d(np.asarray(angles, dtype=np.float64)).reshape(-1)
        out = np.zeros(ang.shape, dtype=np.float64)
        ax, ay = float(a[0]), float(a[1])
        length = float(length)
        if ang.size == 0 or not (math.isfinite(ax) and math.isfinite(ay)):
            return out
        if not self.segment_is_valid(m, (ax, ay), (ax, ay)) or not length > 0.0:
            return out
        ux = np.array([math.cos(v) for v in ang.tolist()], dtype=np.float64)
        uy = np.array([math.sin(v) for v in ang.tolist()], dtype=np.float64)
        res, rad, cl = self.resolution, self.radius, self.clearance
        x_hi, y_hi = self.width - cl, self.height - cl
        t = np.array([min(_axis_limit(ax, cx, cl, x_hi, length),
                          _axis_limit(ay, cy, cl, y_hi, length))
                      for cx, cy in zip(ux.tolist(), uy.tolist(), strict=True)])

        # blocking cells with a free 4-neighbour, in a window around the reachable disk
        n_rows, n_cols = m.shape
        ext = length + rad + 2.0 * res
        pad = int(math.ceil(rad / res)) + 2  # outside-grid cells that can matter
        c0 = max(int(math.floor((ax - ext) / res)), -pad)
        c1 = min(int(math.floor((ax + ext) / res)) + 1, n_cols + pad)
        r0 = max(int(math.floor((ay - ext) / res)), -pad)
        r1 = min(int(math.floor((ay + ext) / res)) + 1, n_rows + pad)
        free = np.zeros((r1 - r0, c1 - c0), dtype=bool)
        gr0, gr1, gc0, gc1 = max(r0, 0), min(r1, n_rows), max(c0, 0), min(c1, n_cols)
        if gr1 > gr0 and gc1 > gc0:
            free[gr0 - r0:gr1 - r0, gc0 - c0:gc1 - c0] = m[gr0:gr1, gc0:gc1] == FREE
        touch = np.zeros_like(free)
        touch[1:, :] |= free[:-1, :]
        touch[:-1, :] |= free[1:, :]
        touch[:, 1:] |= free[:, :-1]
        touch[:, :-1] |= free[:, 1:]
        rr, cc = np.nonzero(touch & ~free)
        cx = (cc + c0 + 0.5) * res  # the same arithmetic as swept_cells
        cy = (rr + r0 + 0.5) * res
        ox, oy = cx - ax, cy - ay
        near = ox * ox + oy * oy <= (length + rad + res) ** 2
        cx, cy, ox, oy = cx[near], cy[near], ox[near], oy[near]
        s = ux[:, None] * ox[None, :] + uy[:, None] * oy[None, :]
        h = ux[:, None] * oy[None, :] - uy[:, None] * ox[None, :]
        q2 = (rad * rad + 1e-10) - h * h
        hit = (s > 0.0) & (q2 >= 0.0)
        t_hit = np.where(hit, s - np.sqrt(np.maximum(q2, 0.0)), np.inf).min(axis=1, initial=np.inf)
        t = np.minimum(t, np.maximum(t_hit, 0.0))
        t = np.minimum(t, self._standing_reach(m, ax, ay, ux, uy, r0, r1, c0, c1))
        # pairs (bearing, centre) for the exact re-check: closed-form distance to the segment
        # within 1e-6 of the radius (rounding cannot move any other centre inside it)
        d2 = np.where(s <= 0.0, (ox * ox + oy * oy)[None, :],
                      np.where(s >= t[:, None], (s - t[:, None]) ** 2 + h * h, h * h))
        bi, bk = np.nonzero(d2 <= (rad + 1e-6) ** 2)
        # shorten what rounding still makes invalid, re-checked with in_area's and
        # swept_cells' own arithmetic, backing off by 1e-9, 2e-9, 4e-9, ... [units]
        rad2 = rad * rad
        xx, yy = cx[bk], cy[bk]
        back = np.full(t.shape, 1e-9)
        for _ in range(80):
            px, py = ax + t * ux, ay + t * uy
            bad = ~((cl <= px) & (px <= x_hi) & (cl <= py) & (py <= y_hi))
            if bi.size:
                dx, dy = px[bi] - ax, py[bi] - ay
                l2 = dx * dx + dy * dy
                with np.errstate(divide="ignore", invalid="ignore"):
                    f = np.where(l2 > 0.0,
                                 np.clip(((xx - ax) * dx + (yy - ay) * dy) / l2, 0.0, 1.0), 0.0)
                ex = xx - (ax + f * dx)
                ey = yy - (ay + f * dy)
                bad[bi[ex * ex + ey * ey <= rad2]] = True
            bad &= t > 0.0
            if not bad.any():
                break
            t[bad] = np.maximum(t[bad] - back[bad], 0.0)
            back[bad] *= 2.0
        for k in np.flatnonzero(t > 0.0).tolist():  # rule 3 with touched_cells' arithmetic
            step = 1e-9
            while t[k] > 0.0 and not self.segment_is_valid(
                    m, (ax, ay), (ax + t[k] * ux[k], ay + t[k] * uy[k])):
                t[k] = max(t[k] - step, 0.0)
                step *= 2.0
        return t

    def _standing_reach(self, m: NDArray[np.int8], ax: float, ay: float,
                        ux: NDArray[np.float64], uy: NDArray[np.float64],
                        r0: int, r1: int, c0: int, c1: int) -> NDArray[np.float64]:
        """Per bearing, the distance [units] at which the ray from ``(ax, ay)`` first touches
        the closed square of a cell that is not standable (rows ``r0:r1``, cols ``c0:c1``
        searched; ``inf`` if none), shortened by a margin of 1e-9 cells.

        Only non-standable cells with a standable 8-neighbour can be touched first: the ray
        starts on a standable cell, and where it first touches another square it still
        touches the last standable one, which shares that point.
        """
        res = self.resolution
        rows, cols = np.mgrid[r0 - 1:r1 + 1, c0 - 1:c1 + 1]
        st = self.standable_at(m, rows.ravel().astype(np.intp),
                               cols.ravel().astype(np.intp)).reshape(rows.shape)
        near = np.zeros_like(st)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                near[1:-1, 1:-1] |= st[1 + dr:st.shape[0] - 1 + dr, 1 + dc:st.shape[1] - 1 + dc]
        block = near & ~st
        block[[0, -1], :] = False
        block[:, [0, -1]] = False
        br, bc = rows[block].astype(np.float64), cols[block].astype(np.float64)
        out = np.full(ux.shape, np.inf)
        if br.size == 0:
            return out
        px, py = ax / res, ay / res

        def slab(p: float, u: NDArray[np.float64], lo: NDArray[np.float64]
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
            lo_, hi_ = lo[None, :] - _TOUCH, lo[None, :] + 1.0 + _TOUCH
            uu = u[:, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                t0, t1 = (lo_ - p) / uu, (hi_ - p) / uu
            inside = (lo_ <= p) & (p <= hi_)
            zero = uu == 0.0
            enter = np.where(zero, np.where(inside, -np.inf, np.inf), np.minimum(t0, t1))
            leave = np.where(zero, np.where(inside, np.inf, -np.inf), np.maximum(t0, t1))
            return enter, leave

        ex, lx = slab(px, ux, bc)
        ey, ly = slab(py, uy, br)
        enter, leave = np.maximum(ex, ey), np.minimum(lx, ly)
        hit = (enter <= leave) & (leave >= 0.0)
        first = np.where(hit, np.maximum(enter, 0.0), np.inf).min(axis=1)
        return np.asarray(np.where(np.isfinite(first), np.maximum(first - _TOUCH, 0.0) * res,
                                   np.inf), dtype=np.float64)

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
