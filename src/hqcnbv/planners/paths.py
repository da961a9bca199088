"""Shortest paths through known free space under the loop's clearance rule.

The loop (:class:`hqcnbv.motion.model.MotionModel`) accepts a straight move iff every cell
whose centre lies within the effective radius ``r = MotionModel.radius`` of the segment is
known free and inside the grid. This module builds the matching grid graph:

- a cell is *traversable* iff every cell whose centre is within ``r`` of its centre is known
  free and inside the grid (the erosion of known free space by the clearance disk), and its
  centre is at least ``MotionModel.clearance`` from the area's border
  (``MotionModel.in_area``; the area is convex, so a segment between two such points stays in
  it): :func:`hqcnbv.planners.geometry.traversable_mask`;
- axis edges join 4-neighbouring traversable cells (cost one cell): the cells near an axis
  step between two cell centres are exactly those near either end, so such a step is valid;
- diagonal edges (cost ``sqrt(2)`` cells) join 8-neighbours whose whole swept set (the cells
  near the diagonal segment, which can be more than the two end disks) is known free;
- the robot's own position, which may lie off cell centres, is a node of its own joined by a
  straight edge of its Euclidean length to every nearby traversable cell centre that it can
  reach with a valid straight move (checked with ``MotionModel.segment_is_valid``).

Distances to every cell come from one run of ``scipy.sparse.csgraph.dijkstra`` from the robot
node. The footprints (:func:`hqcnbv.planners.geometry.clearance_footprint` and
:func:`~hqcnbv.planners.geometry.diagonal_footprint`) are computed in cell units with a
relative tolerance of 1e-6 towards *including* a cell, so the graph is never more permissive
than the loop; every edge of a grid path is therefore valid, and :func:`smooth` shortcuts a
path only through segments that ``MotionModel.segment_is_valid`` accepts, so smoothed paths
pass ``path_is_valid``.

Examples
--------
>>> import numpy as np
>>> from hqcnbv.motion.model import MotionModel
>>> m = np.zeros((8, 8), dtype=np.int8)
>>> motion = MotionModel(2.0, 2.0, 0.25, clearance=0.25)
>>> f = reachable_distances(m, (0.375, 0.375), motion)
>>> round(float(f.distance[1, 5]), 6)
1.0
>>> smooth(m, path_to(f, 1, 5), motion)
[(0.375, 0.375), (1.375, 0.375)]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from hqcnbv.errors import PlanningError
from hqcnbv.motion.model import MotionModel, Point
from hqcnbv.planners.geometry import clearance_footprint, diagonal_footprint, traversable_mask
from hqcnbv.world.grid import FREE

__all__ = [
    "START",
    "UNREACHED",
    "DistanceField",
    "reachable_distances",
    "path_cells",
    "path_to",
    "smooth",
    "shortest_path",
]

START: int = -2
"""Predecessor value of a cell entered straight from the robot's position."""
UNREACHED: int = -1
"""Predecessor value of an unreachable cell."""

