"""The loop's standing rule on a grid: where a robot of a given clearance may stand, one rule for
the motion model's effective radius, the planners' traversable mask on the robot's map and the
scene generator's connectivity on the ground truth.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

__all__ = ["clearance_radius", "clearance_disk", "standable_cells"]

_TOL = 1e-6

def clearance_radius(clearance: float, resolution: float) -> float:
    """The effective clearance radius [units]: ``max(clearance, resolution / sqrt(2))``.

    Notes
    -----
    A segment crossing a cell's interior passes within half a diagonal of its centre, hence the
    lower bound ``resolution / sqrt(2)``.
    """
    return max(clearance, resolution / math.sqrt(2.0) + 1e-9)


def clearance_disk(clearance: float, resolution: float) -> NDArray[np.bool_]:
    """The clearance disk as a centred structuring element of shape ``(2k+1, 2k+1)``.

    Element ``[k + dr, k + dc]`` is True iff the cell at offset ``(dr, dc)`` has its centre
    within :func:`clearance_radius` of the centre cell's centre (tolerance 1e-6 towards
    inclusion).
    """
    rad = clearance_radius(clearance, resolution) / resolution
    k = int(math.ceil(rad)) + 1
    d = np.arange(-k, k + 1)
    dr, dc = np.meshgrid(d, d, indexing="ij")
    near = dr * dr + dc * dc <= rad * rad * (1.0 + _TOL) + _TOL
    used = int(max(np.abs(dr[near]).max(), np.abs(dc[near]).max()))
    return np.asarray(near[k - used:k + used + 1, k - used:k + used + 1], dtype=bool)


def standable_cells(occupied: NDArray[np.bool_], resolution: float, clearance: float, *,
                    width: float | None = None, height: float | None = None
                    ) -> NDArray[np.bool_]:
    """Cells where the robot may stand; unknown cells count as occupied.

    Parameters
    ----------
    occupied : ndarray of bool, shape (n_rows, n_cols)
        Cells that are not free (the ground truth's occupancy, or a map's not-known-free).
    resolution : float
        Cell size [units/cell].
    clearance : float
        Robot clearance radius [units].
    width, height : float, optional
        Area size [units] for the border rule (default: the grid's extent).

    Notes
    -----
    In cell units with the grid conventions of :mod:`hqcnbv.world.grid`: a cell is standable when
    its whole :func:`clearance_disk` is free and inside the grid, and its centre is at least
    ``clearance`` from the area's border.
    """
    free = ~np.asarray(occupied, dtype=bool)
    ok = np.asarray(ndimage.binary_erosion(free, structure=clearance_disk(clearance, resolution),
                                           border_value=0), dtype=bool)
    n_rows, n_cols = free.shape
    x = (np.arange(n_cols) + 0.5) * resolution
    y = (np.arange(n_rows) + 0.5) * resolution
    width = n_cols * resolution if width is None else width
    height = n_rows * resolution if height is None else height
    ok &= ((clearance <= y) & (y <= height - clearance))[:, None]
    ok &= ((clearance <= x) & (x <= width - clearance))[None, :]
    return ok
