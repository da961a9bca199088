"""The frontier information structure: clusters and their viewpoint candidates, updated
incrementally (FUEL's "frontier information structure", in 2D); it equals one built from
scratch on the same map (:func:`full_info`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.gain import even_headings
from hqcnbv.planners.geometry import dilate8, traversable_mask
from hqcnbv.planners.tour.clusters import Cluster, ClusterSet
from hqcnbv.planners.tour.gainmemo import GainMemo
from hqcnbv.planners.tour.options import TourOptions
from hqcnbv.planners.tour.viewpoints import (
    Viewpoints,
    cluster_viewpoints,
    dependence_radius,
    sample_cells,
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
        self._uncounted: NDArray[np.bool_] = np.zeros((0, 0), dtype=bool)
        # gain="view": gains per position, kept across clusters and maps
        self._memo = GainMemo(context.camera, context.resolution, self.headings)

    def entries(self) -> list[tuple[int, Cluster, Viewpoints]]:
        """Every cluster with its id and candidates, in canonical order."""
        return [(cid, c, self._views[cid]) for cid, c in self._clusters.ordered()]

    def update(self, m: NDArray[np.int8],
               uncounted: NDArray[np.bool_] | None = None) -> UpdateStats:
        """Bring the structure up to date with map ``m`` (Notes).

        Parameters
        ----------
        m : ndarray of int8
            The robot's map.
        uncounted : ndarray of bool, optional
            Unknown cells that do not count in the gain (the planner's unseen cells); a
            change of it counts as a change of the map.

        Notes
        -----
        After a view, the update redoes the clusters the map change touched
        (:class:`hqcnbv.planners.tour.clusters.ClusterSet`) and the candidates of new clusters and
        of kept clusters with a changed cell within
        :func:`~hqcnbv.planners.tour.viewpoints.dependence_radius` of their centroid (the sampling
        radius, or the cluster's extent, plus a margin); other clusters' candidates cannot have
        changed. With ``gain="view"`` the gains of a position do not depend on the cluster, so they
        are kept per position, shared between clusters, and brought up to each new map from the
        cells the position saw (:class:`~hqcnbv.planners.tour.gainmemo.GainMemo`). The structure
        therefore equals one built from scratch on the same map (:func:`full_info`), which the tests
        check along real episodes.
        """
        first = self._map is None or self._map.shape != m.shape
        skip = np.zeros(m.shape, dtype=bool) if uncounted is None else np.asarray(uncounted)
        changed = (None if first else
                   np.argwhere((m != self._map) | (skip != self._uncounted)))
        self._map = np.array(m, copy=True)
        self._uncounted = np.array(skip, copy=True)
        if changed is not None and changed.shape[0] == 0:
            return UpdateStats(len(self._views))
        blocking, counted = self._gain_cells(m)
        if self.options.gain == "view":
            self._memo.update(blocking, counted)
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
            self._compute(m, todo, blocking, counted)
        return UpdateStats(len(self._views), tuple(added), tuple(removed), tuple(refreshed))

    def _gain_cells(self, m: NDArray[np.int8]) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """The gain model's blocking cells and the cells that count, on map ``m``."""
        blocking, unknown = m == OCCUPIED, m == UNKNOWN
        if self.options.wall_prior:
            # an unknown cell beside a known occupied one is taken to stop rays: walls seen at
            # a grazing angle leave their continuation unobserved, and the gain model would
            # otherwise see through it into the wall, from every pose along it
            blocking = blocking | (unknown & dilate8(blocking))
        return blocking, unknown & ~self._uncounted

    def _compute(self, m: NDArray[np.int8], ids: list[int], blocking: NDArray[np.bool_],
                 counted: NDArray[np.bool_]) -> None:
        ctx, o = self.context, self.options
        trav = traversable_mask(m, ctx.motion)
        if o.gain == "view":  # every position at once: one batch of traces for the step
            cells: list[tuple[int, int]] = []
            for cid in ids:
                rows, cols = sample_cells(self._clusters.clusters[cid].centroid, o.sample_radii,
                                          o.sample_angles, ctx.resolution, m.shape[:2])
                keep = trav[rows, cols]
                cells.extend(zip(rows[keep].tolist(), cols[keep].tolist(), strict=True))
            self._memo.gains(cells)
        for cid in ids:
            c = self._clusters.clusters[cid]
            self._views[cid] = cluster_viewpoints(
                m, trav, c.centroid, radii=o.sample_radii, n_angles=o.sample_angles,
                headings=self.headings, camera=ctx.camera, resolution=ctx.resolution,
                blocking=blocking,
                cells=counted if o.gain == "view" else unknown_side(counted, c.rows, c.cols),
                memo=self._memo if o.gain == "view" else None)


def full_info(m: NDArray[np.int8], context: PlanningContext, options: TourOptions,
              uncounted: NDArray[np.bool_] | None = None) -> list[tuple[Cluster, Viewpoints]]:
    """The structure of ``m`` (with these ``uncounted`` cells) built from scratch (the
    reference for the incremental one): every cluster with its candidates, in canonical
    order."""
    fresh = FrontierInfo(context, options)
    fresh.update(m, uncounted)
    return [(c, v) for _, c, v in fresh.entries()]
