"""The grid graph of a map under the loop's clearance rule (defined in the Notes of
:func:`hqcnbv.planners.paths.reachable_distances`): traversable cells as nodes, axis and
diagonal edges, and start nodes joined to the cells a straight valid move reaches."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix

from hqcnbv.motion.model import MotionModel, Point
from hqcnbv.planners.geometry import all_shifted, diagonal_step_extras, traversable_mask
from hqcnbv.world.grid import FREE

__all__ = ["CellGraph", "cell_graph", "start_edges", "start_row"]


def start_edges(m: NDArray[np.int8], trav: NDArray[np.bool_], start: Point,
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


@dataclass(frozen=True, eq=False)
class CellGraph:
    """The traversable cells of a map as graph nodes (row-major order) and their edges as CSR
    rows, before any start node is added."""

    trav: NDArray[np.bool_]
    pad_node: NDArray[np.int32]
    n: int
    indptr: NDArray[np.int32]
    indices: NDArray[np.int32]
    data: NDArray[np.float64]

    def with_sources(self, nodes: Sequence[NDArray[np.int32]],
                     costs: Sequence[NDArray[np.float64]]) -> csr_matrix:
        """The graph with one start node per entry (nodes ``n, n + 1, ...``), each joined to
        ``nodes[k]`` by edges of ``costs[k]`` [units]; start nodes have no incoming edges, so
        each one's distances are those of the graph with it alone."""
        n, k = self.n, len(nodes)
        sizes = np.array([x.size for x in nodes], dtype=np.int32)
        indptr = np.concatenate([self.indptr,
                                 self.indptr[-1] + np.cumsum(sizes, dtype=np.int32)])
        indices = np.concatenate([self.indices, *nodes])
        data = np.concatenate([self.data, *costs])
        graph = csr_matrix((data, indices, indptr), shape=(n + k, n + k))
        graph.has_sorted_indices = True
        return graph


def cell_graph(m: NDArray[np.int8], motion: MotionModel) -> CellGraph:
    """The grid graph of the module, without the robot's node."""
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
    # diagonal steps: the step passes through the shared corner, so it touches the squares
    # of all four cells around it, which must be traversable (the loop's standing rule); the
    # swept set must be known free: it contains both end disks and, for some radii, cells
    # near the middle of the step as well
    ne = np.zeros(pt.shape, dtype=bool)  # step (r, c) -> (r + 1, c + 1)
    nw = np.zeros(pt.shape, dtype=bool)  # step (r, c) -> (r + 1, c - 1)
    square = pt[:-1, :-1] & pt[1:, 1:] & pt[:-1, 1:] & pt[1:, :-1]
    ne[:-1, :-1] = square
    nw[:-1, 1:] = square
    extras = diagonal_step_extras(motion.radius / res)
    if any(extras):
        free = m == FREE
        for direction, out in ((1, ne), (-1, nw)):
            extra = extras[0 if direction == 1 else 1]
            if extra:
                c0 = 0 if direction == 1 else 1
                out[1:-2, 1 + c0:n_cols + c0] &= all_shifted(free, list(extra), n_rows - 1,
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
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(oks.sum(axis=1), out=indptr[1:])
    return CellGraph(trav, pad_node, n, indptr, nbs[oks],
                      np.broadcast_to(lengths, (n, 8))[oks])


def start_row(m: NDArray[np.int8], g: CellGraph, start: Point, motion: MotionModel
               ) -> tuple[NDArray[np.intp], NDArray[np.int32], NDArray[np.float64]]:
    """A start node's edges: the flat cells it reaches, their nodes (ascending) and lengths
    [units]; csgraph ignores explicit zeros, so a start exactly on a cell centre gets a tiny
    weight."""
    s_flat, s_cost = start_edges(m, g.trav, start, motion)
    s_rows, s_cols = np.divmod(s_flat, g.trav.shape[1])
    s_nodes = g.pad_node[s_rows + 1, s_cols + 1]
    order = np.argsort(s_nodes)
    return s_flat, s_nodes[order], np.maximum(s_cost[order], 1e-12)
