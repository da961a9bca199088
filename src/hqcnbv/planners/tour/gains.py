"""Compiled view gains of many positions at once, every heading of each from one trace: the
wedge test of :func:`hqcnbv.planners.gain.heading_gains`, whose some twenty small NumPy
operations per position cost about as much as the trace, runs here in the same compiled loop.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hqcnbv.foundation.jit import jit
from hqcnbv.sensor.camera import Camera
from hqcnbv.sensor.sightline import clear_mask, disc_cells

__all__ = ["position_gains", "count_in_wedges"]

_TWO_PI = 2.0 * math.pi


@jit()
def count_in_wedges(out: NDArray[np.int64], p: int, dx: float, dy: float,
                    headings: NDArray[np.float64], half: float, whole: bool) -> None:
    """Count one cell at offset ``(dx, dy)`` [units] from position ``p`` in ``out[p, j]`` for
    every heading ``j`` whose wedge holds it: the camera's test (bearing within ``half`` [rad]
    of the heading; the cell under the camera, and every cell of a whole-circle camera, in
    every wedge)."""
    n_h = headings.size
    if whole or dx * dx + dy * dy < 1e-18:
        for j in range(n_h):
            out[p, j] += 1
        return
    bearing = math.atan2(dy, dx)
    for j in range(n_h):
        a = bearing - headings[j]
        a = (a + math.pi) % _TWO_PI - math.pi
        if abs(a) <= half:
            out[p, j] += 1


@jit()
def _gains(blocking: NDArray[np.bool_], among: NDArray[np.bool_], xs: NDArray[np.float64],
           ys: NDArray[np.float64], reach: float, resolution: float,
           headings: NDArray[np.float64], half: float, whole: bool) -> NDArray[np.int64]:
    n_h = headings.size
    out = np.zeros((xs.size, n_h), dtype=np.int64)
    for p in range(xs.size):
        x, y = xs[p], ys[p]
        rows, cols = disc_cells(among, x, y, reach, resolution)
        ok = clear_mask(blocking, x / resolution, y / resolution, rows, cols)
        for i in range(rows.size):
            if not ok[i]:
                continue
            count_in_wedges(out, p, (cols[i] + 0.5) * resolution - x,
                            (rows[i] + 0.5) * resolution - y, headings, half, whole)
    return out


def position_gains(blocking: NDArray[np.bool_], among: NDArray[np.bool_],
                   xs: NDArray[np.float64], ys: NDArray[np.float64],
                   headings: NDArray[np.float64], camera: Camera,
                   resolution: float) -> NDArray[np.int64]:
    """Visible cells of ``among`` per position and heading (Notes).

    Parameters
    ----------
    blocking : ndarray of bool
        Cells that stop rays (the map's known occupied cells).
    among : ndarray of bool
        Cells that count (the map's unknown cells, or a cluster's unknown side).
    xs, ys : ndarray of float, shape (n,)
        Camera positions [units].
    headings : ndarray of float, shape (H,)
        Headings [rad].
    camera : Camera
        Its ``fov`` [rad] and ``range`` [units].
    resolution : float
        Cell size [units/cell].

    Returns
    -------
    ndarray of int64, shape (n, H)
        Equal to ``heading_gains(m, xs[p], ys[p], headings, camera, resolution,
        blocking=blocking, unknown=among)`` for every ``p``.

    Notes
    -----
    The same rule as :func:`~hqcnbv.planners.gain.heading_gains` (tested equal, heading for
    heading): the cells of ``among`` within the camera's range of the position
    (:func:`hqcnbv.sensor.sightline.disc_cells`) with a clear line of sight
    (:func:`hqcnbv.sensor.sightline.clear_mask`), each counted for every heading whose wedge holds
    it by the camera's own test: a cell centre at the camera (squared distance below 1e-18
    [units^2]) is in every wedge, otherwise the cell is in the wedge at ``theta`` iff
    ``|wrap(atan2(dy, dx) - theta)| <= fov / 2 + 1e-12``; with ``fov >= 2 pi - 1e-12`` every
    visible cell is in every wedge.
    """
    whole = bool(camera.fov >= _TWO_PI - 1e-12)
    half = camera.fov / 2.0 + 1e-12
    return np.asarray(_gains(np.ascontiguousarray(blocking, dtype=np.bool_),
                             np.ascontiguousarray(among, dtype=np.bool_),
                             np.ascontiguousarray(xs, dtype=np.float64),
                             np.ascontiguousarray(ys, dtype=np.float64),
                             float(camera.range), float(resolution),
                             np.ascontiguousarray(headings, dtype=np.float64), half, whole),
                      dtype=np.int64)
