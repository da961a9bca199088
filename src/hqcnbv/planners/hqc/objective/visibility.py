"""Visible unknown cells of candidate positions: the exact cache across steps
(:class:`VisibilityCache`) and the gains at every heading (:func:`view_gains_at`), with the cells
a planner has learnt not to see from a direction left out (``shadow``, :func:`shadow_bin`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import Point
from hqcnbv.planners.gain import visible_unknown, wedge_sums
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["VisibilityCache", "shadow_bin", "view_gains_at", "unshadowed"]


class VisibilityCache:
    """Each position's 360-degree visible unknown cells, reused across steps while exact.

    Parameters
    ----------
    max_entries : int
        Positions kept (the least recently used go first).

    Notes
    -----
    Known cells never change (a view only turns unknown cells known), so from one map to a
    later one the unknown cells only shrink and the occluders (known-occupied cells) only
    grow. A cell's line of sight depends only on the occluders its segment meets, all within
    ``range + resolution`` of the position; while no cell within that distance has become
    occupied, the visible unknown cells now are the cached ones that are still unknown; when
    some has, only those cells can still be visible, so only they are traced again. A map that
    is not such a successor of the previous one (a known cell changed, another shape) clears
    the cache.
    """

    def __init__(self, max_entries: int = 1024):
        self.max_entries = int(max_entries)
        self._map: NDArray[np.int8] | None = None
        self._entries: dict[Point, tuple[NDArray[np.intp], NDArray[np.intp], int]] = {}
        self._batches: list[tuple[int, NDArray[np.float64], NDArray[np.float64]]] = []
        self._stamp = 0
        self.hits = 0
        self.updates = 0
        self.misses = 0

    def clear(self) -> None:
        """Forget everything (a new episode)."""
        self._map = None
        self._entries.clear()
        self._batches.clear()
        self._stamp = 0

    def update(self, m: NDArray[np.int8], resolution: float) -> None:
        """Take the map of a new step: note the newly occupied cells, or clear the cache if
        ``m`` is not a successor of the previous map."""
        prev = self._map
        if prev is not None and (prev.shape != m.shape or bool(
                np.any((prev != UNKNOWN) & (m != prev)))):
            self.clear()
            prev = None
        if prev is not None:
            rows, cols = np.nonzero((m == OCCUPIED) & (prev != OCCUPIED))
            if rows.size:
                self._stamp += 1
                self._batches.append((self._stamp,
                                      np.asarray((cols + 0.5) * resolution, dtype=np.float64),
                                      np.asarray((rows + 0.5) * resolution, dtype=np.float64)))
        self._map = np.array(m, copy=True)

    def _valid(self, x: float, y: float, stamp: int, reach: float) -> bool:
        for s, bx, by in reversed(self._batches):
            if s <= stamp:
                break
            if bool(np.any((bx - x) ** 2 + (by - y) ** 2 <= reach * reach)):
                return False
        return True

    def visible(self, m: NDArray[np.int8], x: float, y: float, camera: Camera,
                resolution: float, *, blocking: NDArray[np.bool_],
                unknown: NDArray[np.bool_]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """The unknown cells a 360-degree camera of ``camera.range`` sees from ``(x, y)``
        (:func:`~hqcnbv.planners.gain.visible_unknown`), from the cache when exact."""
        key = (x, y)
        hit = self._entries.pop(key, None)
        among = unknown
        if hit is not None:
            rows, cols = hit[0], hit[1]
            keep = unknown[rows, cols]
            rows, cols = rows[keep], cols[keep]
            if self._valid(x, y, hit[2], camera.range + resolution):
                self.hits += 1
                self._store(key, rows, cols)
                return rows, cols
            # new occluders nearby: only the cells still visible can stay visible
            among = np.zeros_like(unknown)
            among[rows, cols] = True
            self.updates += 1
        else:
            self.misses += 1
        full = Camera(fov=2.0 * math.pi, range=camera.range)
        rows, cols = visible_unknown(m, Pose(x, y, 0.0), full, resolution, blocking=blocking,
                                     unknown=among)
        self._store(key, rows, cols)
        return rows, cols

    def _store(self, key: Point, rows: NDArray[np.intp], cols: NDArray[np.intp]) -> None:
        self._entries[key] = (rows, cols, self._stamp)
        while len(self._entries) > self.max_entries:
            self._entries.pop(next(iter(self._entries)))


def shadow_bin(dx: NDArray[np.floating[Any]], dy: NDArray[np.floating[Any]],
               n_bins: int) -> NDArray[np.intp]:
    """Direction bin of the offsets ``(dx, dy)`` from a cell to a viewer: ``n_bins`` equal
    sectors of the bearing ``atan2(dy, dx)``, bin 0 starting at ``-pi``."""
    b = np.floor((np.arctan2(dy, dx) + math.pi) / (2.0 * math.pi / n_bins)).astype(np.intp)
    return np.asarray(b % n_bins, dtype=np.intp)


def view_gains_at(m: NDArray[np.int8], x: float, y: float, headings: NDArray[np.float64],
                  camera: Camera, resolution: float, *, blocking: NDArray[np.bool_],
                  unknown: NDArray[np.bool_], cache: VisibilityCache | None = None,
                  shadow: NDArray[np.bool_] | None = None) -> NDArray[np.int64]:
    """Unknown cells seen at each heading from ``(x, y)``, equal to
    :func:`hqcnbv.planners.gain.heading_gains` (one 360-degree trace of the unknown cells by
    the sensor's exact traversal through the known map, split into the camera's wedges;
    through ``cache`` when given).

    ``shadow``, shape ``(n_bins, n_rows, n_cols)``: a cell ``c`` with ``shadow[k, c]`` is not
    counted from a viewer in direction bin ``k`` of it (:func:`shadow_bin`)."""
    if cache is None:
        full = Camera(fov=2.0 * math.pi, range=camera.range)
        rows, cols = visible_unknown(m, Pose(x, y, 0.0), full, resolution, blocking=blocking,
                                     unknown=unknown)
    else:
        rows, cols = cache.visible(m, x, y, camera, resolution, blocking=blocking,
                                   unknown=unknown)
    rows, cols = unshadowed(rows, cols, x, y, resolution, shadow)
    dx = (cols + 0.5) * resolution - x
    dy = (rows + 0.5) * resolution - y
    return np.asarray(wedge_sums(dx, dy, headings, camera), dtype=np.int64)


def unshadowed(rows: NDArray[np.intp], cols: NDArray[np.intp], x: float, y: float,
               resolution: float, shadow: NDArray[np.bool_] | None
               ) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """The cells ``(rows, cols)`` still counted from a viewer at ``(x, y)`` [units]: those
    without ``shadow`` in the viewer's direction bin (all of them when ``shadow`` is None)."""
    if shadow is None or not rows.size:
        return rows, cols
    dx = x - (cols + 0.5) * resolution
    dy = y - (rows + 0.5) * resolution
    keep = ~shadow[shadow_bin(dx, dy, shadow.shape[0]), rows, cols]
    return rows[keep], cols[keep]
