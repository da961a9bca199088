"""Classical map reasoning of the ``hqc`` features: frontiers, standable cells and the
geodesic distance to the nearest frontier."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hqcnbv.world.grid import FREE, UNKNOWN

__all__ = ["has_frontier", "standable", "geodesic_to_frontier", "cell_of"]


def has_frontier(m: NDArray[np.int8]) -> bool:
    """Whether any unknown cell is 8-adjacent to a known-free cell.

    Without such a frontier no ray from known-free space can reach an unknown cell, so no view
    the robot can take observes anything new.
    """
    return bool(np.any(_dilate8(m == FREE) & (m == UNKNOWN)))


def standable(m: NDArray[np.int8], radius: float, resolution: float) -> NDArray[np.bool_]:
    """Cells where the robot can stand: every cell whose centre is within ``radius`` [units] of
    the cell's centre is known free (the motion model's clearance rule at one point)."""
    free = m == FREE
    k = int(math.floor(radius / resolution + 1e-9))
    out = free.copy()
    n_rows, n_cols = m.shape
    for dr in range(-k, k + 1):
        for dc in range(-k, k + 1):
            if (dr * dr + dc * dc) * resolution * resolution > radius * radius + 1e-9:
                continue
            if dr == 0 and dc == 0:
                continue
            shifted = np.zeros_like(free)  # outside the grid counts as not free
            r0, r1 = max(0, -dr), min(n_rows, n_rows - dr)
            c0, c1 = max(0, -dc), min(n_cols, n_cols - dc)
            shifted[r0:r1, c0:c1] = free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
            out &= shifted
    return out


def _dilate8(mask: NDArray[np.bool_]) -> NDArray[np.bool_]:
    grown = mask.copy()
    grown[1:, :] |= mask[:-1, :]
    grown[:-1, :] |= mask[1:, :]
    out = grown.copy()
    out[:, 1:] |= grown[:, :-1]
    out[:, :-1] |= grown[:, 1:]
    return out


def geodesic_to_frontier(m: NDArray[np.int8], stand: NDArray[np.bool_], *,
                         reach: int = 2) -> NDArray[np.float64]:
    """Geodesic distance [cells] over standable cells (8-connected, unit steps) to the nearest
    standable cell within ``reach`` cells (8-neighbourhood) of an unknown cell; ``inf`` where
    unreachable. ``reach`` must exceed the clearance in cells, since a cell whose neighbour is
    unknown is never standable."""
    near = m == UNKNOWN
    for _ in range(max(int(reach), 1)):
        near = _dilate8(near)
    dist = np.full(m.shape, np.inf)
    front = stand & near
    dist[front] = 0.0
    level = 0
    while front.any():
        level += 1
        front = _dilate8(front) & stand & np.isinf(dist)
        dist[front] = float(level)
    return dist


def cell_of(x: float, y: float, res: float, shape: tuple[int, ...]) -> tuple[int, int]:
    """The ``(row, col)`` of the cell holding ``(x, y)`` [units], clamped into the grid."""
    r = min(max(int(math.floor(y / res)), 0), shape[0] - 1)
    c = min(max(int(math.floor(x / res)), 0), shape[1] - 1)
    return r, c
