"""The geodesic fallback's map reasoning: the distance to the nearest frontier through the cells
where the robot can stand, on the rules of :mod:`hqcnbv.planners.geometry`."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.geometry import dilate8, geodesic_cells, traversable_mask
from hqcnbv.world.grid import UNKNOWN

__all__ = ["geodesic_to_frontier", "frontier_distance"]


def geodesic_to_frontier(m: NDArray[np.int8], stand: NDArray[np.bool_], *,
                         reach: int = 2) -> NDArray[np.float64]:
    """Geodesic distance [cells] over the standable cells ``stand`` (8-connected, unit steps,
    :func:`~hqcnbv.planners.geometry.geodesic_cells`) to the nearest standable cell within
    ``reach`` cells (8-neighbourhood) of an unknown cell; ``inf`` where unreachable.

    ``reach`` must exceed the clearance in cells, since a cell whose neighbour is unknown is
    never standable.
    """
    near = m == UNKNOWN
    for _ in range(max(int(reach), 1)):
        near = dilate8(near)
    return geodesic_cells(stand, near)


def frontier_distance(m: NDArray[np.int8], motion: MotionModel) -> NDArray[np.float64]:
    """:func:`geodesic_to_frontier` over the cells where the loop lets the robot stand
    (:func:`~hqcnbv.planners.geometry.traversable_mask`), reaching one cell beyond the
    clearance radius."""
    reach = int(math.floor(motion.radius / motion.resolution + 1e-9)) + 1
    return geodesic_to_frontier(m, traversable_mask(m, motion), reach=reach)

