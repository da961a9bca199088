"""View gains of the ``hqc`` features: the best camera heading at a position, from the map alone.

A position's gain for a heading is the summed weight of the unknown cells its camera wedge
would see, known-occupied cells blocking the rays and unknown cells not blocking (the
optimistic model of :mod:`hqcnbv.planners.gain`). The visible unknown cells are traced once
with a 360-degree camera and then summed per heading (:func:`fov_gains`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.sensor.camera import Camera, visible_cells
from hqcnbv.world.grid import FREE
from hqcnbv.world.pose import Pose

__all__ = ["fov_gains", "best_view", "best_gain_heading", "unknown_weights"]


def fov_gains(dx: NDArray[np.floating[Any]], dy: NDArray[np.floating[Any]],
              headings: tuple[float, ...], camera: Camera,
              weight: NDArray[np.float64]) -> NDArray[np.float64]:
    """Summed ``weight`` of the given unknown cells (offsets [units]) inside the camera wedge
    of each heading (the cells are already known to be visible and within range).

    A cell is inside the wedge of heading ``h`` when its bearing is within ``fov / 2 + 1e-12``
    [rad] of ``h`` (modulo ``2 pi``); a cell at zero distance is inside every wedge. The
    bearings are sorted once and each wedge summed from a cumulative sum of the weights by
    binary search, on the unwrapped interval and its two ``2 pi`` shifts (O((N + H) log N)
    instead of an H x N membership matrix).
    """
    n_h = len(headings)
    if dx.size == 0:
        return np.zeros(n_h, dtype=np.float64)
    weight = np.asarray(weight, dtype=np.float64)
    half = camera.fov / 2.0 + 1e-12
    if half >= math.pi:  # the wedge is the whole circle
        return np.full(n_h, float(weight.sum()), dtype=np.float64)
    at_pose = np.hypot(dx, dy) < 1e-12
    everywhere = 0.0
    if at_pose.any():
        everywhere = float(weight[at_pose].sum())
        dx, dy, weight = dx[~at_pose], dy[~at_pose], weight[~at_pose]
    bearing = np.arctan2(dy, dx)
    order = np.argsort(bearing, kind="stable")
    b = bearing[order]
    cum = np.concatenate(([0.0], np.cumsum(weight[order])))
    h = np.asarray(headings, dtype=np.float64)
    two_pi = 2.0 * math.pi
    h = np.where(np.abs(h) > math.pi, (h + math.pi) % two_pi - math.pi, h)
    lo = np.concatenate((h - half, h - half - two_pi, h - half + two_pi))
    hi = np.concatenate((h + half, h + half - two_pi, h + half + two_pi))
    total = cum[np.searchsorted(b, hi, side="right")] - cum[np.searchsorted(b, lo, side="left")]
    return np.asarray(total.reshape(3, n_h).sum(axis=0) + everywhere, dtype=np.float64)


def unknown_weights(m: NDArray[np.int8], resolution: float,
                    decay: float | None) -> NDArray[np.float64]:
    """Per-cell weight of an unknown cell's gain: ``exp(-max(depth - res, 0) / decay)``,
    ``depth`` [units] being the distance to the nearest known-free cell; all ones when
    ``decay`` is ``None``."""
    if decay is None:
        return np.ones(m.shape)
    from scipy.ndimage import distance_transform_edt

    depth = np.asarray(distance_transform_edt(m != FREE), dtype=np.float64) * resolution
    return np.asarray(np.exp(-np.maximum(depth - resolution, 0.0) / decay), dtype=np.float64)


def best_view(blocking: NDArray[np.bool_], unknown: NDArray[np.bool_], at: Pose,
              camera: Camera, resolution: float, headings: tuple[float, ...],
              weights: NDArray[np.float64], *,
              seen: tuple[NDArray[np.intp], NDArray[np.intp]] | None = None,
              ) -> tuple[float, float]:
    """The largest weighted view gain over ``headings`` at ``at`` and its heading [rad].

    Parameters
    ----------
    blocking, unknown : ndarray of bool
        Known-occupied and unknown cells of the map.
    at : Pose
        The position [units] (its heading is not used).
    camera : Camera
        The camera whose wedge and range count.
    resolution : float
        Cell size [units/cell].
    headings : tuple of float
        Candidate headings [rad]; ties go to the first.
    weights : ndarray of float
        Per-cell weights (:func:`unknown_weights`).
    seen : (rows, cols), optional
        The unknown cells visible from ``at`` with a 360-degree camera of ``camera.range``,
        when already traced.
    """
    if seen is None:
        seen = visible_cells(blocking, at, Camera(fov=2.0 * math.pi, range=camera.range),
                             resolution, among=unknown)
    vr, vc = seen
    g = fov_gains((vc + 0.5) * resolution - at.x, (vr + 0.5) * resolution - at.y, headings,
                  camera, weights[vr, vc])
    best = int(np.argmax(g))
    return float(g[best]), float(headings[best])


def best_gain_heading(blocking: NDArray[np.bool_], unknown: NDArray[np.bool_], pose: Pose,
                      camera: Camera, resolution: float, headings: tuple[float, ...]) -> float:
    """The table heading whose camera view from ``pose`` sees the most unknown cells (ties go
    to the first)."""
    best, best_gain = pose.theta, -1
    for h in headings:
        rows, _cols = visible_cells(blocking, Pose(pose.x, pose.y, float(h)), camera,
                                    resolution, among=unknown)
        g = int(rows.size)
        if g > best_gain:
            best, best_gain = float(h), g
    return best