@dataclass(frozen=True, eq=False)
class DistanceField:
    """Shortest-path distances from the robot's position to every cell.

    Attributes
    ----------
    distance : ndarray of float, shape (n_rows, n_cols)
        Path length from the start position to each cell centre [units]; ``inf`` where the
        cell is not reachable (every reachable cell is traversable).
    predecessor : ndarray of int, shape (n_rows, n_cols)
        Flat index (``row * n_cols + col``) of the previous cell on a shortest path;
        :data:`START` for cells entered straight from the start position, :data:`UNREACHED`
        where unreachable.
    traversable : ndarray of bool, shape (n_rows, n_cols)
        :func:`hqcnbv.planners.geometry.traversable_mask` of the map.
    start : tuple of float
        The robot's position ``(x, y)`` [units].
    resolution : float
        Cell size [units/cell].
    n_start_edges : int
        Number of traversable cells joined straight to the start position (0: the robot
        cannot reach any cell centre).
    """

    distance: NDArray[np.float64]
    predecessor: NDArray[np.intp]
    traversable: NDArray[np.bool_]
    start: Point
    resolution: float
    n_start_edges: int

    @property
    def reachable(self) -> NDArray[np.bool_]:
        """Cells with a finite distance."""
        return np.isfinite(self.distance)

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_rows, n_cols)``."""
        return (int(self.distance.shape[0]), int(self.distance.shape[1]))

    def centre(self, row: int, col: int) -> Point:
        """Centre of cell ``(row, col)`` ``(x, y)`` [units]."""
        return ((col + 0.5) * self.resolution, (row + 0.5) * self.resolution)


def _start_edges(m: NDArray[np.int8], trav: NDArray[np.bool_], start: Point,
                 motion: MotionModel) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Flat indices of traversable cells joined straight to ``start`` and the edge lengths.

    A start on the centre of a traversable cell is joined to that cell only (its other
    neighbours follow through the grid at the same cost). Otherwise the four cell centres
    around the start are tried, then, if none is reachable by a valid straight move, every
    traversable cell centre within ``radius + 2`` cells.
    """
    res = motion.resolution
    n_rows, n_cols = trav.shape
    fx, fy = start[0] / res - 0.5, start[1] / res - 0.5
    rc, cc = int(round(fy)), int(round(fx))
    if (abs(fx - cc) < 1e-9 and abs(fy - rc) < 1e-9 and 0 <= rc < n_rows and 0 <= cc < n_cols
            and trav[rc, cc]):
        return np.array([rc * n_cols + cc], dtype=np.intp), np.zeros(1)
    r0, c0 = int(math.floor(fy)), int(math.floor(fx))
    k = int(math.ceil(motion.radius / res)) + 2
    windows = (range(r0, r0 + 2), range(c0, c0 + 2)), (range(r0 - k, r0 + k + 2),
                                                       range(c0 - k, c0 + k + 2))
    idx: list[int] = []
    cost: list[float] = []
    for rows, cols in windows:
        for r in rows:
            for c in cols:
                if not (0 <= r < n_rows and 0 <= c < n_cols) or not trav[r, c]:
                    continue
                if r * n_cols + c in idx:
                    continue
                p = ((c + 0.5) * res, (r + 0.5) * res)
                if motion.segment_is_valid(m, start, p):
                    idx.append(r * n_cols + c)
                    cost.append(math.hypot(p[0] - start[0], p[1] - start[1]))
        if idx:
            break
    return np.array(idx, dtype=np.intp), np.array(cost, dtype=np.float64)


def _offsets_of(structure: NDArray[np.bool_]) -> set[tuple[int, int]]:
    k = structure.shape[0] // 2
    rr, cc = np.nonzero(structure)
    return {(int(r) - k, int(c) - k) for r, c in zip(rr, cc, strict=True)}


