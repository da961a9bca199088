"""The eight sectors of the ``hqc`` features: four cardinal and four diagonal, 90 degrees each."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["CARDINALS", "DIAGONALS", "SECTOR_ANGLES", "sector_masks"]

CARDINALS: tuple[str, ...] = ("E", "N", "W", "S")
DIAGONALS: tuple[str, ...] = ("NE", "NW", "SW", "SE")

SECTOR_ANGLES: dict[str, float] = {
    "E": 0.0, "N": math.pi / 2, "W": math.pi, "S": -math.pi / 2,
    "NE": math.pi / 4, "NW": 3 * math.pi / 4, "SW": -3 * math.pi / 4, "SE": -math.pi / 4,
}
"""Centre direction of each sector [rad]."""


def sector_masks(bearing: NDArray[np.float64]) -> dict[str, NDArray[np.bool_]]:
    """Sector membership of bearings [rad]: 90-degree cardinal sectors centred on the axes and
    90-degree diagonal sectors centred on the diagonals, all half-open ``[lo, hi)``.

    Notes
    -----
    E covers bearings ``[-45, 45)`` degrees, N ``[45, 135)``, W ``[135, 225)``, S
    ``[225, 315)``; NE ``[0, 90)``, NW ``[90, 180)``, SW ``[180, 270)``, SE ``[270, 360)``.
    Every cell lies in exactly one cardinal and one diagonal sector; bearings are measured
    from the robot's position to the cell centre.

    Examples
    --------
    >>> m = sector_masks(np.array([0.0, math.pi / 4]))
    >>> [k for k in m if m[k][1]]
    ['N', 'NE']
    """
    a = np.mod(bearing, 2.0 * math.pi)
    q = np.floor(np.mod(a + math.pi / 4.0, 2.0 * math.pi) / (math.pi / 2.0)).astype(np.intp)
    q = np.minimum(q, 3)
    d = np.minimum(np.floor(a / (math.pi / 2.0)).astype(np.intp), 3)
    out = {k: q == i for i, k in enumerate(CARDINALS)}
    out.update({k: d == i for i, k in enumerate(DIAGONALS)})
    return out
