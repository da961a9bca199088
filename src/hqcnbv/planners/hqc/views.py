"""View gains of the ``hqc`` features: the best camera heading at a position, from the map alone
(:func:`best_view`, :func:`best_gain_heading`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.gain import heading_gains, wedge_sums
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.grid import FREE
from hqcnbv.world.pose import Pose

__all__ = ["best_view", "best_gain_heading", "unknown_weights"]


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


def best_view(m: NDArray[np.int8], at: Pose, camera: Camera, resolution: float,
              headings: tuple[float, ...], weights: NDArray[np.float64], *,
              blocking: NDArray[np.bool_], unknown: NDArray[np.bool_],
              seen: tuple[NDArray[np.intp], NDArray[np.intp]] | None = None,
              ) -> tuple[float, float]:
    """The largest weighted view gain over ``headings`` at ``at`` and its heading [rad].

    A heading's gain is the summed weight of the unknown cells its camera wedge would see,
    known-occupied cells blocking the rays and unknown cells not (the optimistic model of
    :mod:`hqcnbv.planners.gain`, tracing the visible unknown cells once with a 360-degree
    camera and summing them per heading, :func:`~hqcnbv.planners.gain.heading_gains`).

    Parameters
    ----------
    m : ndarray of int8
        The robot's map.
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
    blocking, unknown : ndarray of bool
        ``m == OCCUPIED`` and ``m == UNKNOWN``.
    seen : (rows, cols), optional
        The unknown cells visible from ``at`` with a 360-degree camera of ``camera.range``,
        when already traced.
    """
    if seen is None:
        g = heading_gains(m, at.x, at.y, headings, camera, resolution, blocking=blocking,
                          unknown=unknown, weight=weights)
    else:
        vr, vc = seen
        g = wedge_sums((vc + 0.5) * resolution - at.x, (vr + 0.5) * resolution - at.y,
                       headings, camera, weights[vr, vc])
    best = int(np.argmax(g))
    return float(g[best]), float(headings[best])


def best_gain_heading(m: NDArray[np.int8], pose: Pose, camera: Camera, resolution: float,
                      headings: tuple[float, ...]) -> float:
    """The table heading whose camera view from ``pose`` sees the most unknown cells (ties go
    to the first)."""
    g = heading_gains(m, pose.x, pose.y, headings, camera, resolution)
    return float(headings[int(np.argmax(g))])
