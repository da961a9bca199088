"""The 2D camera: a field-of-view wedge with a maximum range, and exact grid line of sight."""

from __future__ import annotations

import math
from dataclasses import KW_ONLY, InitVar, dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import DEFAULT_LIMITS, Limits
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_positive, check_real
from hqcnbv.sensor.sightline import visible_in
from hqcnbv.world.grid import FREE, OCCUPIED
from hqcnbv.world.pose import Pose

__all__ = ["Camera", "candidate_cells", "visible_cells", "observe"]

_EPS = 1e-9
_PIECES = 4
_FULL = 2.0 * math.pi - 1e-12  # [rad] a field of view this wide is a full circle


@dataclass(frozen=True)
class Camera(OptionsMixin):
    """A camera with a horizontal field of view and a maximum range.

    Parameters
    ----------
    fov : float
        Field of view [rad], in ``(0, 2*pi]``; the paper uses ``2*pi/3``.
    range : float
        Maximum ray distance [units], at most ``Limits.max_range``; the paper uses 8.
    limits : Limits, optional
        Keyword only, not stored: the limits ``range`` is checked against (default
        :data:`~hqcnbv.foundation.limits.DEFAULT_LIMITS`).

    Raises
    ------
    ConfigError
        Naming ``fov`` or ``range``.
    """

    fov: float = 2.0 * math.pi / 3.0
    range: float = 8.0
    _: KW_ONLY
    limits: InitVar[Limits | None] = None

    def __post_init__(self, limits: Limits | None) -> None:
        check_real(self.fov, "fov", low=0.0, low_open=True, high=2.0 * math.pi + 1e-12)
        check_positive(self.range, "range")
        lim = DEFAULT_LIMITS if limits is None else limits
        if self.range > lim.max_range:
            raise ConfigError(f"{self.range:g} [units] is above the limit of "
                              f"{lim.max_range:g} (Limits.max_range)", field="range")

    def in_fov(self, dx: ArrayLike, dy: ArrayLike, headings: ArrayLike) -> NDArray[np.bool_]:
        """``(H, N)``: whether the cell centre at offset ``(dx[j], dy[j])`` [units] from the
        camera is inside the field of view at heading ``headings[h]`` [rad] (range not
        checked).

        Notes
        -----
        The camera's wedge rule: a centre at the camera (squared distance below 1e-18
        [units^2]) is in every wedge; with ``fov >= 2 pi - 1e-12`` every centre is; otherwise
        :meth:`bearing_in_fov` of ``atan2(dy, dx)``.
        """
        th = np.atleast_1d(np.asarray(headings, dtype=np.float64))
        x = np.asarray(dx, dtype=np.float64)
        y = np.asarray(dy, dtype=np.float64)
        if self.fov >= _FULL:
            return np.ones((th.size, x.size), dtype=bool)
        at = x * x + y * y < 1e-18
        return self.bearing_in_fov(np.arctan2(y, x)[None, :], th[:, None]) | at[None, :]

    def bearing_in_fov(self, bearing: ArrayLike, heading: ArrayLike) -> NDArray[np.bool_]:
        """Whether ``|wrap(bearing - heading)| <= fov / 2 + 1e-12`` [rad], with ``wrap`` into
        ``[-pi, pi)`` as ``(a + pi) % (2 pi) - pi`` (broadcast)."""
        ang = np.asarray(bearing, dtype=np.float64) - np.asarray(heading, dtype=np.float64)
        ang = (ang + math.pi) % (2.0 * math.pi) - math.pi
        return np.asarray(np.abs(ang) <= self.fov / 2.0 + 1e-12, dtype=np.bool_)


