"""Map geometry of the robot's map, one set of rules for every planner (in cell units with the
grid conventions of :mod:`hqcnbv.world.grid`): where the robot can stand, where a frontier is,
which cell holds a point and how far a cell is through standable space.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import MotionModel
from hqcnbv.world.grid import FREE, UNKNOWN, cell_of
from hqcnbv.world.standing import clearance_disk, standable_cells

__all__ = [
    "clearance_footprint",
    "diagonal_footprint",
    "traversable_mask",
    "frontier_mask",
    "has_frontier",
    "cell_index",
    "dilate8",
    "geodesic_cells",
    "all_shifted",
    "diagonal_step_extras",
]

_TOL = 1e-6


def _centred(dr: NDArray[np.intp], dc: NDArray[np.intp]) -> NDArray[np.bool_]:
    """Offsets ``(dr, dc)`` as a centred boolean structuring element."""
    k = int(max(np.abs(dr).max(), np.abs(dc).max()))
    s = np.zeros((2 * k + 1, 2 * k + 1), dtype=bool)
    s[dr + k, dc + k] = True
    return s


def clearance_footprint(motion: MotionModel) -> NDArray[np.bool_]:
    """The clearance disk as a centred structuring element.

    Parameters
    ----------
    motion : MotionModel
        Gives the radius [units] and resolution [units/cell].

    Returns
    -------
    ndarray of bool, shape (2k+1, 2k+1)
        Element ``[k + dr, k + dc]`` is True iff the cell at offset ``(dr, dc)`` has its
        centre within ``motion.radius`` of the centre cell's centre (relative tolerance
        1e-6 towards inclusion).

    Notes
    -----
    The tolerance leans towards *including* a cell, so no rule built on the disk is more
    permissive than the loop.
    """
    return clearance_disk(motion.clearance, motion.resolution)


def diagonal_footprint(motion: MotionModel, direction: int = 1) -> NDArray[np.bool_]:
    """Cells near a diagonal step, as a structuring element centred on the step's start.

    Parameters
    ----------
    motion : MotionModel
        Gives the radius [units] and resolution [units/cell].
    direction : int
        ``+1``: the step from a cell centre to the centre of ``(row + 1, col + 1)``;
        ``-1``: to ``(row + 1, col - 1)``.

    Returns
    -------
    ndarray of bool
        True at offsets of cells whose centre is within ``motion.radius`` of the segment
        (tolerance as in :func:`clearance_footprint`).
    """
    rad = motion.radius / motion.resolution
    k = int(math.ceil(rad)) + 2
    d = np.arange(-k, k + 1)
    dr, dc = np.meshgrid(d, d, indexing="ij")
    bx, by = float(direction), 1.0
    t = np.clip((dc * bx + dr * by) / 2.0, 0.0, 1.0)
    ex, ey = dc - t * bx, dr - t * by
    near = ex * ex + ey * ey <= rad * rad * (1.0 + _TOL) + _TOL
    return _centred(dr[near], dc[near])


def traversable_mask(m: NDArray[np.int8], motion: MotionModel) -> NDArray[np.bool_]:
    """Cells where the robot may stand (the loop's standing rule at cell centres).

    Parameters
    ----------
    m : ndarray of int8, shape (n_rows, n_cols)
        The robot's map.
    motion : MotionModel
        Gives the clearance radius [units] and the area [units].

    Returns
    -------
    ndarray of bool, shape (n_rows, n_cols)

    Notes
    -----
    A cell is traversable iff every cell of its :func:`clearance_footprint` is known free
    and inside the grid, and its centre is at least ``motion.clearance`` from the area's
    border (``MotionModel.in_area``). This is the loop's own standing rule at cell centres.
    """
    return standable_cells(m != FREE, motion.resolution, motion.clearance, width=motion.width,
                           height=motion.height)


def frontier_mask(m: NDArray[np.int8]) -> NDArray[np.bool_]:
    """Frontier cells of map ``m``: known free cells with an unknown 4-neighbour.

    Parameters
    ----------
    m : ndarray of int8, shape (n_rows, n_cols)
        The robot's map (-1 unknown, 0 free, 100 occupied).

    Returns
    -------
    ndarray of bool, shape (n_rows, n_cols)

    Notes
    -----
    Yamauchi's (1997) frontier cells. Cells outside the grid are not unknown (the area's
    border is a wall).

    Examples
    --------
    >>> import numpy as np
    >>> m = np.full((3, 4), -1, dtype=np.int8)
    >>> m[:, :2] = 0
    >>> frontier_mask(m)[:, 1].tolist(), has_frontier(m)
    ([True, True, True], True)
    """
    unknown = m == UNKNOWN
    near = np.zeros_like(unknown)
    near[1:, :] |= unknown[:-1, :]
    near[:-1, :] |= unknown[1:, :]
    near[:, 1:] |= unknown[:, :-1]
    near[:, :-1] |= unknown[:, 1:]
    return (m == FREE) & near


def has_frontier(m: NDArray[np.int8]) -> bool:
    """Whether map ``m`` has any frontier cell (:func:`frontier_mask`).

    Parameters
    ----------
    m : ndarray of int8
        The robot's map.

    Returns
    -------
    bool
    """
    return bool(frontier_mask(m).any())


def cell_index(x: float, y: float, resolution: float,
               shape: tuple[int, ...]) -> tuple[int, int]:
    """``(row, col)`` of the cell holding the point ``(x, y)`` [units], clamped into the grid.

    Parameters
    ----------
    x, y : float
        The point [units].
    resolution : float
        Cell size [units/cell].
    shape : tuple of int
        ``(n_rows, n_cols)`` of the grid (further entries are ignored).

    Returns
    -------
    tuple of int

    Notes
    -----
    Inside the grid this is :func:`hqcnbv.world.grid.cell_of` (cell boxes are half-open, so
    a point on the top or right border of the area lies in no cell and is clamped into the
    last row or column).

    Examples
    --------
    >>> cell_index(9.0, -1.0, 0.25, (3, 4))
    (0, 3)
    """
    r, c = cell_of(x, y, resolution)
    return min(max(r, 0), int(shape[0]) - 1), min(max(c, 0), int(shape[1]) - 1)


def dilate8(mask: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """``mask`` grown by one cell in the 8-neighbourhood (cells outside the grid are False).

    Parameters
    ----------
    mask : ndarray of bool, shape (n_rows, n_cols)

    Returns
    -------
    ndarray of bool, shape (n_rows, n_cols)
    """
    grown = mask.copy()
    grown[1:, :] |= mask[:-1, :]
    grown[:-1, :] |= mask[1:, :]
    out = grown.copy()
    out[:, 1:] |= grown[:, :-1]
    out[:, :-1] |= grown[:, 1:]
    return out


def geodesic_cells(trav: NDArray[np.bool_], seeds: NDArray[np.bool_]) -> NDArray[np.float64]:
    """Breadth-first distances [cells] from the seed cells through a traversable mask.

    Parameters
    ----------
    trav : ndarray of bool, shape (n_rows, n_cols)
        Cells a path may pass through.
    seeds : ndarray of bool, shape (n_rows, n_cols)
        Start cells; those not in ``trav`` are ignored.

    Returns
    -------
    ndarray of float, shape (n_rows, n_cols)
        Fewest 8-connected steps (axis and diagonal steps each count one) from a
        traversable seed to each cell, along traversable cells; 0 at the traversable seeds,
        ``inf`` where no such path exists (in particular outside ``trav``).

    Notes
    -----
    Breadth-first, 8-connected: every step (axis or diagonal) counts one cell.
    """
    dist = np.full(trav.shape, np.inf)
    front = seeds & trav
    dist[front] = 0.0
    level = 0
    while front.any():
        level += 1
        front = dilate8(front) & trav & np.isinf(dist)
        dist[front] = float(level)
    return dist


def _offsets_of(structure: NDArray[np.bool_]) -> set[tuple[int, int]]:
    k = structure.shape[0] // 2
    rr, cc = np.nonzero(structure)
    return {(int(r) - k, int(c) - k) for r, c in zip(rr, cc, strict=True)}


def all_shifted(free: NDArray[np.bool_], offsets: list[tuple[int, int]], n_r: int, n_c: int,
                r0: int, c0: int) -> NDArray[np.bool_]:
    """``out[i, j]`` = all ``free[r0 + i + dr, c0 + j + dc]`` (False outside the grid)."""
    n_rows, n_cols = free.shape
    out = np.ones((n_r, n_c), dtype=bool)
    for dr, dc in offsets:
        src = np.zeros((n_r, n_c), dtype=bool)
        i0, i1 = max(0, -(r0 + dr)), min(n_r, n_rows - (r0 + dr))
        j0, j1 = max(0, -(c0 + dc)), min(n_c, n_cols - (c0 + dc))
        if i1 > i0 and j1 > j0:
            src[i0:i1, j0:j1] = free[r0 + dr + i0:r0 + dr + i1, c0 + dc + j0:c0 + dc + j1]
        out &= src
    return out


@lru_cache(maxsize=32)
def diagonal_step_extras(rad_cells: float) -> tuple[tuple[tuple[int, int], ...], ...]:
    """Offsets [cells] near a diagonal step but in neither end disk, for directions +1 and -1
    (``rad_cells``: the clearance radius [cells])."""
    motion = MotionModel(1.0, 1.0, 1.0, clearance=rad_cells)
    disk = _offsets_of(clearance_footprint(motion))
    out = []
    for direction in (1, -1):
        step = _offsets_of(diagonal_footprint(motion, direction))
        out.append(tuple(sorted(step - disk - {(dr + 1, dc + direction) for dr, dc in disk})))
    return tuple(out)
