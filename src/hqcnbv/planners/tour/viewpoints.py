"""Viewpoint candidates of a frontier cluster, by predicted gain: positions sampled on rings
around the cluster's centroid, as FUEL samples viewpoints in cylindrical coordinates around a
cluster's centre (:func:`cluster_viewpoints`), and the radius beyond which a map change cannot
change them (:func:`dependence_radius`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.tour.gainmemo import GainMemo
from hqcnbv.planners.tour.gains import position_gains
from hqcnbv.sensor.camera import Camera

__all__ = ["Viewpoints", "sample_cells", "cluster_viewpoints", "unknown_side",
           "dependence_radius"]


@dataclass(frozen=True, eq=False)
class Viewpoints:
    """The candidate positions of one cluster and their gain per heading.

    Attributes
    ----------
    rows, cols : ndarray of int, shape (n,)
        Cells of the positions (the robot stands on their centres).
    gains : ndarray of int64, shape (n, n_headings)
        Visible cells of the cluster's unknown side per heading; every position has a
        positive entry.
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
    ox, oy = _ring_offsets(tuple(float(r) for r in radii), int(n_angles))
    r_ = np.floor((centroid[1] + oy) / resolution).astype(np.intp)
    c_ = np.floor((centroid[0] + ox) / resolution).astype(np.intp)
    inside = (r_ >= 0) & (r_ < shape[0]) & (c_ >= 0) & (c_ < shape[1])
    r_, c_ = r_[inside], c_[inside]
    _, first = np.unique(r_ * shape[1] + c_, return_index=True)
    first.sort()
    return r_[first], c_[first]


@lru_cache(maxsize=16)
def _ring_offsets(radii: tuple[float, ...], n_angles: int
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(dx, dy)`` [units] of the ring samples of :func:`sample_cells`, in sampling order."""
    dx: list[float] = []
    dy: list[float] = []
    for r in radii:
        if r <= 0.0:
            dx.append(0.0)
            dy.append(0.0)
            continue
        for k in range(n_angles):
            a = 2.0 * math.pi * k / n_angles
            dx.append(r * math.cos(a))
            dy.append(r * math.sin(a))
    return np.array(dx), np.array(dy)


def cluster_viewpoints(m: NDArray[np.int8], trav: NDArray[np.bool_],
                       centroid: tuple[float, float], *, radii: tuple[float, ...],
                       n_angles: int, headings: NDArray[np.float64], camera: Camera,
                       resolution: float, blocking: NDArray[np.bool_],
                       cells: NDArray[np.bool_],
                       memo: GainMemo | None = None) -> Viewpoints:
    """The candidate viewpoints of the cluster with this centroid (Notes).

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
    blocking : ndarray of bool
        ``m == OCCUPIED``.
    cells : ndarray of bool
        The cells that count: the unknown cells (``gain="view"``) or the cluster's unknown
        side (:func:`unknown_side`).
    memo : GainMemo, optional
        Gains per position kept across clusters and maps (for ``gain="view"``, where they
        do not depend on the cluster); brought up to this map's ``blocking`` and ``cells``
        by its owner, it replaces the trace here.

    Notes
    -----
    Positions are sampled on rings around the cluster's centroid (``sample_radii`` [units],
    ``sample_angles`` per ring of positive radius, snapped to cell centres, duplicates dropped). A
    position is kept if the robot may stand there
    (:func:`hqcnbv.planners.geometry.traversable_mask`) and some heading, of ``n_headings`` evenly
    spaced ones, has a positive gain; its gains per heading are kept. The gain (option ``gain``)
    counts, with known occupied cells occluding and unknown ones not
    (:func:`hqcnbv.planners.gain.heading_gains`):

    - ``"view"`` (default): every unknown cell the view would see, the package's view gain (as
      the ``greedy`` planner scores views);
    - ``"side"``: only the cluster's *unknown side*, the unknown 4-neighbours of its cells
      (:func:`unknown_side`), in the manner of FUEL, whose gain is the number of the cluster's
      cells covered.

    *The two gains.* ``"view"`` predicts coverage better in open space, but also counts the
    unknown inside thick walls and behind undiscovered ones, and costs a full trace per position.
    ``"side"`` is local and cheap (a few cells traced) and counts what the view resolves of the
    cluster (a ray that reaches an unknown neighbour's centre observes it), but a view that
    resolves a wall-side frontier often adds no free cell. ``"view"`` is the default because it
    needed fewer views (``docs/paper-mapping.md``).
    """
    rows, cols = sample_cells(centroid, radii, n_angles, resolution, m.shape[:2])
    keep = trav[rows, cols]
    rows, cols = rows[keep], cols[keep]
    cells_rc = list(zip(rows.tolist(), cols.tolist(), strict=True))
    if memo is not None:
        known = dict(zip(cells_rc, memo.gains(cells_rc), strict=True))
    else:
        fresh = position_gains(blocking, cells, (cols + 0.5) * resolution,
                               (rows + 0.5) * resolution, np.asarray(headings, dtype=np.float64),
                               camera, resolution)
        known = dict(zip(cells_rc, fresh, strict=True))
    out_r: list[int] = []
    out_c: list[int] = []
    gains: list[NDArray[np.int64]] = []
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        g = known[(r, c)]
        if g.max(initial=0) > 0:
            out_r.append(r)
            out_c.append(c)
            gains.append(g)
    n_h = int(np.asarray(headings).size)
    return Viewpoints(np.array(out_r, dtype=np.intp), np.array(out_c, dtype=np.intp),
                      np.array(gains, dtype=np.int64).reshape(len(gains), n_h))


def unknown_side(unknown: NDArray[np.bool_], rows: NDArray[np.intp],
                 cols: NDArray[np.intp]) -> NDArray[np.bool_]:
    """The unknown cells 4-adjacent to the cells ``(rows, cols)``, as a mask like
    ``unknown``."""
    n_rows, n_cols = unknown.shape
    out = np.zeros(unknown.shape, dtype=bool)
    for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        r, c = rows + dr, cols + dc
        ok = (r >= 0) & (r < n_rows) & (c >= 0) & (c < n_cols)
        out[r[ok], c[ok]] = True
    return out & unknown


def dependence_radius(radii: tuple[float, ...], extent: float, motion: MotionModel,
                      camera: Camera | None = None) -> float:
    """Distance from a centroid [units] beyond which a map change cannot change the
    candidates of a cluster whose furthest cell is ``extent`` [units] from it (Notes),
    with a margin of two cells; with ``camera``, for the gain that counts every
    unknown cell within the camera's range (``gain="view"``).

    Notes
    -----
    *Locality.* The candidates of a cluster depend only on its cells and on the map within this
    radius of its centroid: the positions lie within ``max(sample_radii)`` (plus half a cell of
    snapping) of it, standing depends on the cells within the clearance radius of a position, and
    the traced cells lie within the camera's range of a position (``"view"``) or within ``extent``
    (the furthest cell) plus a cell of the centroid (``"side"``). A map change further away cannot
    change them, which is what lets :class:`hqcnbv.planners.tour.info.FrontierInfo` redo only the
    clusters near a change.
    """
    res = motion.resolution
    reach = max(radii) + 0.5 * math.sqrt(2.0) * res
    if camera is not None:
        return reach + max(camera.range, motion.radius) + 2.0 * res
    return max(reach + motion.radius, extent + res) + 2.0 * res
