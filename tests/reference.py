"""Brute-force references used by the tests (deliberately simple, independent algorithms)."""

from __future__ import annotations

import math

import numpy as np


def segment_crosses_open_box(p0: tuple[float, float], p1: tuple[float, float],
                             box: tuple[float, float, float, float], eps: float = 1e-9) -> bool:
    """Whether segment p0-p1 meets the open box (xmin, ymin, xmax, ymax) in more than a point.

    Liang-Barsky clipping on the open box.
    """
    xmin, ymin, xmax, ymax = box
    lo, hi = 0.0, 1.0
    for p, d, a, b in ((p0[0], p1[0] - p0[0], xmin, xmax), (p0[1], p1[1] - p0[1], ymin, ymax)):
        if d == 0.0:
            if not (a < p < b):
                return False
            continue
        t1, t2 = (a - p) / d, (b - p) / d
        lo, hi = max(lo, min(t1, t2)), min(hi, max(t1, t2))
    return lo < hi - eps


def brute_visible(blocking: np.ndarray, pose: tuple[float, float, float], fov: float, rng: float,
                  res: float) -> set[tuple[int, int]]:
    """Per-cell line of sight: every cell, every blocking cell near the segment, one at a time."""
    x, y, th = pose
    n_rows, n_cols = blocking.shape
    occ = [(int(r), int(c)) for r, c in zip(*np.nonzero(blocking), strict=True)]
    out = set()
    for r in range(n_rows):
        cy = (r + 0.5) * res
        if abs(cy - y) > rng + res:
            continue
        for c in range(n_cols):
            cx = (c + 0.5) * res
            dx, dy = cx - x, cy - y
            d2 = dx * dx + dy * dy
            if d2 > rng * rng + 1e-9:
                continue
            if fov < 2 * math.pi - 1e-12 and d2 >= 1e-18:
                ang = (math.atan2(dy, dx) - th + math.pi) % (2 * math.pi) - math.pi
                if abs(ang) > fov / 2 + 1e-12:
                    continue
            lo_x, hi_x = min(x, cx) - res, max(x, cx) + res
            lo_y, hi_y = min(y, cy) - res, max(y, cy) + res
            blocked = False
            for br, bc in occ:
                if (br, bc) == (r, c):
                    continue
                bx0, by0 = bc * res, br * res
                if bx0 > hi_x or bx0 + res < lo_x or by0 > hi_y or by0 + res < lo_y:
                    continue
                if segment_crosses_open_box((x, y), (cx, cy), (bx0, by0, bx0 + res, by0 + res)):
                    blocked = True
                    break
            if not blocked:
                out.add((r, c))
    return out
