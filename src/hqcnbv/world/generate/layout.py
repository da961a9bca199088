"""What every scene kind draws on: the grid it draws in (whole cells, so that rectangles lie on
grid lines and rasterise exactly; only the clutter polygons are free-form), the draft it
returns, and grid-aligned rectangles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.world.generate.reach import passage_cells
from hqcnbv.world.geometry import Obstacle, Rect

__all__ = ["Grid", "Draft", "cell_rect", "mask_rects", "coordinate"]

_DIGITS = 10  # coordinates are rounded to this many decimals (clean YAML, exact grid lines)


def coordinate(value: float) -> float:
    """A coordinate [units] rounded to 10 decimals (``3 * 0.1`` becomes ``0.3``)."""
    return round(float(value), _DIGITS) + 0.0


@dataclass(frozen=True)
class Grid:
    """The grid a kind draws in.

    Attributes
    ----------
    n_rows, n_cols : int
        Grid size [cells].
    resolution : float
        [units/cell].
    clearance : float
        Robot clearance radius [units].
    """

    n_rows: int
    n_cols: int
    resolution: float
    clearance: float

    @property
    def passage(self) -> int:
        """Narrowest passage the robot can stand in [cells] (:func:`passage_cells`)."""
        return passage_cells(self.clearance, self.resolution)

    def cells(self, units: float) -> int:
        """``units`` [units] as a whole number of cells (rounded, at least 1)."""
        return max(1, int(round(units / self.resolution)))

    def door(self) -> int:
        """Narrowest door [cells]: the robot's passage, and at least 0.75 units."""
        return max(self.passage, int(math.ceil(0.75 / self.resolution - 1e-9)))

    def centre(self, row: int, col: int) -> tuple[float, float]:
        """World coordinates of a cell's centre [units]."""
        return (coordinate((col + 0.5) * self.resolution),
                coordinate((row + 0.5) * self.resolution))


@dataclass
class Draft:
    """One draw of a kind, before repair.

    Attributes
    ----------
    obstacles : list of Rect or Polygon
        In drawing order (a repair that removes obstacles removes the latest first).
    start : (int, int)
        The start cell ``(row, col)``.
    theta : float
        Start heading [rad].
    features : dict
        What makes the kind what it is (rooms and doors, the maze graph, shape counts),
        JSON-ready; see each kind's ``draw``.
    removable : set of int
        Indices of obstacles a repair may remove (walls of rooms and mazes are not).
    """

    obstacles: list[Obstacle]
    start: tuple[int, int]
    theta: float
    features: dict[str, Any] = field(default_factory=dict)
    removable: set[int] = field(default_factory=set)


def cell_rect(row0: int, col0: int, row1: int, col1: int, resolution: float) -> Rect:
    """The rectangle covering cells ``[row0, row1) x [col0, col1)``."""
    return Rect(coordinate(col0 * resolution), coordinate(row0 * resolution),
                coordinate(col1 * resolution), coordinate(row1 * resolution))


def _row_runs(mask: NDArray[np.bool_]) -> list[tuple[int, int, int, int]]:
    """``(row0, col0, row1, col1)`` boxes: each row's runs merged with identical runs above."""
    open_runs: dict[tuple[int, int], int] = {}  # (col0, col1) -> first row
    out: list[tuple[int, int, int, int]] = []
    for row in range(mask.shape[0] + 1):
        runs: set[tuple[int, int]] = set()
        if row < mask.shape[0]:
            padded = np.concatenate([[False], mask[row], [False]])
            edges = np.flatnonzero(padded[1:] != padded[:-1])
            runs = {(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)}
        for run in sorted(set(open_runs) - runs):
            out.append((open_runs.pop(run), run[0], row, run[1]))
        for run in sorted(runs - set(open_runs)):
            open_runs[run] = row
    return out


def mask_rects(mask: NDArray[np.bool_], resolution: float) -> list[Rect]:
    """Grid-aligned rectangles whose union is exactly the True cells of ``mask``.

    Runs of True cells along rows are merged with the identical runs of the next rows, or
    runs along columns with those of the next columns, whichever gives fewer rectangles
    (rows on a tie), so a wall of any length is one rectangle. Sorted by lower-left corner.
    """
    mask = np.asarray(mask, dtype=bool)
    by_rows = _row_runs(mask)
    by_cols = [(r0, c0, r1, c1) for c0, r0, c1, r1 in _row_runs(mask.T)]
    boxes = sorted(by_cols if len(by_cols) < len(by_rows) else by_rows)
    return [cell_rect(r0, c0, r1, c1, resolution) for r0, c0, r1, c1 in boxes]
