"""The 2D camera: a field-of-view wedge with a maximum range, and exact grid line of sight.

A cell is observed from a pose iff its centre is within range, inside the field of view, and
the open segment from the camera to the centre crosses the interior of no blocking cell other
than the cell itself. The first blocking cell a ray meets is therefore observed (as occupied).

The line of sight is exact, not sampled: for every candidate cell the segment is cut at every
grid line it crosses (in grid units), and each piece of positive length is looked up once.
This is the vectorised form of Amanatides and Woo's grid traversal.
"""

from __future__ import annotations

import math
from dataclasses import KW_ONLY, InitVar, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import DEFAULT_LIMITS, Limits
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_positive, check_real
from hqcnbv.world.grid import FREE, OCCUPIED
from hqcnbv.world.pose import Pose

__all__ = ["Camera", "candidate_cells", "visible_cells", "observe"]

_EPS = 1e-9
_PIECES = 4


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
    if camera.fov < 2.0 * math.pi - 1e-12:
        ang = np.arctan2(dyy, dxx) - theta
        ang = (ang + math.pi) % (2.0 * math.pi) - math.pi
        mask &= (np.abs(ang) <= camera.fov / 2.0 + 1e-12) | (d2 < 1e-18)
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
        The visible cells (a blocking cell that a ray reaches is visible).

    Notes
    -----
    A summed-area table first clears every candidate whose bounding box (camera cell to target
    cell) holds no blocking cell but the target; only the rest is traversed exactly. With a
    360-degree camera and ``among`` (a planner's gain: the unknown cells, with the known
    occupied ones blocking), an angular screening decides most cells first (see
    :func:`_visible_screened`; the result is the same, tested cell for cell).
    """
    if among is not None:
        if among.shape != blocking.shape:
            raise ConfigError(f"shape {among.shape} differs from the map's {blocking.shape}",
                              field="among")
        if camera.fov >= 2.0 * math.pi - 1e-12:
            return _visible_screened(blocking, among, pose, camera, resolution)
    return _visible_exact(blocking, pose, camera, resolution, among)


def _visible_exact(blocking: NDArray[np.bool_], pose: Pose, camera: Camera, resolution: float,
                   among: NDArray[np.bool_] | None) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """:func:`visible_cells` by the exact traversal of every candidate (see its Notes)."""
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


_N_BINS = 4096
_ANG_IN = 1e-7    # [rad] widening of a blocking cell's angular span (visible test)
_ANG_OUT = 1e-4   # [rad] narrowing of a blocking cell's angular span (hidden test)
_DIST = 1e-6      # [cells] distance margin of both tests
_NEAR = 1e-3      # [cells] a blocking cell this close to the camera: defer everything
_DEEP = 0.05      # [cells] blocking cells nearer than this never prove a cell hidden
_BOX_PAIRS = 200_000  # most (undecided cell, blocking cell) pairs screened


def _fill_min(buf: NDArray[np.float64], first: NDArray[np.int64], last: NDArray[np.int64],
              value: NDArray[np.float64]) -> None:
    """``buf[i % n] = min(buf[i % n], value[k])`` for every ``first[k] <= i <= last[k]``."""
    count = np.maximum(last - first + 1, 0)
    total = int(count.sum())
    if total == 0:
        return
    ends = np.cumsum(count)
    idx = np.arange(total, dtype=np.int64) - np.repeat(ends - count - first, count)
    np.minimum.at(buf, idx % buf.size, np.repeat(value, count))


def _boxes_decide(tx: NDArray[np.floating[Any]], ty: NDArray[np.floating[Any]],
                  x0: NDArray[np.floating[Any]], y0: NDArray[np.floating[Any]]
                  ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Segment-versus-square test with margins, per pair: segment ``0 -> (tx, ty)`` and unit
    square ``[x0, x0+1] x [y0, y0+1]`` [cells], all four arrays aligned.

    Returns ``(touch, cross)``: whether the segment meets the square grown by ``_DIST``, and
    whether it crosses the square shrunk by ``_DIST`` over a parameter length above
    ``_DIST`` (the sensor's tolerance is ``1e-9``). Slab clipping; a zero direction component
    becomes ``1e-300`` (the components are differences of floats of order one, so a nonzero
    one is never that small), which gives the infinite or empty slab parameters of the limit.
    """
    dx = np.where(tx == 0.0, 1e-300, tx)
    dy = np.where(ty == 0.0, 1e-300, ty)
    off = np.array([-_DIST, 1.0 + _DIST, _DIST, 1.0 - _DIST])[:, None]
    ax = (x0[None, :] + off) / dx[None, :]  # rows: grown lo, grown hi, shrunk lo, shrunk hi
    ay = (y0[None, :] + off) / dy[None, :]
    enter = np.maximum(np.maximum(np.minimum(ax[0::2], ax[1::2]),
                                  np.minimum(ay[0::2], ay[1::2])), 0.0)
    leave = np.minimum(np.minimum(np.maximum(ax[0::2], ax[1::2]),
                                  np.maximum(ay[0::2], ay[1::2])), 1.0)
    return leave[0] >= enter[0], leave[1] - enter[1] > _DIST


