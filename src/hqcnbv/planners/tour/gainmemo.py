"""View gains per position kept across maps, updated from each position's visible cells: with
``gain="view"`` the frontier information structure needs the gains of some tens of positions
per step, most sampled before, and re-checking the cells a position saw costs far less than
tracing it afresh (most of them have just been observed and stop counting).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hqcnbv.foundation.jit import jit
from hqcnbv.planners.tour.gains import count_in_wedges
from hqcnbv.sensor.camera import Camera
from hqcnbv.sensor.sightline import clear_mask, disc_cells

__all__ = ["GainMemo"]

_TWO_PI = 2.0 * math.pi
Cell = tuple[int, int]


@jit()
def _visible(blocking: NDArray[np.bool_], among: NDArray[np.bool_], xs: NDArray[np.float64],
             ys: NDArray[np.float64], reach: float, resolution: float
             ) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp]]:
    """The visible cells of every position, concatenated, and each position's count."""
    counts = np.zeros(xs.size, dtype=np.intp)
    parts_r = []
    parts_c = []
    total = 0
    for p in range(xs.size):
        rows, cols = disc_cells(among, xs[p], ys[p], reach, resolution)
        ok = clear_mask(blocking, xs[p] / resolution, ys[p] / resolution, rows, cols)
        parts_r.append(rows[ok])
        parts_c.append(cols[ok])
        counts[p] = parts_r[p].size
        total += counts[p]
    out_r = np.empty(total, dtype=np.intp)
    out_c = np.empty(total, dtype=np.intp)
    at = 0
    for p in range(xs.size):
        k = counts[p]
        out_r[at:at + k] = parts_r[p]
        out_c[at:at + k] = parts_c[p]
        at += k
    return out_r, out_c, counts


@jit()
def _wedges(rows: NDArray[np.intp], cols: NDArray[np.intp], counts: NDArray[np.intp],
            xs: NDArray[np.float64], ys: NDArray[np.float64], resolution: float,
            headings: NDArray[np.float64], half: float, whole: bool) -> NDArray[np.int64]:
    """Per position and heading, its visible cells inside the heading's wedge (the camera's
    own test, as :func:`hqcnbv.planners.tour.gains.position_gains`)."""
    n_h = headings.size
    out = np.zeros((xs.size, n_h), dtype=np.int64)
    at = 0
    for p in range(xs.size):
        x, y = xs[p], ys[p]
        for i in range(at, at + counts[p]):
            count_in_wedges(out, p, (cols[i] + 0.5) * resolution - x,
                            (rows[i] + 0.5) * resolution - y, headings, half, whole)
        at += counts[p]
    return out


_BINS = 1024  # bearing bins of the shadow test
_IDLE = 20  # updates after which a position not asked for is forgotten


@jit()
def _shadowed(grown_r: NDArray[np.intp], grown_c: NDArray[np.intp], px: float, py: float,
              reach: float) -> NDArray[np.float64]:
    """Per bearing bin, the least distance [cells] from ``(px, py)`` [cells] of a grown
    blocking cell whose square's bearings meet the bin (one bin of margin either side);
    ``inf`` where none does."""
    width = _TWO_PI / _BINS
    near = np.full(_BINS, np.inf)
    for g in range(grown_r.size):
        r0, c0 = float(grown_r[g]), float(grown_c[g])
        cx, cy = c0 + 0.5 - px, r0 + 0.5 - py
        if cx * cx + cy * cy > (reach + 1.0) * (reach + 1.0):
            continue
        qx = min(max(px, c0), c0 + 1.0) - px
        qy = min(max(py, r0), r0 + 1.0) - py
        dmin = math.sqrt(qx * qx + qy * qy)
        if dmin < 1e-6:  # the camera touches the square: everything behind it may be hidden
            near[:] = 0.0
            return near
        a0 = math.atan2(cy, cx)
        lo, hi = 0.0, 0.0
        for kx in range(2):
            for ky in range(2):
                a = math.atan2(r0 + ky - py, c0 + kx - px) - a0
                a = (a + math.pi) % _TWO_PI - math.pi
                lo, hi = min(lo, a), max(hi, a)
        k0 = int(math.floor((a0 + lo + math.pi) / width)) - 1
        k1 = int(math.floor((a0 + hi + math.pi) / width)) + 1
        for k in range(k0, k1 + 1):
            kk = k % _BINS
            near[kk] = min(near[kk], dmin)
    return near