def _shifted_all(free: NDArray[np.bool_], offsets: list[tuple[int, int]], n_r: int, n_c: int,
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
def _diagonal_extras(rad_cells: float) -> tuple[tuple[tuple[int, int], ...], ...]:
    """Offsets near a diagonal step in neither end disk, for directions +1 and -1."""
    motion = MotionModel(1.0, 1.0, 1.0, clearance=rad_cells)
    disk = _offsets_of(clearance_footprint(motion))
    out = []
    for direction in (1, -1):
        step = _offsets_of(diagonal_footprint(motion, direction))
        out.append(tuple(sorted(step - disk - {(dr + 1, dc + direction) for dr, dc in disk})))
    return tuple(out)


def reachable_distances(m: NDArray[np.int8], start: Point | Sequence[float],
                        motion: MotionModel) -> DistanceField:
    """Shortest-path distances [units] from ``start`` to every cell through traversable cells.

    Parameters
    ----------
    m : ndarray of int8
        The robot's map.
    start : (x, y) or Pose
        The robot's position [units] (a :class:`~hqcnbv.world.pose.Pose` works: only its
        first two fields are used).
    motion : MotionModel
        The loop's motion rules.

    Returns
    -------
    DistanceField
    """
    sx, sy = float(start[0]), float(start[1])
    res = motion.resolution
    trav = traversable_mask(m, motion)
    n_rows, n_cols = trav.shape
    n = int(np.count_nonzero(trav))
    # padded by one cell, so that every neighbour lookup stays inside the arrays
    width = n_cols + 2
    pt = np.pad(trav, 1)
    pad_node = np.full(pt.shape, -1, dtype=np.int32)
    pad_node[pt] = np.arange(n, dtype=np.int32)
    # edges as padded grid arrays, each anchored at its lower (south / west) end
    east = np.zeros(pt.shape, dtype=bool)
    east[:, :-1] = pt[:, :-1] & pt[:, 1:]
    north = np.zeros(pt.shape, dtype=bool)
    north[:-1, :] = pt[:-1, :] & pt[1:, :]
    # diagonal steps: the swept set must be known free; it contains both end disks (so both
    # ends are traversable) and, for some radii, cells near the middle of the step as well
    ne = np.zeros(pt.shape, dtype=bool)  # step (r, c) -> (r + 1, c + 1)
    nw = np.zeros(pt.shape, dtype=bool)  # step (r, c) -> (r + 1, c - 1)
    ne[:-1, :-1] = pt[:-1, :-1] & pt[1:, 1:]
    nw[:-1, 1:] = pt[:-1, 1:] & pt[1:, :-1]
    extras = _diagonal_extras(motion.radius / res)
    if any(extras):
        free = m == FREE
        for direction, out in ((1, ne), (-1, nw)):
            extra = extras[0 if direction == 1 else 1]
            if extra:
                c0 = 0 if direction == 1 else 1
                out[1:-2, 1 + c0:n_cols + c0] &= _shifted_all(free, list(extra), n_rows - 1,
                                                              n_cols - 1, 0, c0)
    # CSR rows in node order; each row's neighbours in increasing flat (hence node) order
    diag = res * math.sqrt(2.0)
    table = (  # (edge array, its anchor offset from the node, neighbour offset, length)
        (ne, (-1, -1), (-1, -1), diag), (north, (-1, 0), (-1, 0), res),
        (nw, (-1, 1), (-1, 1), diag), (east, (0, -1), (0, -1), res),
        (east, (0, 0), (0, 1), res), (nw, (0, 0), (1, -1), diag),
        (north, (0, 0), (1, 0), res), (ne, (0, 0), (1, 1), diag),
    )
    at = np.flatnonzero(pt)
    flat_node = pad_node.ravel()
    oks = np.empty((n, 8), dtype=bool)
    nbs = np.empty((n, 8), dtype=np.int32)
    for k, (edges, anchor, nbr, _) in enumerate(table):
        oks[:, k] = edges.ravel()[at + (anchor[0] * width + anchor[1])]
        nbs[:, k] = flat_node[at + (nbr[0] * width + nbr[1])]
    lengths = np.array([t[3] for t in table])
    s_flat, s_cost = _start_edges(m, trav, (sx, sy), motion)
    robot = n
    s_rows, s_cols = np.divmod(s_flat, n_cols)
    s_nodes = pad_node[s_rows + 1, s_cols + 1]
    order = np.argsort(s_nodes)
    indices = np.concatenate([nbs[oks], s_nodes[order]])
    # csgraph ignores explicit zeros: a start exactly on a cell centre gets a tiny weight
    data = np.concatenate([np.broadcast_to(lengths, (n, 8))[oks],
                           np.maximum(s_cost[order], 1e-12)])
    indptr = np.zeros(n + 2, dtype=np.int32)
    np.cumsum(oks.sum(axis=1), out=indptr[1:n + 1])
    indptr[n + 1] = indptr[n] + s_nodes.size
    graph = csr_matrix((data, indices, indptr), shape=(n + 1, n + 1))
    graph.has_sorted_indices = True
    dist_c, pred_c = dijkstra(graph, directed=True, indices=robot, return_predecessors=True)
    distance = np.full(trav.shape, np.inf)
    predecessor = np.full(trav.shape, UNREACHED, dtype=np.intp)
    flat_of_node = np.flatnonzero(trav.ravel())
    d = dist_c[:n]
    p = pred_c[:n]
    distance[trav] = d
    pred_flat = np.full(n, UNREACHED, dtype=np.intp)
    has = p >= 0
    from_robot = has & (p == robot)
    inner = has & ~from_robot
    pred_flat[inner] = flat_of_node[p[inner]]
    pred_flat[from_robot] = START
    predecessor[trav] = pred_flat
    # tiny start weights are reported as their true (zero) length
    distance[np.isfinite(distance) & (distance < 1e-9)] = 0.0
    return DistanceField(distance, predecessor, trav, (sx, sy), res, int(s_flat.size))


def path_cells(field: DistanceField, row: int, col: int) -> list[tuple[int, int]]:
    """The cells of a shortest path from the start to ``(row, col)``, first cell first.

    Raises
    ------
    PlanningError
        If the cell is not reachable.
    """
    n_rows, n_cols = field.shape
    if not (0 <= row < n_rows and 0 <= col < n_cols) or not np.isfinite(field.distance[row, col]):
        raise PlanningError(f"cell ({row}, {col}) is not reachable", field="goal")
    cells = [(row, col)]
    pred = field.predecessor
    cur = int(pred[row, col])
    guard = n_rows * n_cols
    while cur != START:
        if cur == UNREACHED or guard == 0:
            raise PlanningError("broken predecessor tree", field="goal")
        r, c = divmod(cur, n_cols)
        cells.append((r, c))
        cur = int(pred[r, c])
        guard -= 1
    cells.reverse()
    return cells


def path_to(field: DistanceField, row: int, col: int) -> list[Point]:
    """A shortest path as a polyline: the start position, then cell centres to ``(row, col)``.

    Every segment is valid under the loop's rule (see the module notes). Raises
    :class:`~hqcnbv.errors.PlanningError` if the cell is unreachable.
    """
    return [field.start, *(field.centre(r, c) for r, c in path_cells(field, row, col))]


def smooth(m: NDArray[np.int8], points: Sequence[Point], motion: MotionModel) -> list[Point]:
    """String-pulling: drop waypoints while the shortcut is a valid straight move.

    From each kept waypoint ``i`` the next kept one is the furthest ``j`` found by a galloping
    then binary search over ``j`` for which ``motion.segment_is_valid(m, p_i, p_j)`` holds
    (``j = i + 1`` if none further). Every new segment is checked, so if every segment of
    ``points`` is valid, the result passes ``motion.path_is_valid``. The result starts and
    ends with the same points as ``points``.

    Parameters
    ----------
    m : ndarray of int8
        The robot's map.
    points : sequence of (x, y)
        A polyline [units], e.g. from :func:`path_to`.
    motion : MotionModel
        The loop's motion rules.

    Returns
    -------
    list of (x, y)
    """
    pts = [(float(p[0]), float(p[1])) for p in points]
    n = len(pts)
    if n <= 2:
        return pts

    def ok(i: int, j: int) -> bool:
        return motion.segment_is_valid(m, pts[i], pts[j])

    out = [pts[0]]
    i = 0
    while i < n - 1:
        good, bad = i + 1, n
        step = 2
        while True:
            j = min(i + step, n - 1)
            if j <= good:
                break
            if ok(i, j):
                good = j
                if j == n - 1:
                    break
                step *= 2
            else:
                bad = j
                break
        while bad - good > 1:
            mid = (good + bad) // 2
            if ok(i, mid):
                good = mid
            else:
                bad = mid
        out.append(pts[good])
        i = good
    return out


def shortest_path(m: NDArray[np.int8], field: DistanceField, row: int, col: int,
                  motion: MotionModel) -> list[Point]:
    """:func:`smooth` of :func:`path_to`: a valid short polyline from the start to the cell."""
    return smooth(m, path_to(field, row, col), motion)