def _visible_screened(blocking: NDArray[np.bool_], unknown: NDArray[np.bool_], pose: Pose,
                      camera: Camera, resolution: float
                      ) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """``_visible_exact(blocking, pose, camera, resolution, unknown)``, same arrays in the
    same order, faster for a 360-degree camera. When some tested cell is itself blocking (not
    so for a map's unknown cells and known-occupied blockers), everything goes to the exact
    traversal.

    The sensor's rule (a candidate is visible unless the segment to its centre crosses the
    interior of a blocking cell over a parameter length above ``1e-9``) is decided in three
    stages, each only where the previous one is not sure:

    1. An angular buffer of ``_N_BINS`` bearing bins holds, per bin, the nearest distance
       [cells] of a blocking cell whose angular span (widened by ``_ANG_IN``) touches it, and
       the smallest farthest-corner distance of a blocking cell whose span (narrowed by
       ``_ANG_OUT``) covers the whole bin. A candidate nearer than the former misses every
       blocking cell (visible); one farther than the latter passes through that cell, whose
       whole square lies before it, well inside its silhouette (hidden).
    2. The rest (near shadow edges) get an exact segment-versus-square test against the
       blocking cells whose span holds their bearing (:func:`_boxes_decide`).
    3. What is still undecided (a segment through a cell corner or along a cell edge) goes
       to the exact traversal of :func:`visible_cells` itself.

    Every margin is orders of magnitude above rounding and far below the grid scale, so the
    result is the sensor's. Any other camera, a camera outside the grid or a blocking cell
    within ``_NEAR`` cells of the camera defers everything to the exact traversal.
    """
    n_rows, n_cols = blocking.shape
    px, py = pose.x / resolution, pose.y / resolution
    if camera.fov < 2.0 * math.pi - 1e-12 or not (0.0 <= px <= n_cols and 0.0 <= py <= n_rows):
        return _visible_exact(blocking, pose, camera, resolution, unknown)
    rows, cols = candidate_cells(blocking.shape, pose, camera, resolution)
    keep = unknown[rows, cols]
    rows, cols = rows[keep], cols[keep]
    if rows.size == 0:
        return rows, cols
    if blocking[rows, cols].any():  # a blocking target is visible itself: not screened here
        return _visible_exact(blocking, pose, camera, resolution, unknown)
    reach = camera.range / resolution + 2.0
    r0, r1 = max(int(math.floor(py - reach)), 0), min(int(math.floor(py + reach)) + 1, n_rows)
    c0, c1 = max(int(math.floor(px - reach)), 0), min(int(math.floor(px + reach)) + 1, n_cols)
    br, bc = np.nonzero(blocking[r0:r1, c0:c1])
    if br.size == 0:
        return rows, cols
    x0 = (bc + c0).astype(np.float64) - px  # blocking squares [x0, x0+1] x [y0, y0+1] [cells]
    y0 = (br + r0).astype(np.float64) - py
    x1, y1 = x0 + 1.0, y0 + 1.0
    near = np.hypot(np.maximum(np.maximum(x0, -x1), 0.0), np.maximum(np.maximum(y0, -y1), 0.0))
    use = near <= reach
    x0, y0, x1, y1, near = x0[use], y0[use], x1[use], y1[use], near[use]
    if near.size == 0:
        return rows, cols
    if float(near.min()) < _NEAR:
        return _visible_exact(blocking, pose, camera, resolution, unknown)
    far = np.hypot(np.maximum(np.abs(x0), np.abs(x1)), np.maximum(np.abs(y0), np.abs(y1)))
    mid = np.arctan2(y0 + 0.5, x0 + 0.5)
    rel = np.stack([np.arctan2(cy, cx) for cx, cy in ((x0, y0), (x1, y0), (x0, y1), (x1, y1))])
    rel = (rel - mid + math.pi) % (2.0 * math.pi) - math.pi
    lo, hi = mid + rel.min(axis=0), mid + rel.max(axis=0)
    width = 2.0 * math.pi / _N_BINS
    clear = np.full(_N_BINS, np.inf)
    _fill_min(clear, np.floor((lo - _ANG_IN + math.pi) / width).astype(np.int64),
              np.floor((hi + _ANG_IN + math.pi) / width).astype(np.int64), near)
    hidden = np.full(_N_BINS, np.inf)
    deep = near >= _DEEP
    _fill_min(hidden, np.ceil((lo[deep] + _ANG_OUT + math.pi) / width).astype(np.int64),
              np.floor((hi[deep] - _ANG_OUT + math.pi) / width).astype(np.int64) - 1, far[deep])
    tx, ty = cols + 0.5 - px, rows + 0.5 - py
    dist = np.hypot(tx, ty)
    bearing = np.arctan2(ty, tx)
    b = np.floor((bearing + math.pi) / width).astype(np.int64) % _N_BINS
    vis = dist < clear[b] - _DIST
    unsure = ~vis & ~(hidden[b] < dist - _DIST)
    iu = np.flatnonzero(unsure)
    if iu.size and iu.size * near.size <= _BOX_PAIRS:
        # the squares whose widened angular span holds the bearing and that are near enough
        # (the others are missed by far more than rounding), then the exact test per pair
        span = (hi - lo) + 2.0 * _ANG_IN
        turn = (bearing[iu][:, None] - (lo - _ANG_IN)[None, :]) % (2.0 * math.pi)
        pu, pk = np.nonzero((turn <= span[None, :]) & (near[None, :] <= dist[iu][:, None]
                                                      + _DIST))
        touch, cross = _boxes_decide(tx[iu][pu], ty[iu][pu], x0[pk], y0[pk])
        ok = np.bincount(pu[touch], minlength=iu.size) == 0
        gone = np.bincount(pu[cross], minlength=iu.size) > 0
        vis[iu[ok]] = True
        unsure[iu[ok | gone]] = False
    if unsure.any():
        ur, uc = rows[unsure], cols[unsure]
        ask = np.zeros(blocking.shape, dtype=bool)
        ask[ur, uc] = True
        vr, vc = _visible_exact(blocking, pose, camera, resolution, ask)
        seen = np.zeros(blocking.shape, dtype=bool)
        seen[vr, vc] = True
        vis[unsure] = seen[ur, uc]
    return rows[vis], cols[vis]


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
