"""Compiled exact line of sight: the camera's visibility rule, one target cell at a time, as a
loop with an early exit at the first blocking cell (a planner predicts the gain of some hundred
views per step, each testing up to about 3,200 cells, and vectorised NumPy spends most of that
in the overhead of many small array operations; ``benchmarks/bench_core.py`` times both).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hqcnbv.foundation.jit import jit

__all__ = ["clear_mask", "disc_cells", "view_candidates", "visible_in"]

_EPS = 1e-9
_TWO_PI = 2.0 * math.pi


@jit()
def _clear(blocking: NDArray[np.bool_], px: float, py: float, row: int, col: int) -> bool:
    """Whether the open segment from ``(px, py)`` [cells] to the centre of cell ``(row, col)``
    crosses the interior of no blocking cell but the target itself.

    Notes
    -----
    The segment is cut at every grid line it crosses (parameters ``t`` in ``(0, 1]``, the
    x and y crossings merged in ascending order), and each piece of length above ``1e-9`` is
    looked up at its midpoint: the arithmetic of the vectorised traversal, operation for
    operation, so the two agree bit for bit.
    """
    n_rows, n_cols = blocking.shape
    dx = col + 0.5 - px
    dy = row + 0.5 - py
    if dx != 0.0:
        first = math.floor(px) + 1.0 if dx > 0 else math.ceil(px) - 1.0
        tx0, sx = (first - px) / dx, 1.0 / abs(dx)
    else:
        tx0, sx = 1.0, 0.0
    if dy != 0.0:
        first = math.floor(py) + 1.0 if dy > 0 else math.ceil(py) - 1.0
        ty0, sy = (first - py) / dy, 1.0 / abs(dy)
    else:
        ty0, sy = 1.0, 0.0
    ix = 0
    iy = 0
    prev = 0.0
    while True:
        ax = min(tx0 + ix * sx, 1.0)
        ay = min(ty0 + iy * sy, 1.0)
        if ax <= ay:
            nxt = ax
            ix += 1
        else:
            nxt = ay
            iy += 1
        if nxt - prev > _EPS:
            mid = 0.5 * (nxt + prev)
            mc = min(max(int(math.floor(px + mid * dx)), 0), n_cols - 1)
            mr = min(max(int(math.floor(py + mid * dy)), 0), n_rows - 1)
            if blocking[mr, mc] and (mr != row or mc != col):
                return False
        if nxt >= 1.0:
            return True
        prev = nxt


_PIECES = 4


@jit()
def _box_clear(sat: NDArray[np.int32], blocking: NDArray[np.bool_], r0: int, c0: int,
               px: float, py: float, row: int, col: int) -> bool:
    """Whether the boxes spanned by the cells of ``_PIECES`` equal pieces of the segment to
    cell ``(row, col)`` hold no blocking cell but the target (``sat``: the summed-area table
    of ``blocking`` from row ``r0``, column ``c0``).

    Notes
    -----
    ``px + f * dx`` is monotone in ``f`` in floating point, so every midpoint the exact test
    looks up lies in the box of its piece: a clear box proves a clear line of sight.
    """
    h = sat.shape[0] - 1
    w = sat.shape[1] - 1
    dx = col + 0.5 - px
    dy = row + 0.5 - py
    tr, tc = row - r0, col - c0
    target = 1 if blocking[row, col] else 0
    pc = min(max(int(math.floor(px)) - c0, 0), w - 1)
    pr = min(max(int(math.floor(py)) - r0, 0), h - 1)
    for k in range(1, _PIECES + 1):
        f = k / _PIECES
        qc = min(max(int(math.floor(px + f * dx)) - c0, 0), w - 1)
        qr = min(max(int(math.floor(py + f * dy)) - r0, 0), h - 1)
        lo_r, hi_r = min(pr, qr), max(pr, qr) + 1
        lo_c, hi_c = min(pc, qc), max(pc, qc) + 1
        n = sat[hi_r, hi_c] - sat[lo_r, hi_c] - sat[hi_r, lo_c] + sat[lo_r, lo_c]
        if lo_r <= tr < hi_r and lo_c <= tc < hi_c:
            n -= target
        if n > 0:
            return False
        pc, pr = qc, qr
    return True


@jit()
def clear_mask(blocking: NDArray[np.bool_], px: float, py: float,
               rows: NDArray[np.intp], cols: NDArray[np.intp]) -> NDArray[np.bool_]:
    """``out[i]``: the line of sight from ``(px, py)`` [cells] to cell ``(rows[i], cols[i])``
    is clear (see :func:`_clear`).

    Notes
    -----
    A summed-area table of the window spanned by the targets and the camera's cell first
    clears every target whose piece boxes hold no blocking cell (:func:`_box_clear`); only the
    rest is traversed.
    """
    out = np.empty(rows.size, dtype=np.bool_)
    if rows.size == 0:
        return out
    n_rows, n_cols = blocking.shape
    cr = min(max(int(math.floor(py)), 0), n_rows - 1)
    cc = min(max(int(math.floor(px)), 0), n_cols - 1)
    r0, r1 = min(rows.min(), cr), max(rows.max(), cr) + 1
    c0, c1 = min(cols.min(), cc), max(cols.max(), cc) + 1
    sat = np.zeros((r1 - r0 + 1, c1 - c0 + 1), dtype=np.int32)
    for r in range(r1 - r0):
        run = 0
        for c in range(c1 - c0):
            run += 1 if blocking[r0 + r, c0 + c] else 0
            sat[r + 1, c + 1] = sat[r, c + 1] + run
    for i in range(rows.size):
        out[i] = (_box_clear(sat, blocking, r0, c0, px, py, rows[i], cols[i])
                  or _clear(blocking, px, py, rows[i], cols[i]))
    return out


@jit()
def view_candidates(among: NDArray[np.bool_], use_among: bool, x: float, y: float, reach: float,
                resolution: float, theta: float, half: float, whole: bool
                ) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Cells whose centre is within ``reach`` [units] of ``(x, y)`` [units] and inside the
    wedge of heading ``theta`` [rad], in row-major order, of ``among`` if ``use_among``: the
    candidates of :func:`hqcnbv.sensor.camera.candidate_cells` in one compiled loop.

    Notes
    -----
    The tests and their float arithmetic are the camera's: squared distance of the centre at
    most ``reach**2 + 1e-9``; a centre at the camera (squared distance below 1e-18
    [units^2]) is in every wedge, and with ``whole`` every centre is; otherwise
    ``|((atan2(dy, dx) - theta) + pi) % (2 pi) - pi| <= half`` with ``half = fov / 2 + 1e-12``
    (:meth:`~hqcnbv.sensor.camera.Camera.bearing_in_fov`).
    """
    n_rows, n_cols = among.shape
    c0 = max(0, int(math.floor((x - reach) / resolution)))
    c1 = min(n_cols, int(math.floor((x + reach) / resolution)) + 1)
    r0 = max(0, int(math.floor((y - reach) / resolution)))
    r1 = min(n_rows, int(math.floor((y + reach) / resolution)) + 1)
    size = max(r1 - r0, 0) * max(c1 - c0, 0)
    rows = np.empty(size, dtype=np.intp)
    cols = np.empty(size, dtype=np.intp)
    lim = reach * reach + _EPS
    n = 0
    for r in range(r0, r1):
        ddy = (r + 0.5) * resolution - y
        for c in range(c0, c1):
            if use_among and not among[r, c]:
                continue
            ddx = (c + 0.5) * resolution - x
            d2 = ddx * ddx + ddy * ddy
            if d2 > lim:
                continue
            if not whole and not d2 < 1e-18:
                a = math.atan2(ddy, ddx) - theta
                a = (a + math.pi) % _TWO_PI - math.pi
                if not abs(a) <= half:
                    continue
            rows[n] = r
            cols[n] = c
            n += 1
    return rows[:n], cols[:n]


@jit()
def disc_cells(among: NDArray[np.bool_], x: float, y: float, reach: float, resolution: float
               ) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Cells of ``among`` whose centre is within ``reach`` [units] of ``(x, y)`` [units], in
    row-major order: a 360-degree camera's candidates (:func:`view_candidates`, whole)."""
    return view_candidates(among, True, x, y, reach, resolution, 0.0, 0.0, True)


@jit()
def visible_in(blocking: NDArray[np.bool_], among: NDArray[np.bool_], use_among: bool,
               x: float, y: float, reach: float, resolution: float, theta: float, half: float,
               whole: bool, px: float, py: float
               ) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """The candidates of :func:`view_candidates` whose line of sight from ``(px, py)`` [cells] is
    clear (:func:`clear_mask`), in row-major order: the sensor's visibility in one call."""
    rows, cols = view_candidates(among, use_among, x, y, reach, resolution, theta, half, whole)
    ok = clear_mask(blocking, px, py, rows, cols)
    n = 0
    for i in range(rows.size):
        if ok[i]:
            rows[n] = rows[i]
            cols[n] = cols[i]
            n += 1
    return rows[:n].copy(), cols[:n].copy()
