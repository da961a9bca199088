"""Frontier detection on the robot's map (8-connected clusters of frontier cells), and reachable
approach points for frontiers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.geometry import frontier_mask
from hqcnbv.planners.paths import DistanceField, reachable_distances
from hqcnbv.sensor.camera import Camera, visible_cells
from hqcnbv.world.grid import FREE, OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = [
    "Frontier",
    "Approach",
    "find_frontiers",
    "frontier_approaches",
    "reachable_frontiers",
]

_EIGHT = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True)
class Frontier:
    """An 8-connected cluster of frontier cells.

    Attributes
    ----------
    cells : tuple of (row, col)
        The frontier cells, in row-major order.
    size : int
        Number of cells.
    length : float
        ``size * resolution`` [units] (explore_lite's frontier size in metres).
    centroid : tuple of float
        Mean of the cell centres ``(x, y)`` [units].
    middle : tuple of int
        ``(row, col)`` of the frontier cell whose centre is nearest the centroid (ties: the
        first in ``cells``).
    """

    cells: tuple[tuple[int, int], ...]
    size: int
    length: float
    centroid: tuple[float, float]
    middle: tuple[int, int]

    @cached_property
    def rows(self) -> NDArray[np.intp]:
        """Row indices of :attr:`cells` (read-only)."""
        out = np.fromiter((c[0] for c in self.cells), dtype=np.intp, count=self.size)
        out.setflags(write=False)
        return out

    @cached_property
    def cols(self) -> NDArray[np.intp]:
        """Column indices of :attr:`cells` (read-only)."""
        out = np.fromiter((c[1] for c in self.cells), dtype=np.intp, count=self.size)
        out.setflags(write=False)
        return out


@dataclass(frozen=True)
class Approach:
    """A reachable goal for a frontier.

    Attributes
    ----------
    frontier : Frontier
        The frontier.
    cell : tuple of int
        ``(row, col)`` of the frontier cell aimed at: of the frontier cells that have a
        reachable traversable cell within the snap distance, the one nearest the centroid.
    goal : tuple of int
        ``(row, col)`` of the reachable traversable cell nearest ``cell`` (the goal itself).
    point : tuple of float
        Centre of ``goal`` ``(x, y)`` [units].
    distance : float
        Shortest-path distance from the robot to ``goal`` [units].
    snap : float
        Distance between the centres of ``cell`` and ``goal`` [units] (0 if ``cell`` itself
        is traversable).
    """

    frontier: Frontier
    cell: tuple[int, int]
    goal: tuple[int, int]
    point: tuple[float, float]
    distance: float
    snap: float


def find_frontiers(m: NDArray[np.int8], resolution: float, *,
                   min_size: float = 0.0) -> list[Frontier]:
    """The frontiers of ``m``: 8-connected clusters of frontier cells.

    Parameters
    ----------
    m : ndarray of int8
        The robot's map.
    resolution : float
        Cell size [units/cell].
    min_size : float
        Keep a frontier only if ``size * resolution >= min_size`` [units] (explore_lite's
        ``min_frontier_size`` test). To filter by a number of cells ``n``, pass
        ``n * resolution``.

    Returns
    -------
    list of Frontier
        In the order of ``scipy.ndimage.label`` (by first cell in row-major order).

    Notes
    -----
    A *frontier cell* is a known free cell with at least one unknown 4-neighbour (Yamauchi 1997:
    "open cells adjacent to unknown cells"; :func:`hqcnbv.planners.geometry.frontier_mask`); cells
    outside the grid are not unknown (the area border is a wall). A *frontier* is an 8-connected
    cluster of frontier cells, kept if its length (cells times the resolution, as explore_lite
    measures ``size * resolution``) is at least ``min_size`` [units].

    The ROS package explore_lite marks the *unknown* side instead (unknown cells with a free
    4-neighbour); both sides of the boundary give the same clusters up to one cell of offset.
    Yamauchi's side is used because a free frontier cell is a place the robot could in principle
    be.

    Examples
    --------
    >>> import numpy as np
    >>> m = np.full((3, 4), -1, dtype=np.int8)
    >>> m[:, :2] = 0
    >>> [f.size for f in find_frontiers(m, 0.25)]
    [3]
    """
    mask = frontier_mask(m)
    labels, n = ndimage.label(mask, structure=_EIGHT)
    if n == 0:
        return []
    groups = ndimage.value_indices(labels, ignore_value=0)
    out: list[Frontier] = []
    for lab in range(1, n + 1):
        rows, cols = groups[lab]
        size = int(rows.size)
        length = size * resolution
        if length < min_size - 1e-9:
            continue
        cx = (cols + 0.5) * resolution
        cy = (rows + 0.5) * resolution
        mx, my = float(cx.mean()), float(cy.mean())
        k = int(np.argmin((cx - mx) ** 2 + (cy - my) ** 2))
        out.append(Frontier(
            cells=tuple(zip(rows.tolist(), cols.tolist(), strict=True)),
            size=size, length=float(length), centroid=(mx, my),
            middle=(int(rows[k]), int(cols[k])),
        ))
    return out


def _line_known_free(m: NDArray[np.int8], a: tuple[float, float], b: tuple[float, float],
                     resolution: float) -> bool:
    """Whether the cells under segment ``a``-``b`` (sampled every resolution/8) are free."""
    n = max(1, int(math.ceil(8.0 * math.hypot(b[0] - a[0], b[1] - a[1]) / resolution)))
    n_rows, n_cols = m.shape
    for i in range(n + 1):
        t = i / n
        r = int(math.floor((a[1] + t * (b[1] - a[1])) / resolution))
        c = int(math.floor((a[0] + t * (b[0] - a[0])) / resolution))
        if not (0 <= r < n_rows and 0 <= c < n_cols) or m[r, c] != FREE:
            return False
    return True


def frontier_approaches(frontiers: list[Frontier], field: DistanceField, m: NDArray[np.int8],
                        *, snap_distance: float) -> list[Approach | None]:
    """A reachable goal for each frontier, or ``None`` where there is none.

    For each frontier, its cells are tried in order of distance to the centroid; the first
    that has a reachable traversable cell within ``snap_distance`` [units] (Euclidean, cell
    centre to cell centre) with known free cells all along the straight line between the
    two (so that the goal is not snapped through a wall) gives the :class:`Approach`, with
    the nearest such cell as the goal (ties: row-major order).

    Parameters
    ----------
    frontiers : list of Frontier
        From :func:`find_frontiers`.
    field : DistanceField
        Shortest-path distances from the robot (:func:`hqcnbv.planners.paths.reachable_distances`).
    m : ndarray of int8
        The map the field was computed on.
    snap_distance : float
        Largest distance from a frontier cell to its goal [units].

    Returns
    -------
    list of Approach or None
        One entry per frontier, in the same order.

    Notes
    -----
    Frontier cells are usually too close to unknown space to be traversable under the loop's
    clearance rule, so the goal is the nearest *reachable traversable* cell to a frontier cell,
    within a snap distance, found with the :class:`hqcnbv.planners.paths.DistanceField`.
    """
    res = field.resolution
    reach = field.reachable
    if not frontiers:
        return []
    if not reach.any():
        return [None] * len(frontiers)
    n_rows, n_cols = reach.shape
    limit = snap_distance / res + 1e-9
    k = int(math.floor(limit))
    out: list[Approach | None] = []
    for f in frontiers:
        rows, cols = f.rows, f.cols
        cx = (cols + 0.5) * res
        cy = (rows + 0.5) * res
        d2 = (cx - f.centroid[0]) ** 2 + (cy - f.centroid[1]) ** 2
        found: Approach | None = None
        for i in np.argsort(d2, kind="stable"):
            r, c = int(rows[i]), int(cols[i])
            r0, r1 = max(0, r - k), min(n_rows, r + k + 1)
            c0, c1 = max(0, c - k), min(n_cols, c + k + 1)
            wr, wc = np.nonzero(reach[r0:r1, c0:c1])
            if wr.size == 0:
                continue
            wr = wr + r0
            wc = wc + c0
            snap = np.hypot(wr - r, wc - c)
            near = snap <= limit
            for j in np.flatnonzero(near)[np.argsort(snap[near], kind="stable")]:
                gr, gc = int(wr[j]), int(wc[j])
                point = ((gc + 0.5) * res, (gr + 0.5) * res)
                if snap[j] > 0 and not _line_known_free(m, point, (float(cx[i]), float(cy[i])),
                                                         res):
                    continue
                found = Approach(f, (r, c), (gr, gc), point, float(field.distance[gr, gc]),
                                 float(snap[j] * res))
                break
            if found is not None:
                break
        out.append(found)
    return out



def reachable_frontiers(m: NDArray[np.int8], position: tuple[float, float],
                        motion: MotionModel, camera: Camera) -> int:
    """Number of frontiers of ``m`` with a positive predicted gain from a reachable place.

    A frontier (:func:`find_frontiers`, every size) counts when one of the unknown
    4-neighbours of its cells is visible, in the planners' optimistic model (known occupied
    cells block, unknown cells do not; ``camera``'s range, any heading), from the centre of a
    cell reachable from ``position`` (:func:`hqcnbv.planners.paths.reachable_distances`): a
    view there predicts at least that cell.

    Parameters
    ----------
    m : ndarray of int8
        The robot's map.
    position : (x, y)
        The robot's position [units].
    motion : MotionModel
        The loop's motion rules.
    camera : Camera
        The robot's camera (its range).

    Notes
    -----
    Lines of sight between cell centres are symmetric (the ceiling's argument,
    :mod:`hqcnbv.sensor.ceiling`), so each unknown neighbour is tested once, from its own
    centre, against the reachable cells.
    """
    frontiers = find_frontiers(m, motion.resolution)
    if not frontiers:
        return 0
    reach = reachable_distances(m, position, motion).reachable
    if not reach.any():
        return 0
    res = motion.resolution
    blocking = m == OCCUPIED
    unknown = m == UNKNOWN
    full = Camera(fov=2.0 * math.pi, range=camera.range)
    n_rows, n_cols = m.shape
    verdict: dict[tuple[int, int], bool] = {}
    count = 0
    for f in frontiers:
        for r, c in f.cells:
            hit = False
            for nr, nc in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
                if not (0 <= nr < n_rows and 0 <= nc < n_cols) or not unknown[nr, nc]:
                    continue
                if (nr, nc) not in verdict:
                    rows, _ = visible_cells(blocking, Pose((nc + 0.5) * res, (nr + 0.5) * res,
                                                           0.0), full, res, among=reach)
                    verdict[(nr, nc)] = rows.size > 0
                if verdict[(nr, nc)]:
                    hit = True
                    break
            if hit:
                count += 1
                break
    return count
