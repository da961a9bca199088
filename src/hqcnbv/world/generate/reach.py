"""Where a robot of a given clearance can stand and go on a ground-truth grid (in cell units with
the grid conventions of :mod:`hqcnbv.world.grid`; the standing rule itself is
:mod:`hqcnbv.world.standing`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hqcnbv.world.standing import clearance_disk, clearance_radius, standable_cells

__all__ = [
    "clearance_radius",
    "clearance_disk",
    "passage_cells",
    "standable_cells",
    "reachable_cells",
    "touched_cells",
    "ReachDefects",
    "reach_defects",
]

_FOUR = ndimage.generate_binary_structure(2, 1)
_EIGHT = ndimage.generate_binary_structure(2, 2)






def passage_cells(clearance: float, resolution: float) -> int:
    """The narrowest straight passage [cells] with a standable cell in it, between walls or
    along the area's border.

    ``2k + 1`` for a disk of half-width ``k`` cells, or more along the border, where a
    standable centre lies at least ``clearance`` from it: ``2m + 1`` with ``m`` the fewest
    cells whose centre is that far, ``ceil(clearance / resolution - 1/2)``.
    """
    disk = int(clearance_disk(clearance, resolution).shape[0])
    border = 2 * max(0, math.ceil(clearance / resolution - 0.5 - 1e-9)) + 1
    return max(disk, border)




def reachable_cells(standable: NDArray[np.bool_],
                    start: tuple[int, int] | NDArray[np.bool_]) -> NDArray[np.bool_]:
    """The standable cells 4-connected to ``start`` through standable cells.

    Parameters
    ----------
    standable : ndarray of bool
        From :func:`standable_cells`.
    start : (row, col) or ndarray of bool
        The start cell, or a mask of seed cells; seeds that are not standable seed nothing.

    Notes
    -----
    An axis step between the centres of two standable cells sweeps exactly the union of their two
    disks, so every such step is a valid move of the loop's motion model; 4-connection is
    therefore a sufficient rule (diagonal and off-centre moves may join a little more).
    """
    seeds = np.zeros_like(standable, dtype=bool)
    if isinstance(start, tuple):
        seeds[start] = True
    else:
        seeds |= np.asarray(start, dtype=bool)
    seeds &= standable
    if not seeds.any():
        return seeds
    labels, _ = ndimage.label(standable, structure=_FOUR)
    keep = np.unique(labels[seeds])
    return np.asarray(np.isin(labels, keep[keep > 0]), dtype=bool)


def touched_cells(reachable: NDArray[np.bool_], resolution: float,
                  clearance: float) -> NDArray[np.bool_]:
    """Cells under the robot's disk at a reachable cell, and their 8-neighbours.

    Notes
    -----
    The 8-neighbours count so that the corner cell of a room, next to the cells under the robot
    pressed into that corner, is touched.
    """
    body = ndimage.binary_dilation(reachable, structure=clearance_disk(clearance, resolution))
    return np.asarray(ndimage.binary_dilation(body, structure=_EIGHT), dtype=bool)


@dataclass(frozen=True)
class ReachDefects:
    """What keeps a grid from being connected for the robot.

    Attributes
    ----------
    reachable : ndarray of bool
        The reachable cells (:func:`reachable_cells`).
    stranded : ndarray of bool
        Standable cells that are not reachable.
    untouched : ndarray of bool
        Free cells that are not touched (:func:`touched_cells`).
    """

    reachable: NDArray[np.bool_]
    stranded: NDArray[np.bool_]
    untouched: NDArray[np.bool_]

    @property
    def connected(self) -> bool:
        """No stranded standable cell and no untouched free cell."""
        return not (self.stranded.any() or self.untouched.any())


def reach_defects(occupied: NDArray[np.bool_], start: tuple[int, int], resolution: float,
                  clearance: float) -> ReachDefects:
    """The reachable cells, the stranded standable cells and the untouched free cells.

    Parameters
    ----------
    occupied : ndarray of bool
        Ground-truth occupancy.
    start : (row, col)
        The start cell.
    resolution, clearance : float
        [units/cell], [units].

    Notes
    -----
    A generated scene is *connected* when every standable cell is reachable
    (:func:`reachable_cells`) and every free cell is touched (:func:`touched_cells`).
    """
    occupied = np.asarray(occupied, dtype=bool)
    standable = standable_cells(occupied, resolution, clearance)
    reach = reachable_cells(standable, start)
    untouched = ~occupied & ~touched_cells(reach, resolution, clearance)
    return ReachDefects(reach, standable & ~reach, untouched)
