"""Information gain of a viewpoint from the robot's map alone.

The gain of a pose is the number of *unknown* cells its camera would see, with known
occupied cells occluding and unknown cells not occluding (the optimistic model of
nbvplanner). It reuses the sensor's exact ray casting.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from hqcnbv.sensor.camera import Camera, visible_cells
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["view_gain", "view_gains", "visible_unknown"]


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