@jit()
def _restrict(blocking: NDArray[np.bool_], among: NDArray[np.bool_], rows: NDArray[np.intp],
              cols: NDArray[np.intp], counts: NDArray[np.intp], xs: NDArray[np.float64],
              ys: NDArray[np.float64], grown_r: NDArray[np.intp], grown_c: NDArray[np.intp],
              reach: float, resolution: float
              ) -> tuple[NDArray[np.bool_], NDArray[np.intp]]:
    """Which visible cells stay visible, and how many per position: those still in
    ``among`` and still clear, where only a cell in the shadow of a grown blocking cell (its
    bearing within that cell's, and further) is traced again: a line of sight through a
    square's interior has a bearing among the square's and ends beyond its nearest point."""
    keep = np.empty(rows.size, dtype=np.bool_)
    kept = np.zeros(counts.size, dtype=np.intp)
    width = _TWO_PI / _BINS
    at = 0
    for p in range(xs.size):
        k = counts[p]
        for i in range(at, at + k):
            keep[i] = among[rows[i], cols[i]]
        if grown_r.size > 0 and k > 0:
            px, py = xs[p] / resolution, ys[p] / resolution
            near = _shadowed(grown_r, grown_c, px, py, reach / resolution)
            sel = np.empty(k, dtype=np.intp)
            n = 0
            for i in range(at, at + k):
                if not keep[i]:
                    continue
                dx, dy = cols[i] + 0.5 - px, rows[i] + 0.5 - py
                b = int(math.floor((math.atan2(dy, dx) + math.pi) / width)) % _BINS
                if near[b] < math.sqrt(dx * dx + dy * dy):
                    sel[n] = i
                    n += 1
            sel = sel[:n]
            ok = clear_mask(blocking, px, py, rows[sel], cols[sel])
            for j in range(n):
                keep[sel[j]] = ok[j]
        for i in range(at, at + k):
            if keep[i]:
                kept[p] += 1
        at += k
    return keep, kept


