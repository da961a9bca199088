"""Edge costs of the tour and of the refinement: path length on the shared grid graph plus a
turn cost (:func:`tour_matrix`'s Notes), from distance fields kept per viewpoint
(:class:`FieldCache`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.gridgraph import CellGraph
from hqcnbv.planners.paths import distances_between

__all__ = ["turn", "turns", "FieldCache", "tour_matrix"]

Cell = tuple[int, int]


def turn(a: float, b: float) -> float:
    """``|wrap(b - a)|`` in ``[0, pi]`` [rad]."""
    return abs((b - a + math.pi) % (2.0 * math.pi) - math.pi)


def turns(a: float | NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`turn` elementwise, broadcast [rad]."""
    return np.abs((np.asarray(b) - a + math.pi) % (2.0 * math.pi) - math.pi)


class FieldCache:
    """Distance fields from viewpoint cells, computed in batches and kept by owner.

    Parameters
    ----------
    motion : MotionModel
        The loop's motion rules (the grid graph's clearance).

    Notes
    -----
    Each viewpoint has a distance field (one Dijkstra run,
    :func:`hqcnbv.planners.paths.distances_between`). Fields are kept while their cluster exists,
    as FUEL keeps its connection costs: known free space only grows, so a kept field gives a valid
    path length, possibly longer than the shortest on the current map.
    """

    def __init__(self, motion: MotionModel):
        self.motion = motion
        self._fields: dict[Cell, NDArray[np.float64]] = {}
        self._owner: dict[Cell, int] = {}
        self.n_computed = 0

    def drop_owner(self, owners: set[int]) -> None:
        """Forget every field kept for these owners (cluster ids)."""
        for cell in [c for c, o in self._owner.items() if o in owners]:
            del self._fields[cell]
            del self._owner[cell]

    def ensure(self, m: NDArray[np.int8], cells: Sequence[Cell], owners: Sequence[int], *,
               graph: CellGraph | None = None) -> None:
        """Compute, in one batch on map ``m`` (``graph``: its grid graph if already built),
        the fields of the cells not kept yet."""
        missing: list[tuple[Cell, int]] = []
        seen: set[Cell] = set()
        for cell, owner in zip(cells, owners, strict=True):
            if cell not in self._fields and cell not in seen:
                seen.add(cell)
                missing.append((cell, owner))
        if not missing:
            return
        res = self.motion.resolution
        starts = [((c + 0.5) * res, (r + 0.5) * res) for (r, c), _ in missing]
        fields = distances_between(m, starts, self.motion, graph=graph)
        for k, (cell, owner) in enumerate(missing):
            self._fields[cell] = fields[k]
            self._owner[cell] = owner
        self.n_computed += len(missing)

    def between(self, cells: Sequence[Cell], rows: NDArray[np.intp], cols: NDArray[np.intp]
                ) -> NDArray[np.float64]:
        """:meth:`distance` for every pair of ``cells`` (``rows``, ``cols``: the same cells as
        arrays), shape ``(n, n)`` [units], ``inf`` where neither field is kept."""
        n = len(cells)
        d = np.full((n, n), np.inf)
        for i, cell in enumerate(cells):
            f = self._fields.get(cell)
            if f is not None:
                d[i] = f[rows, cols]
        return np.minimum(d, d.T)

    def distance(self, a: Cell, b: Cell) -> float:
        """``min(D_a[b], D_b[a])`` over the kept fields [units] (``inf`` if neither knows)."""
        best = math.inf
        fa = self._fields.get(a)
        if fa is not None:
            best = float(fa[b])
        fb = self._fields.get(b)
        if fb is not None:
            best = min(best, float(fb[a]))
        return best


def tour_matrix(robot: Sequence[float], robot_theta: float, cells: Sequence[Cell],
                thetas: Sequence[float], cache: FieldCache, *,
                turn_weight: float) -> NDArray[np.float64]:
    """The open tour's cost matrix: node 0 the robot, node ``k + 1`` viewpoint ``k``.

    Parameters
    ----------
    robot : sequence of float
        ``robot[k]``: path distance from the robot to viewpoint ``k`` [units] (finite).
    robot_theta : float
        The robot's heading [rad].
    cells, thetas
        The viewpoints' cells and headings [rad].
    cache : FieldCache
        Holds a field for every viewpoint cell.
    turn_weight : float
        [units per rad].

    Returns
    -------
    ndarray, shape (n + 1, n + 1)
        ``c[0, j]`` from the robot, ``c[i, j]`` between viewpoints, ``c[i, 0] = 0``; a pair no
        kept field connects (it cannot happen when every field was computed on a map where
        both were reachable) costs the detour through the robot.

    Notes
    -----
    *Path part.* ``d(a, b)`` is the shortest-path distance on the grid graph of
    :mod:`hqcnbv.planners.paths` between two viewpoint cells, from the fields of
    :class:`FieldCache`; the graph is undirected and a viewpoint stands on a cell centre, so
    ``D_a[b] = D_b[a]`` on one map, and an edge uses the smaller of the two.

    *Turn part.* ``turn_weight * |wrap(theta_b - theta_a)|`` [units of path per rad], FUEL's yaw
    term with the turn rate folded into the weight.
    """
    n = len(cells)
    c = np.zeros((n + 1, n + 1))
    if n == 0:
        return c
    rob = np.asarray(robot, dtype=np.float64)
    th = np.asarray(thetas, dtype=np.float64)
    rr = np.array([p[0] for p in cells], dtype=np.intp)
    cc = np.array([p[1] for p in cells], dtype=np.intp)
    d = cache.between(cells, rr, cc)
    d = np.where(np.isfinite(d), d, rob[:, None] + rob[None, :])
    c[0, 1:] = rob + turn_weight * turns(robot_theta, th)
    c[1:, 1:] = d + turn_weight * turns(th[:, None], th[None, :])
    np.fill_diagonal(c[1:, 1:], 0.0)
    return c
