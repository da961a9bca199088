"""Viewpoint candidates of a frontier cluster, by predicted gain.

As FUEL samples viewpoints in cylindrical coordinates around a cluster's centre, positions
are sampled on rings around the cluster's centroid (``sample_radii`` [units], ``sample_angles``
per ring of positive radius, snapped to cell centres, duplicates dropped). A position is kept
if the robot may stand there (:func:`hqcnbv.planners.geometry.traversable_mask`) and some
heading, of ``n_headings`` evenly spaced ones, sees an unknown cell; its gains per heading
(:func:`hqcnbv.planners.gain.heading_gains`, the number of visible unknown cells) are kept.

Notes
-----
*Locality.* The candidates of a cluster depend only on its centroid and on the map within
:func:`dependence_radius` of that centroid: the positions lie within ``max(sample_radii)``
(plus half a cell of snapping) of it, standing depends on the cells within the clearance
radius of a position, and gain on the cells within the camera's range. A map change further
away cannot change them, which is what lets :class:`hqcnbv.planners.tour.info.FrontierInfo`
redo only the clusters near a change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.gain import heading_gains
from hqcnbv.sensor.camera import Camera

__all__ = ["Viewpoints", "sample_cells", "cluster_viewpoints", "dependence_radius"]


@dataclass(frozen=True, eq=False)
class Viewpoints:
    """The candidate positions of one cluster and their gain per heading.

    Attributes
    ----------
    rows, cols : ndarray of int, shape (n,)
        Cells of the positions (the robot stands on their centres).
    gains : ndarray of int64, shape (n, n_headings)
        Visible unknown cells per heading; every position has a positive entry.
    """

    rows: NDArray[np.intp]
    cols: NDArray[np.intp]
    gains: NDArray[np.int64]

    @property
    def n(self) -> int:
        """Number of positions."""
        return int(self.rows.size)

    def equals(self, other: Viewpoints) -> bool:
        """Same positions, in the same order, with the same gains."""
        return (np.array_equal(self.rows, other.rows) and np.array_equal(self.cols, other.cols)
                and np.array_equal(self.gains, other.gains))


def sample_cells(centroid: tuple[float, float], radii: tuple[float, ...], n_angles: int,
                 resolution: float, shape: tuple[int, int]) -> tuple[NDArray[np.intp],
                                                                    NDArray[np.intp]]:
    """Cells of the ring samples around ``centroid`` inside the grid, first occurrence first.

    Ring ``r > 0`` has ``n_angles`` points at bearings ``2 pi k / n_angles``; ``r = 0`` is the
    centroid itself.
    """
    pts: list[tuple[float, float]] = []
    for r in radii:
        if r <= 0.0:
            pts.append(centroid)
            continue
        for k in range(n_angles):
            a = 2.0 * math.pi * k / n_angles
            pts.append((centroid[0] + r * math.cos(a), centroid[1] + r * math.sin(a)))
    seen: set[tuple[int, int]] = set()
    rows: list[int] = []
    cols: list[int] = []
    for x, y in pts:
        r_, c_ = int(math.floor(y / resolution)), int(math.floor(x / resolution))
        if not (0 <= r_ < shape[0] and 0 <= c_ < shape[1]) or (r_, c_) in seen:
            continue
        seen.add((r_, c_))
        rows.append(r_)
        cols.append(c_)
    return np.array(rows, dtype=np.intp), np.array(cols, dtype=np.intp)


def cluster_viewpoints(m: NDArray[np.int8], trav: NDArray[np.bool_],
                       centroid: tuple[float, float], *, radii: tuple[float, ...],
                       n_angles: int, headings: NDArray[np.float64], camera: Camera,
                       resolution: float, blocking: NDArray[np.bool_],
                       unknown: NDArray[np.bool_]) -> Viewpoints:
    """The candidate viewpoints of the cluster with this centroid (see the module notes).

    Parameters
    ----------
    m : ndarray of int8
        The robot's map.
    trav : ndarray of bool
        Its traversable cells.
    centroid : (x, y)
        The cluster's centroid [units].
    radii, n_angles
        The sampling rings (:func:`sample_cells`).
    headings : ndarray of float
        Headings tried [rad].
    camera : Camera
        The robot's camera.
    resolution : float
        Cell size [units/cell].
    blocking, unknown : ndarray of bool
        ``m == OCCUPIED`` and ``m == UNKNOWN``.
    """
    rows, cols = sample_cells(centroid, radii, n_angles, resolution, m.shape[:2])
    keep = trav[rows, cols]
    rows, cols = rows[keep], cols[keep]
    out_r: list[int] = []
    out_c: list[int] = []
    gains: list[NDArray[np.int64]] = []
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        g = heading_gains(m, (c + 0.5) * resolution, (r + 0.5) * resolution, headings, camera,
                          resolution, blocking=blocking, unknown=unknown)
        if g.max(initial=0) > 0:
            out_r.append(r)
            out_c.append(c)
            gains.append(np.asarray(g, dtype=np.int64))
    n_h = int(np.asarray(headings).size)
    return Viewpoints(np.array(out_r, dtype=np.intp), np.array(out_c, dtype=np.intp),
                      np.array(gains, dtype=np.int64).reshape(len(gains), n_h))


def dependence_radius(radii: tuple[float, ...], camera: Camera, motion: MotionModel) -> float:
    """Distance from a centroid [units] beyond which a map change cannot change its
    candidates (see the module notes), with a margin of two cells."""
    res = motion.resolution
    return max(radii) + 0.5 * math.sqrt(2.0) * res + max(camera.range, motion.radius) + 2.0 * res
