"""Grid conventions shared by every module: arrays are indexed ``[row, col]``, ``row`` growing
with ``y`` and ``col`` with ``x`` (row 0 is the bottom, world origin at the lower left); cell
``(row, col)`` covers ``[col*res, (col+1)*res) x [row*res, (row+1)*res)``, centre
``((col+0.5)*res, (row+0.5)*res)``; the robot's map ``M`` is ``int8`` in ROS ``OccupancyGrid``
values, :data:`UNKNOWN` (-1), :data:`FREE` (0) and :data:`OCCUPIED` (100).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "UNKNOWN",
    "FREE",
    "OCCUPIED",
    "new_map",
    "cell_of",
    "cell_centres",
    "known_fraction",
    "coverage",
]

UNKNOWN: int = -1
FREE: int = 0
OCCUPIED: int = 100


def new_map(shape: tuple[int, int]) -> NDArray[np.int8]:
    """A map of the given ``(n_rows, n_cols)`` shape with every cell unknown."""
    return np.full(shape, UNKNOWN, dtype=np.int8)


def cell_of(x: float, y: float, resolution: float) -> tuple[int, int]:
    """The ``(row, col)`` of the cell containing the point ``(x, y)`` [units].

    Examples
    --------
    >>> cell_of(0.3, 1.0, 0.25)
    (4, 1)
    """
    return int(np.floor(y / resolution)), int(np.floor(x / resolution))


def cell_centres(shape: tuple[int, int], resolution: float) -> tuple[NDArray[np.float64], ...]:
    """World coordinates ``(x, y)`` [units] of every cell centre, each of ``shape``."""
    n_rows, n_cols = shape
    x = (np.arange(n_cols) + 0.5) * resolution
    y = (np.arange(n_rows) + 0.5) * resolution
    xx, yy = np.meshgrid(x, y)
    return xx, yy


def known_fraction(m: NDArray[np.int8]) -> float:
    """Coverage estimated from the map alone: known cells over all cells of the area.

    This is what a planner may use (it never sees the ground truth).
    """
    return float(np.count_nonzero(m != UNKNOWN)) / float(m.size)


def coverage(observed: NDArray[np.bool_], occupied: NDArray[np.bool_]) -> float:
    """Coverage: observed free cells over all free cells of the ground truth.

    Parameters
    ----------
    observed : ndarray of bool
        Cells the camera has observed.
    occupied : ndarray of bool
        Ground-truth occupancy.
    """
    free = ~occupied
    n_free = int(np.count_nonzero(free))
    if n_free == 0:
        return 1.0
    return float(np.count_nonzero(observed & free)) / float(n_free)
