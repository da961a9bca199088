"""Shortest paths through known free space under the loop's clearance rule, on a grid graph that
is never more permissive than the loop (:class:`hqcnbv.motion.model.MotionModel`), so that
every grid path, and every path :func:`smooth` makes of it, is a sequence of valid moves.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.sparse.csgraph import dijkstra

from hqcnbv.errors import PlanningError
from hqcnbv.motion.model import MotionModel, Point
from hqcnbv.planners.gridgraph import CellGraph, cell_graph, start_row

__all__ = [
    "START",
    "UNREACHED",
    "DistanceField",
    "reachable_distances",
    "distances_between",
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


def distances_between(m: NDArray[np.int8], starts: Sequence[Point | Sequence[float]],
                      motion: MotionModel, *, graph: CellGraph | None = None
                      ) -> NDArray[np.float64]:
    """``out[k]``: :func:`reachable_distances` from ``starts[k]``, distances only [units],
    shape ``(len(starts), n_rows, n_cols)`` (``inf`` where unreachable), from one graph
    (``graph``: ``cell_graph(m, motion)`` if already built).

    Notes
    -----
    The same graph and the same start edges as :func:`reachable_distances`, one Dijkstra run
    per start: the distances are equal to its, bit for bit.
    """
    g = cell_graph(m, motion) if graph is None else graph
    rows = [start_row(m, g, (float(p[0]), float(p[1])), motion) for p in starts]
    out = np.full((len(rows), *g.trav.shape), np.inf)
    if not rows:
        return out
    graph = g.with_sources([r[1] for r in rows], [r[2] for r in rows])
    dist = dijkstra(graph, directed=True, indices=np.arange(g.n, g.n + len(rows)))
    d = dist[:, :g.n]
    d[np.isfinite(d) & (d < 1e-9)] = 0.0
    out[:, g.trav] = d
    return out


def reachable_distances(m: NDArray[np.int8], start: Point | Sequence[float],
                        motion: MotionModel, *, graph: CellGraph | None = None
                        ) -> DistanceField:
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
    graph : CellGraph, optional
        ``cell_graph(m, motion)`` if already built (it is the same for every start).

    Returns
    -------
    DistanceField

    Notes
    -----
    The loop accepts a straight move iff every cell whose centre lies within the effective radius
    ``r = MotionModel.radius`` of the segment is known free and inside the grid. The matching grid
    graph (built by :mod:`hqcnbv.planners.gridgraph`):

    - a cell is *traversable* iff every cell whose centre is within ``r`` of its centre is known
      free and inside the grid (the erosion of known free space by the clearance disk), and its
      centre is at least ``MotionModel.clearance`` from the area's border
      (``MotionModel.in_area``; the area is convex, so a segment between two such points stays in
      it): :func:`hqcnbv.planners.geometry.traversable_mask`;
    - axis edges join 4-neighbouring traversable cells (cost one cell): the cells near an axis
      step between two cell centres are exactly those near either end, so such a step is valid;
    - diagonal edges (cost ``sqrt(2)`` cells) join 8-neighbours whose two common 4-neighbours
      are traversable too (the step passes through the four cells' shared corner, and the loop
      requires every square a move touches to be standable) and whose whole swept set (the cells
      near the diagonal segment, which can be more than the two end disks) is known free;
    - the robot's own position, which may lie off cell centres, is a node of its own joined by a
      straight edge of its Euclidean length to every nearby traversable cell centre that it can
      reach with a valid straight move (checked with ``MotionModel.segment_is_valid``).

    Distances to every cell come from one run of ``scipy.sparse.csgraph.dijkstra`` from the robot
    node. The footprints (:func:`hqcnbv.planners.geometry.clearance_footprint` and
    :func:`~hqcnbv.planners.geometry.diagonal_footprint`) are computed in cell units with a
    relative tolerance of 1e-6 towards *including* a cell, so the graph is never more permissive
    than the loop; every edge of a grid path is therefore valid.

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
    sx, sy = float(start[0]), float(start[1])
    res = motion.resolution
    g = cell_graph(m, motion) if graph is None else graph
    trav, n = g.trav, g.n
    robot = n
    s_flat, nodes, cost = start_row(m, g, (sx, sy), motion)
    graph = g.with_sources([nodes], [cost])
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

    Every segment is valid under the loop's rule (see :func:`reachable_distances`). Raises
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
