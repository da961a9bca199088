"""Information gain of a viewpoint from the robot's map alone: the number of *unknown* cells its
camera would see, known occupied cells occluding and unknown cells not (the optimistic model of
nbvplanner), by the sensor's exact ray casting.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.foundation.jit import jit
from hqcnbv.sensor.camera import Camera, visible_cells
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = [
    "view_gain",
    "view_gains",
    "visible_unknown",
    "heading_gains",
    "wedge_sums",
    "even_headings",
]

_TWO_PI = 2.0 * math.pi
_EDGE = 1e-9  # [rad] bearings this close to a wedge edge are decided by the wrap test


def visible_unknown(
    m: NDArray[np.int8], pose: Pose, camera: Camera, resolution: float,
    *, blocking: NDArray[np.bool_] | None = None, unknown: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """The unknown cells of ``m`` that a camera at ``pose`` would see.

    Parameters
    ----------
    m : ndarray of int8
        The robot's map.
    blocking, unknown : ndarray of bool, optional
        ``m == OCCUPIED`` and ``m == UNKNOWN`` precomputed (pass them when scoring many poses
        on one map). Only unknown cells are traced (``visible_cells(..., among=unknown)``).
    """
    if blocking is None:
        blocking = m == OCCUPIED
    if unknown is None:
        unknown = m == UNKNOWN
    return visible_cells(blocking, pose, camera, resolution, among=unknown)


def view_gain(m: NDArray[np.int8], pose: Pose, camera: Camera, resolution: float,
              *, blocking: NDArray[np.bool_] | None = None,
              unknown: NDArray[np.bool_] | None = None) -> int:
    """Number of unknown cells visible from ``pose`` (see :func:`visible_unknown`)."""
    return int(visible_unknown(m, pose, camera, resolution, blocking=blocking,
                               unknown=unknown)[0].size)


def view_gains(m: NDArray[np.int8], poses: Iterable[Pose], camera: Camera,
               resolution: float) -> NDArray[np.int64]:
    """:func:`view_gain` for many poses on one map."""
    blocking, unknown = m == OCCUPIED, m == UNKNOWN
    return np.array([view_gain(m, p, camera, resolution, blocking=blocking, unknown=unknown)
                     for p in poses], dtype=np.int64)


def even_headings(n: int) -> NDArray[np.float64]:
    """``n`` evenly spaced headings ``2*pi*k/n`` wrapped into ``[-pi, pi)`` [rad]."""
    th = _TWO_PI * np.arange(n) / n
    return np.asarray((th + np.pi) % _TWO_PI - np.pi, dtype=np.float64)


def wedge_sums(dx: NDArray[np.floating[Any]], dy: NDArray[np.floating[Any]],
               headings: Sequence[float] | NDArray[np.float64], camera: Camera,
               weight: NDArray[np.floating[Any]] | None = None) -> NDArray[Any]:
    """Per heading, the number (or summed weight) of the given cells inside the camera wedge.

    Parameters
    ----------
    dx, dy : ndarray of float, shape (N,)
        Offsets from the camera to the cell centres [units] (cells already known to be
        visible and within range).
    headings : sequence of float, length H
        Camera headings [rad] (any real value).
    camera : Camera
        Its field of view and wedge rule (:meth:`~hqcnbv.sensor.camera.Camera.in_fov`).
    weight : ndarray of float, shape (N,), optional
        Weight of each cell; ``None`` counts cells.

    Returns
    -------
    ndarray, shape (H,)
        int64 counts when ``weight`` is None, else float64 sums of ``weight``.

    Notes
    -----
    The camera's own wedge rule (:meth:`hqcnbv.sensor.camera.Camera.in_fov`), evaluated for
    ``H`` headings and ``N`` cells in O((N + H) log N): the bearings are sorted once and each
    wedge is summed from a cumulative sum by binary search, on the wedge's interval and its
    two ``2 pi`` shifts. Cells whose bearing lies within 1e-9 [rad] of
    a wedge edge are then decided by the wrap test itself, so the result equals the camera's
    rule exactly, not just up to rounding. Counts (``weight`` None) take the compiled
    :func:`_wedge_counts`, the same tests cell by cell (tested equal to this path).
    """
    th = np.asarray(headings, dtype=np.float64).ravel()
    n_h = th.size
    dx = np.asarray(dx, dtype=np.float64)
    dy = np.asarray(dy, dtype=np.float64)
    counting = weight is None
    w: NDArray[Any] = (np.ones(dx.size, dtype=np.int64) if weight is None
                       else np.asarray(weight, dtype=np.float64))
    out_dtype = np.int64 if counting else np.float64
    if dx.size == 0:
        return np.zeros(n_h, dtype=out_dtype)
    half = camera.fov / 2.0 + 1e-12
    if camera.fov >= _TWO_PI - 1e-12 or half >= math.pi:  # the wedge is the whole circle
        return np.full(n_h, w.sum(), dtype=out_dtype)
    if counting:
        return np.asarray(_wedge_counts(np.ascontiguousarray(dx), np.ascontiguousarray(dy),
                                        np.ascontiguousarray(th), half),
                          dtype=np.int64)
    at_camera = dx * dx + dy * dy < 1e-18
    everywhere = w[at_camera].sum()
    if at_camera.any():
        dx, dy, w = dx[~at_camera], dy[~at_camera], w[~at_camera]
    bearing = np.arctan2(dy, dx)
    order = np.argsort(bearing, kind="stable")
    b = bearing[order]
    ws = w[order]
    h = np.where(np.abs(th) > math.pi, (th + math.pi) % _TWO_PI - math.pi, th)
    lo = np.concatenate((h - half, h - half - _TWO_PI, h - half + _TWO_PI))
    hi = np.concatenate((h + half, h + half - _TWO_PI, h + half + _TWO_PI))
    i_lo = np.searchsorted(b, lo, side="left")
    i_hi = np.searchsorted(b, hi, side="right")
    if counting:
        total = (i_hi - i_lo).reshape(3, n_h).sum(axis=0) + everywhere
    else:
        cum = np.concatenate(([0.0], np.cumsum(ws)))
        total = (cum[i_hi] - cum[i_lo]).reshape(3, n_h).sum(axis=0) + everywhere
    total = np.asarray(total, dtype=out_dtype)
    _settle_edges(total, b, ws, th, lo, hi, camera)
    return total


@jit()
def _wedge_counts(dx: NDArray[np.float64], dy: NDArray[np.float64], th: NDArray[np.float64],
                  half: float) -> NDArray[np.int64]:
    """The counting case of :func:`wedge_sums`, compiled: per heading and cell, the interval
    tests of the binary search (a count per shifted interval holding the bearing), and for a
    bearing within :data:`_EDGE` of one of the six edges the correction of
    :func:`_settle_edges` (the camera's wrap test replaces whether any interval holds it),
    so the counts equal the NumPy path's exactly."""
    n_h = th.size
    out = np.zeros(n_h, dtype=np.int64)
    n = dx.size
    bearing = np.empty(n, dtype=np.float64)
    m = 0
    everywhere = 0
    for i in range(n):
        if dx[i] * dx[i] + dy[i] * dy[i] < 1e-18:
            everywhere += 1
        else:
            bearing[m] = math.atan2(dy[i], dx[i])
            m += 1
    lo = np.empty(3, dtype=np.float64)
    hi = np.empty(3, dtype=np.float64)
    for j in range(n_h):
        t = th[j]
        h = (t + math.pi) % _TWO_PI - math.pi if abs(t) > math.pi else t
        lo[0], lo[1], lo[2] = h - half, h - half - _TWO_PI, h - half + _TWO_PI
        hi[0], hi[1], hi[2] = h + half, h + half - _TWO_PI, h + half + _TWO_PI
        total = everywhere
        for i in range(m):
            b = bearing[i]
            inside = 0
            near = False
            for s in range(3):
                if lo[s] <= b and b <= hi[s]:
                    inside += 1
                if ((lo[s] - _EDGE <= b and b <= lo[s] + _EDGE)
                        or (hi[s] - _EDGE <= b and b <= hi[s] + _EDGE)):
                    near = True
            total += inside
            if near:
                a = b - t
                a = (a + math.pi) % _TWO_PI - math.pi
                by_camera = abs(a) <= half
                if by_camera != (inside > 0):
                    total += 1 if by_camera else -1
        out[j] = total
    return out


def _settle_edges(total: NDArray[Any], b: NDArray[np.float64], ws: NDArray[Any],
                  th: NDArray[np.float64], lo: NDArray[np.float64], hi: NDArray[np.float64],
                  camera: Camera) -> None:
    """Correct ``total`` in place where a bearing within :data:`_EDGE` of a wedge edge was
    counted differently by the interval search than by the camera's wrap test."""
    n_h = th.size
    edges = np.concatenate((lo, hi))
    first = np.searchsorted(b, edges - _EDGE, side="left")
    last = np.searchsorted(b, edges + _EDGE, side="right")
    near = np.flatnonzero(last > first)
    if near.size == 0:
        return
    lo3, hi3 = lo.reshape(3, n_h), hi.reshape(3, n_h)
    for j in np.unique(near % n_h):
        k = np.concatenate([np.arange(first[e], last[e]) for e in near if e % n_h == j])
        k = np.unique(k)
        bk = b[k]
        by_search = np.zeros(k.size, dtype=bool)
        for s in range(3):
            by_search |= (lo3[s, j] <= bk) & (bk <= hi3[s, j])
        by_camera = camera.bearing_in_fov(bk, th[j])
        for i in np.flatnonzero(by_search != by_camera):
            total[j] += ws[k[i]] if by_camera[i] else -ws[k[i]]


def heading_gains(m: NDArray[np.int8], x: float, y: float,
                  headings: Sequence[float] | NDArray[np.float64],
                  camera: Camera, resolution: float, *,
                  blocking: NDArray[np.bool_] | None = None,
                  unknown: NDArray[np.bool_] | None = None,
                  weight: NDArray[np.floating[Any]] | None = None) -> NDArray[Any]:
    """:func:`view_gain` at ``(x, y)`` for several headings from one visibility computation.

    Parameters
    ----------
    m : ndarray of int8
        The robot's map.
    x, y : float
        Camera position [units].
    headings : sequence of float
        Headings [rad].
    camera : Camera
        The camera (its ``fov`` [rad] and ``range`` [units]).
    resolution : float
        Cell size [units/cell].
    blocking, unknown : ndarray of bool, optional
        ``m == OCCUPIED`` and ``m == UNKNOWN`` precomputed.
    weight : ndarray of float, shape of ``m``, optional
        Per-cell weight; ``None`` counts cells.

    Returns
    -------
    ndarray, one entry per heading
        int64 numbers of visible unknown cells when ``weight`` is None (each equal to
        ``view_gain(m, Pose(x, y, heading), camera, resolution)``), else float64 sums of
        ``weight[row, col]`` over those cells.

    Notes
    -----
    The visible unknown cells of a 360-degree camera of the same range, split into wedges by
    :func:`wedge_sums` (the camera's wedge rule): occlusion does not depend on the heading,
    so the cells a camera of field of view ``fov`` sees at heading ``theta`` are the cells a
    360-degree camera sees that pass the camera's own wedge test.
    """
    full = Camera(fov=_TWO_PI, range=camera.range)
    rows, cols = visible_unknown(m, Pose(x, y, 0.0), full, resolution, blocking=blocking,
                                 unknown=unknown)
    dx = (cols + 0.5) * resolution - x
    dy = (rows + 0.5) * resolution - y
    return wedge_sums(dx, dy, headings, camera,
                      None if weight is None else weight[rows, cols])