class GainMemo:
    """Gains per position (cell centre) and heading, with the visible set behind each.

    Parameters
    ----------
    camera : Camera
        Its ``fov`` [rad] and ``range`` [units].
    resolution : float
        Cell size [units/cell].
    headings : ndarray of float
        Headings [rad].
    """

    def __init__(self, camera: Camera, resolution: float, headings: NDArray[np.float64]):
        self.camera = camera
        self.resolution = float(resolution)
        self.headings = np.ascontiguousarray(headings, dtype=np.float64)
        self._whole = bool(camera.fov >= _TWO_PI - 1e-12)
        self._half = camera.fov / 2.0 + 1e-12
        self._gains: dict[Cell, NDArray[np.int64]] = {}
        self._seen: dict[Cell, tuple[NDArray[np.intp], NDArray[np.intp]]] = {}
        # out of date: the version of the map its data hold on (blocking cells in _snaps)
        self._stale: dict[Cell, int] = {}
        self._snaps: dict[int, NDArray[np.bool_]] = {}
        self._version = 0
        self._asked: dict[Cell, int] = {}  # the version of the map a position was last asked on
        self._blocking: NDArray[np.bool_] | None = None
        self._among: NDArray[np.bool_] | None = None

    def __len__(self) -> int:
        return len(self._gains)

    def clear(self) -> None:
        """Forget every position."""
        self._gains.clear()
        self._seen.clear()
        self._stale.clear()
        self._asked.clear()

    def _centres(self, cells: list[Cell]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        res = self.resolution
        return (np.array([(c + 0.5) * res for _, c in cells], dtype=np.float64),
                np.array([(r + 0.5) * res for r, _ in cells], dtype=np.float64))

    def update(self, blocking: NDArray[np.bool_], among: NDArray[np.bool_]) -> None:
        """Move to the map whose blocking and counted cells these are: positions near a change
        are marked stale, and brought up to date when next asked for.

        Notes
        -----
        A position's gain per heading is the wedge count
        (:func:`hqcnbv.planners.tour.gains.position_gains`) of its *visible set*: the counted cells
        within range with a clear line of sight, where only blocking cells stop rays. If from one
        map to the next the blocking cells only grow and the counted cells only shrink (a map that
        only learns, with the default gain model), a clear line of sight stays clear only if it was
        clear, so the new visible set is the old one restricted to the cells still counted and still
        clear: ``V' = V & counted' & clear(blocking')``. Only positions with a changed cell within
        the camera's range plus a cell are touched (a ray to a cell within range crosses only cells
        within range plus half a cell diagonal), and lines of sight are re-traced only for positions
        with a new blocking cell that near. The result equals a fresh trace on the new map (tested).
        Otherwise (a cell stops blocking, as with the wall prior when an unknown cell beside a wall
        is observed free, or a cell starts counting), the positions near a change are dropped and
        traced afresh when next asked for, as is a position not asked for in 20 updates (bounded
        memory).
        """
        old_b, old_a = self._blocking, self._among
        self._blocking = np.array(blocking, dtype=bool, copy=True)
        self._among = np.array(among, dtype=bool, copy=True)
        self._version += 1
        if old_b is None or old_a is None or old_b.shape != blocking.shape:
            self.clear()
        if not self._gains:
            self._snaps = {self._version: self._blocking}
            return
        assert old_b is not None and old_a is not None
        for cell in [c for c, v in self._asked.items() if self._version - v > _IDLE]:
            self._forget(cell)  # bounded memory; traced afresh if ever asked for again
        changed = (old_b != self._blocking) | (old_a != self._among)
        if changed.any():
            reach = self.camera.range + self.resolution
            cells = list(self._gains)
            rr = np.array([c[0] for c in cells], dtype=np.intp)
            cc = np.array([c[1] for c in cells], dtype=np.intp)
            dist = ndimage.distance_transform_edt(~changed)[rr, cc] * self.resolution
            near = [cells[k] for k in np.flatnonzero(dist <= reach).tolist()]
            if bool((old_b & ~self._blocking).any() or (self._among & ~old_a).any()):
                for cell in near:  # not monotone: traced afresh when asked for
                    self._forget(cell)
            else:
                for cell in near:  # its data hold on the previous map
                    self._stale.setdefault(cell, self._version - 1)
        kept = set(self._stale.values())
        self._snaps = {v: b for v, b in self._snaps.items() if v in kept}
        self._snaps[self._version] = self._blocking

    def _forget(self, cell: Cell) -> None:
        del self._gains[cell]
        del self._seen[cell]
        del self._asked[cell]
        self._stale.pop(cell, None)

    def _refresh(self, cells: list[Cell]) -> None:
        """Restrict the visible sets of these stale positions to the current map, grouped
        by the map their data hold on."""
        assert self._blocking is not None and self._among is not None
        groups: dict[int, list[Cell]] = {}
        for c in cells:
            groups.setdefault(self._stale.pop(c), []).append(c)
        for version, group in groups.items():
            gr, gc = np.nonzero(self._blocking & ~self._snaps[version])
            vr = [self._seen[c][0] for c in group]
            vc = [self._seen[c][1] for c in group]
            counts = np.array([v.size for v in vr], dtype=np.intp)
            rows, cols = np.concatenate(vr), np.concatenate(vc)
            xs, ys = self._centres(group)
            keep, kept = _restrict(self._blocking, self._among, rows, cols, counts, xs, ys,
                                   gr.astype(np.intp), gc.astype(np.intp),
                                   float(self.camera.range), self.resolution)
            # the gains lose exactly the wedge counts of the cells no longer visible
            lost = _wedges(rows[~keep], cols[~keep], counts - kept, xs, ys, self.resolution,
                           self.headings, self._half, self._whole)
            at = 0
            for k, cell in enumerate(group):
                seg = keep[at:at + counts[k]]
                r_, c_ = self._seen[cell]
                self._seen[cell] = (r_[seg], c_[seg])
                self._gains[cell] = self._gains[cell] - lost[k]
                at += int(counts[k])

    def _store(self, cells: list[Cell], rows: NDArray[np.intp], cols: NDArray[np.intp],
               counts: NDArray[np.intp], xs: NDArray[np.float64], ys: NDArray[np.float64]
               ) -> None:
        gains = _wedges(rows, cols, counts, xs, ys, self.resolution, self.headings,
                        self._half, self._whole)
        at = 0
        for k, cell in enumerate(cells):
            n = int(counts[k])
            self._seen[cell] = (rows[at:at + n], cols[at:at + n])
            self._gains[cell] = gains[k]
            at += n

    def gains(self, cells: list[Cell]) -> list[NDArray[np.int64]]:
        """The gains per heading of each position on the map of the last :meth:`update`:
        kept, brought up to date, or traced."""
        assert self._blocking is not None and self._among is not None
        unique = list(dict.fromkeys(cells))
        stale = [c for c in unique if c in self._stale]
        if stale:
            self._refresh(stale)
        todo = [c for c in unique if c not in self._gains]
        if todo:
            xs, ys = self._centres(todo)
            rows, cols, counts = _visible(self._blocking, self._among, xs, ys,
                                          float(self.camera.range), self.resolution)
            self._store(todo, rows, cols, counts, xs, ys)
        for c in unique:
            self._asked[c] = self._version
        return [self._gains[c] for c in cells]
