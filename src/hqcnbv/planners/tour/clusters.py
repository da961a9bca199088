"""Frontier clusters kept up to date view by view: only what a map change touches is redone
(:meth:`ClusterSet.update`), and the result equals labelling the whole new map
(:func:`full_clusters`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hqcnbv.planners.geometry import dilate8, frontier_mask

__all__ = ["Cluster", "ClusterSet", "split_cells", "full_clusters"]

_EIGHT = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True, eq=False)
class Cluster:
    """One frontier cluster (a whole component, or a part of one after splitting).

    Attributes
    ----------
    rows, cols : ndarray of int
        Its cells, in row-major order (read-only).
    centroid : tuple of float
        Mean of the cell centres ``(x, y)`` [units].
    resolution : float
        Cell size [units/cell].
    """

    rows: NDArray[np.intp]
    cols: NDArray[np.intp]
    centroid: tuple[float, float]
    resolution: float
    component: int = field(default=-1, compare=False)

    @property
    def size(self) -> int:
        """Number of cells."""
        return int(self.rows.size)

    @property
    def length(self) -> float:
        """``size * resolution`` [units] (the frontier length of ``find_frontiers``)."""
        return self.size * self.resolution

    @property
    def extent(self) -> float:
        """Distance from the centroid to the furthest cell centre [units]."""
        dx = (self.cols + 0.5) * self.resolution - self.centroid[0]
        dy = (self.rows + 0.5) * self.resolution - self.centroid[1]
        return float(np.sqrt((dx * dx + dy * dy).max()))

    @property
    def key(self) -> tuple[int, int]:
        """``(row, col)`` of its first cell: the canonical order of clusters."""
        return (int(self.rows[0]), int(self.cols[0]))

    def cell_set(self) -> frozenset[tuple[int, int]]:
        """Its cells as a set of ``(row, col)``."""
        return frozenset(zip(self.rows.tolist(), self.cols.tolist(), strict=True))


def _make(rows: NDArray[np.intp], cols: NDArray[np.intp], res: float,
          component: int) -> Cluster:
    order = np.lexsort((cols, rows))
    rows, cols = rows[order].copy(), cols[order].copy()
    rows.setflags(write=False)
    cols.setflags(write=False)
    cx = float(((cols + 0.5) * res).mean())
    cy = float(((rows + 0.5) * res).mean())
    return Cluster(rows, cols, (cx, cy), res, component)


def split_cells(rows: NDArray[np.intp], cols: NDArray[np.intp], resolution: float,
                split_radius: float) -> list[tuple[NDArray[np.intp], NDArray[np.intp]]]:
    """The cells split recursively in two along the principal axis (at the centroid) until
    every part has all its cells within ``split_radius`` [units] of its own centroid.

    Returns
    -------
    list of (rows, cols)
        The parts, in the order of a depth-first split.
    """
    x = (cols + 0.5) * resolution
    y = (rows + 0.5) * resolution
    dx, dy = x - x.mean(), y - y.mean()
    if rows.size < 2 or float((dx * dx + dy * dy).max()) <= split_radius ** 2 + 1e-12:
        return [(rows, cols)]
    cov = np.array([[np.dot(dx, dx), np.dot(dx, dy)], [np.dot(dx, dy), np.dot(dy, dy)]])
    _, vecs = np.linalg.eigh(cov)
    axis = vecs[:, 1]
    side = dx * axis[0] + dy * axis[1] > 0.0
    if side.all() or not side.any():  # numerically degenerate: keep it whole
        return [(rows, cols)]
    return (split_cells(rows[~side], cols[~side], resolution, split_radius)
            + split_cells(rows[side], cols[side], resolution, split_radius))


def _components(mask: NDArray[np.bool_], r0: int, c0: int
                ) -> list[tuple[NDArray[np.intp], NDArray[np.intp]]]:
    """8-connected components of ``mask`` (a window whose corner is ``(r0, c0)``), in grid
    coordinates, in label order."""
    labels, n = ndimage.label(mask, structure=_EIGHT)
    if n == 0:
        return []
    groups = ndimage.value_indices(labels, ignore_value=0)
    return [(groups[k][0] + r0, groups[k][1] + c0) for k in range(1, n + 1)]


class ClusterSet:
    """The frontier clusters of a map, updated incrementally.

    Parameters
    ----------
    resolution : float
        Cell size [units/cell].
    split_radius : float
        See :func:`split_cells` [units].

    Attributes
    ----------
    clusters : dict of int to Cluster
        The clusters by id (ids are never reused within an episode).

    Notes
    -----
    The clusters are the frontier components of
    :func:`hqcnbv.planners.frontier_clusters.find_frontiers` (8-connected components of
    :func:`hqcnbv.planners.geometry.frontier_mask`, here of every size), each split along its
    principal axis until every cell lies within ``split_radius`` of its part's centroid (FUEL's
    cluster splitting: one viewpoint should see a whole cluster; :func:`split_cells`).
    """

    def __init__(self, resolution: float, split_radius: float):
        self.resolution = float(resolution)
        self.split_radius = float(split_radius)
        self.clusters: dict[int, Cluster] = {}
        self._mask: NDArray[np.bool_] | None = None
        self._owner: NDArray[np.int32] = np.zeros((0, 0), dtype=np.int32)  # component per cell
        self._parts: dict[int, list[int]] = {}  # component id -> cluster ids
        self._next_component = 0
        self._next_cluster = 0

    def ordered(self) -> list[tuple[int, Cluster]]:
        """``(id, cluster)`` in canonical order (by :attr:`Cluster.key`)."""
        return sorted(self.clusters.items(), key=lambda kv: kv[1].key)

    def update(self, m: NDArray[np.int8]) -> tuple[list[int], list[int]]:
        """Bring the clusters up to date with map ``m``.

        Returns
        -------
        added, removed : list of int
            Ids of the clusters made and dropped by this update.

        Notes
        -----
        *Incremental update.* The frontier mask of a cell depends on the cell and its
        4-neighbours, so a map change can only change the mask on the changed cells and their
        4-neighbours. A component of the old mask is still a component of the new mask if no cell
        of it, nor any 8-neighbour of one, changed mask: its cells are still frontier cells, and a
        new frontier cell joined to it would be such a neighbour. The update drops the other
        components and labels the remaining frontier cells (the new ones and what is left of the
        dropped components), which all lie in the bounding box of the dropped components and the
        mask change, inside that box only. The result equals labelling the whole new mask
        (:func:`full_clusters`), cluster for cluster.
        """
        mask = frontier_mask(m)
        if self._mask is None or self._mask.shape != mask.shape:
            dropped = list(self.clusters)
            self.clusters.clear()
            self._parts.clear()
            self._owner = np.full(mask.shape, -1, dtype=np.int32)
            self._mask = mask
            return self._add(_components(mask, 0, 0)), dropped
        change = mask ^ self._mask
        self._mask = mask
        if not change.any():
            return [], []
        near = dilate8(change)
        hit = np.unique(self._owner[near])
        removed: list[int] = []
        for comp in hit[hit >= 0].tolist():
            for cid in self._parts.pop(comp):
                removed.append(cid)
                c = self.clusters.pop(cid)
                self._owner[c.rows, c.cols] = -1
        rest = mask & (self._owner < 0)
        rr, cc = np.nonzero(rest)
        if rr.size == 0:
            return [], removed
        r0, r1, c0, c1 = int(rr.min()), int(rr.max()) + 1, int(cc.min()), int(cc.max()) + 1
        return self._add(_components(rest[r0:r1, c0:c1], r0, c0)), removed

    def _add(self, comps: list[tuple[NDArray[np.intp], NDArray[np.intp]]]) -> list[int]:
        added: list[int] = []
        for rows, cols in comps:
            comp = self._next_component
            self._next_component += 1
            self._owner[rows, cols] = comp
            ids = []
            for pr, pc in split_cells(rows, cols, self.resolution, self.split_radius):
                cid = self._next_cluster
                self._next_cluster += 1
                self.clusters[cid] = _make(pr, pc, self.resolution, comp)
                ids.append(cid)
            self._parts[comp] = ids
            added.extend(ids)
        return added


def full_clusters(m: NDArray[np.int8], resolution: float, split_radius: float) -> list[Cluster]:
    """Every cluster of ``m`` from scratch, in canonical order (the reference the incremental
    :class:`ClusterSet` equals)."""
    fresh = ClusterSet(resolution, split_radius)
    fresh.update(m)
    return [c for _, c in fresh.ordered()]