def candidate_cells(
    shape: tuple[int, int], pose: Pose, camera: Camera, resolution: float
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Cells whose centre is within range and inside the field of view (no occlusion).

    Returns
    -------
    rows, cols : ndarray of int
        Indices of the candidate cells.
    """
    n_rows, n_cols = shape
    x, y, theta = pose
    r = camera.range
    c0 = max(0, int(math.floor((x - r) / resolution)))
    c1 = min(n_cols, int(math.floor((x + r) / resolution)) + 1)
    r0 = max(0, int(math.floor((y - r) / resolution)))
    r1 = min(n_rows, int(math.floor((y + r) / resolution)) + 1)
    if c1 <= c0 or r1 <= r0:
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty
    cols = np.arange(c0, c1)
    rows = np.arange(r0, r1)
    dx = (cols + 0.5) * resolution - x
    dy = (rows + 0.5) * resolution - y
    dxx, dyy = np.meshgrid(dx, dy)
    d2 = dxx * dxx + dyy * dyy
    mask = d2 <= r * r + _EPS
    if camera.fov < _FULL:
        mask &= camera.in_fov(dxx.ravel(), dyy.ravel(), theta)[0].reshape(mask.shape)
    rr, cc = np.nonzero(mask)
    return (rr + r0).astype(np.intp), (cc + c0).astype(np.intp)


def _crossings(p0: float, d: NDArray[np.float64], k: int) -> NDArray[np.float64]:
    """Parameters ``t`` in (0, 1] at which segments ``p0 + t*d`` cross integer grid lines.

    Returns an ``(N, k)`` array, ascending along axis 1, clipped at 1.0 (no more crossings).
    """
    first = np.where(d > 0, math.floor(p0) + 1.0, math.ceil(p0) - 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = np.where(d != 0, (first - p0) / d, 1.0)
        step = np.where(d != 0, 1.0 / np.abs(d), 0.0)
    t = t0[:, None] + np.arange(k, dtype=np.float64)[None, :] * step[:, None]
    np.minimum(t, 1.0, out=t)
    return t


def _unoccluded(
    blocking: NDArray[np.bool_], px: float, py: float,
    rows: NDArray[np.intp], cols: NDArray[np.intp],
) -> NDArray[np.bool_]:
    """Exact line-of-sight test from ``(px, py)`` [cells] to the centres of ``(rows, cols)``."""
    dx = np.asarray(cols + 0.5 - px, dtype=np.float64)
    dy = np.asarray(rows + 0.5 - py, dtype=np.float64)
    k = int(max(np.abs(dx).max(initial=0.0), np.abs(dy).max(initial=0.0))) + 2
    n = rows.size
    t = np.empty((n, 2 * k + 1))
    t[:, 0] = 0.0
    t[:, 1:k + 1] = _crossings(px, dx, k)
    t[:, k + 1:] = _crossings(py, dy, k)
    t.sort(axis=1)
    t = np.concatenate([t, np.ones((n, 1))], axis=1)
    mid = 0.5 * (t[:, 1:] + t[:, :-1])
    length = t[:, 1:] - t[:, :-1]
    mc = np.floor(px + mid * dx[:, None]).astype(np.intp)
    mr = np.floor(py + mid * dy[:, None]).astype(np.intp)
    n_rows, n_cols = blocking.shape
    np.clip(mc, 0, n_cols - 1, out=mc)
    np.clip(mr, 0, n_rows - 1, out=mr)
    hit = blocking[mr, mc] & (length > _EPS)
    hit &= (mr != rows[:, None]) | (mc != cols[:, None])
    return np.asarray(~hit.any(axis=1), dtype=np.bool_)


def visible_cells(
    blocking: NDArray[np.bool_], pose: Pose, camera: Camera, resolution: float, *,
    among: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Cells visible from ``pose`` when ``blocking`` cells stop rays.

    Parameters
    ----------
    blocking : ndarray of bool, shape (n_rows, n_cols)
        Cells that stop rays: the ground truth's occupied cells when sensing, the map's known
        occupied cells when a planner predicts a view's gain.
    pose : Pose
        Camera pose ``(x [units], y [units], theta [rad])``.
    camera : Camera
        Field of view and range.
    resolution : float
        Cell size [units/cell].
    among : ndarray of bool, shape (n_rows, n_cols), optional
        Test only the cells where ``among`` is True (e.g. the map's unknown cells when
        predicting a view's gain). A cell's line of sight does not depend on which other
        cells are tested, so the result is exactly the full result restricted to ``among``,
        in the same order; ``None`` tests every cell.

    Returns
    -------
    rows, cols : ndarray of int
        The visible cells in row-major order (a blocking cell that a ray reaches is visible).

    Notes
    -----
    A cell is observed from a pose iff its centre is within range, inside the field of view,
    and the open segment from the camera to the centre crosses the interior of no blocking cell
    other than the cell itself. The first blocking cell a ray meets is therefore observed (as
    occupied).

    The line of sight is exact, not sampled: for every candidate cell the segment is cut at
    every grid line it crosses (in grid units), and each piece of positive length is looked up
    once (Amanatides and Woo's grid traversal).

    The candidates are those of :func:`candidate_cells` (restricted to ``among``), found by
    the compiled :func:`hqcnbv.sensor.sightline.view_candidates` with the camera's own float
    arithmetic; each one's line of sight is decided by the compiled traversal of
    :mod:`hqcnbv.sensor.sightline`, which does the arithmetic of the vectorised
    :func:`_visible_numpy` operation for operation (the two are tested equal cell for cell).
    """
    if among is not None and among.shape != blocking.shape:
        raise ConfigError(f"shape {among.shape} differs from the map's {blocking.shape}",
                          field="among")
    blk = np.ascontiguousarray(blocking, dtype=np.bool_)
    tested = blk if among is None else np.ascontiguousarray(among, dtype=np.bool_)
    return visible_in(blk, tested, among is not None, float(pose.x), float(pose.y),
                      float(camera.range), float(resolution), float(pose.theta),
                      camera.fov / 2.0 + 1e-12, bool(camera.fov >= _FULL),
                      pose.x / resolution, pose.y / resolution)


def _visible_numpy(blocking: NDArray[np.bool_], pose: Pose, camera: Camera, resolution: float,
                   among: NDArray[np.bool_] | None) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """:func:`visible_cells` in vectorised NumPy: the reference of the compiled path (tests
    and ``benchmarks/bench_core.py``).

    A summed-area table first clears every candidate whose bounding box (camera cell to target
    cell) holds no blocking cell but the target; only the rest is traversed exactly.
    """
    rows, cols = candidate_cells(blocking.shape, pose, camera, resolution)
    if among is not None:
        keep = among[rows, cols]
        rows, cols = rows[keep], cols[keep]
    if rows.size == 0:
        return rows, cols
    px, py = pose.x / resolution, pose.y / resolution
    n_rows, n_cols = blocking.shape
    cr = min(max(int(math.floor(py)), 0), n_rows - 1)
    cc = min(max(int(math.floor(px)), 0), n_cols - 1)
    r0, r1 = min(int(rows.min()), cr), max(int(rows.max()), cr) + 1
    c0, c1 = min(int(cols.min()), cc), max(int(cols.max()), cc) + 1
    window = blocking[r0:r1, c0:c1]
    if not window.any():
        return rows, cols
    sat = np.zeros((r1 - r0 + 1, c1 - c0 + 1), dtype=np.int32)
    np.cumsum(np.cumsum(window, axis=0, dtype=np.int32), axis=1, out=sat[1:, 1:])
    # Split each segment into pieces; a piece crosses only cells in the box spanned by the
    # cells of its two ends, so a segment whose boxes hold no blocking cell is clear.
    f = np.linspace(0.0, 1.0, _PIECES + 1)
    tc = cols + 0.5 - px
    tr = rows + 0.5 - py
    pc = np.floor(px + f[:, None] * tc[None, :]).astype(np.intp) - c0
    pr = np.floor(py + f[:, None] * tr[None, :]).astype(np.intp) - r0
    np.clip(pc, 0, c1 - c0 - 1, out=pc)
    np.clip(pr, 0, r1 - r0 - 1, out=pr)
    lo_r = np.minimum(pr[:-1], pr[1:])
    hi_r = np.maximum(pr[:-1], pr[1:]) + 1
    lo_c = np.minimum(pc[:-1], pc[1:])
    hi_c = np.maximum(pc[:-1], pc[1:]) + 1
    in_box = sat[hi_r, hi_c] - sat[lo_r, hi_c] - sat[hi_r, lo_c] + sat[lo_r, lo_c]
    tgt_r, tgt_c = rows - r0, cols - c0
    has_tgt = (lo_r <= tgt_r) & (tgt_r < hi_r) & (lo_c <= tgt_c) & (tgt_c < hi_c)
    in_box -= has_tgt * blocking[rows, cols]
    in_box = in_box.sum(axis=0)
    ok = in_box == 0
    suspect = np.flatnonzero(~ok)
    if suspect.size:
        ok[suspect] = _unoccluded(blocking, px, py, rows[suspect], cols[suspect])
    return rows[ok], cols[ok]


def observe(
    occupancy: NDArray[np.bool_],
    m: NDArray[np.int8],
    pose: Pose,
    camera: Camera,
    resolution: float,
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Sense from ``pose``: write what the camera sees into the map ``m`` in place.

    Parameters
    ----------
    occupancy : ndarray of bool
        Ground truth (``True`` = occupied).
    m : ndarray of int8
        The robot's map, updated in place with :data:`FREE` / :data:`OCCUPIED`.

    Returns
    -------
    rows, cols : ndarray of int
        The cells observed by this view.
    """
    rows, cols = visible_cells(occupancy, pose, camera, resolution)
    m[rows, cols] = np.where(occupancy[rows, cols], OCCUPIED, FREE).astype(np.int8)
    return rows, cols
