"""The frontier information structure: clusters and their viewpoint candidates, updated
incrementally (FUEL's "frontier information structure", in 2D).

Notes
-----
After a view, :meth:`FrontierInfo.update` redoes the clusters the map change touched
(:class:`hqcnbv.planners.tour.clusters.ClusterSet`) and the candidates of new clusters and of
kept clusters with a changed cell within
:func:`~hqcnbv.planners.tour.viewpoints.dependence_radius` of their centroid (the sampling
radius, or the cluster's extent, plus a margin); other clusters'
candidates cannot have changed. With ``gain="view"`` the gains of a position do not depend on
the cluster, so they are kept per position (and shared between clusters) until a cell within
the camera's range of it changes. The structure therefore equals one built from scratch on the
same map (:func:`full_info`), which the tests check along real episodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.gain import even_headings
from hqcnbv.planners.geometry import dilate8, traversable_mask
from hqcnbv.planners.tour.clusters import Cluster, ClusterSet
from hqcnbv.planners.tour.options import TourOptions
from hqcnbv.planners.tour.viewpoints import (
    Viewpoints,
    cluster_viewpoints,
    dependence_radius,
    unknown_side,
)
from hqcnbv.world.grid import OCCUPIED, UNKNOWN

__all__ = ["FrontierInfo", "UpdateStats", "full_info"]


@dataclass(frozen=True)
class UpdateStats:
    """What one update redid.

    Attributes
    ----------
    n_clusters : int
        Clusters after the update.
    added, removed : tuple of int
        Ids of the clusters made and dropped.
    refreshed : tuple of int
        Ids of kept clusters whose candidates were recomputed (a change within their
        dependence radius).
    """

    n_clusters: int
    added: tuple[int, ...] = ()
    removed: tuple[int, ...] = ()
    refreshed: tuple[int, ...] = ()

    @property
    def n_recomputed(self) -> int:
        """Clusters whose candidates were computed by this update."""
        return len(self.added) + len(self.refreshed)


class FrontierInfo:
    """Frontier clusters with their viewpoint candidates, kept up to date map by map.

    Parameters
    ----------
    context : PlanningContext
        The episode's static facts (resolution, camera, motion rules).
    options : TourOptions
        Gives ``split_radius``, ``sample_radii``, ``sample_angles`` and ``n_headings``.
    """

    def __init__(self, context: PlanningContext, options: TourOptions):
        self.context = context
        self.options = options
        self.headings = even_headings(options.n_headings)
        self._clusters = ClusterSet(context.resolution, options.split_radius)
        self._views: dict[int, Viewpoints] = {}
        self._map: NDArray[np.int8] | None = None
        # gain="view": gains per position, kept while the map within range is unchanged
        self._memo: dict[tuple[int, int], NDArray[np.int64]] = {}

    def entries(self) -> list[tuple[int, Cluster, Viewpoints]]:
        """Every cluster with its id and candidates, in canonical order."""
        return [(cid, c, self._views[cid]) for cid, c in self._clusters.ordered()]

    def update(self, m: NDArray[np.int8]) -> UpdateStats:
        """Bring the structure up to date with map ``m`` (see the module notes)."""
        first = self._map is None or self._map.shape != m.shape
        changed = None if first else np.argwhere(m != self._map)
        self._map = np.array(m, copy=True)
        if changed is not None and changed.shape[0] == 0:
            return UpdateStats(len(self._views))
        self._forget_gains(m, changed)
        added, removed = self._clusters.update(m)
        for cid in removed:
            self._views.pop(cid, None)
        todo = list(added)
        refreshed: list[int] = []
        if changed is not None:
            res = self.context.resolution
            cy = (changed[:, 0] + 0.5) * res
            cx = (changed[:, 1] + 0.5) * res
            fresh = set(added)
            view = self.options.gain == "view"
            for cid, c in self._clusters.ordered():
                if cid in fresh:
                    continue
                r = dependence_radius(self.options.sample_radii, c.extent, self.context.motion,
                                      self.context.camera if view else None)
                dx, dy = cx - c.centroid[0], cy - c.centroid[1]
                if float((dx * dx + dy * dy).min()) <= r * r:
                    todo.append(cid)
                    refreshed.append(cid)
        if todo:
            self._compute(m, todo)
        return UpdateStats(len(self._views), tuple(added), tuple(removed), tuple(refreshed))

    def _forget_gains(self, m: NDArray[np.int8], changed: NDArray[np.intp] | None) -> None:
        """Drop the kept gains of positions with a changed cell within the camera's range
        plus a cell: a ray to a cell centre within range crosses only cells whose centre is
        within range plus half a cell diagonal, so only those can have changed (one cell more
        with ``wall_prior``, whose blocking cells extend the known occupied ones by a cell)."""
        if changed is None or not self._memo:
            self._memo.clear()
            return
        mask = np.ones(m.shape, dtype=bool)
        mask[changed[:, 0], changed[:, 1]] = False
        near = ndimage.distance_transform_edt(mask) * self.context.resolution
        cells = 2.0 if self.options.wall_prior else 1.0
        reach = self.context.camera.range + cells * self.context.resolution
        for cell in [k for k in self._memo if near[k] <= reach]:
            del self._memo[cell]

    def _compute(self, m: NDArray[np.int8], ids: list[int]) -> None:
        ctx, o = self.context, self.options
        trav = traversable_mask(m, ctx.motion)
        blocking, unknown = m == OCCUPIED, m == UNKNOWN
        if o.wall_prior:
            # an unknown cell beside a known occupied one is taken to stop rays: walls seen at
            # a grazing angle leave their continuation unobserved, and the gain model would
            # otherwise see through it into the wall, from every pose along it
            blocking = blocking | (unknown & dilate8(blocking))
        for cid in ids:
            c = self._clusters.clusters[cid]
            self._views[cid] = cluster_viewpoints(
                m, trav, c.centroid, radii=o.sample_radii, n_angles=o.sample_angles,
                headings=self.headings, camera=ctx.camera, resolution=ctx.resolution,
                blocking=blocking,
                cells=unknown if o.gain == "view" else unknown_side(unknown, c.rows, c.cols),
                memo=self._memo if o.gain == "view" else None)


def full_info(m: NDArray[np.int8], context: PlanningContext,
              options: TourOptions) -> list[tuple[Cluster, Viewpoints]]:
    """The structure of ``m`` built from scratch (the reference for the incremental one):
    every cluster with its candidates, in canonical order."""
    fresh = FrontierInfo(context, options)
    fresh.update(m)
    return [(c, v) for _, c, v in fresh.entries()]
