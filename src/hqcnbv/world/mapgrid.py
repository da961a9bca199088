"""Ground-truth grids of real maps: conservative resampling and the default start cell, on
boolean grids (``True`` = occupied, row 0 at the bottom) that know nothing of the map file.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import MapError
from hqcnbv.world.pose import Pose

__all__ = ["resample_occupied", "resampled_shape", "largest_clearance_start"]

_EPS = 1e-9  # [cells] tolerance of the resampling's cell boundaries


def resampled_shape(shape: tuple[int, int], src_resolution: float,
                    dst_resolution: float) -> tuple[float, float]:
    """``(n_rows, n_cols)`` of :func:`resample_occupied`'s result, known before it allocates.

    Floats, so that an absurd ratio gives a huge or infinite size rather than an overflow.

    Examples
    --------
    >>> resampled_shape((307, 604), 0.05, 0.25)
    (62.0, 121.0)
    """
    if math.isclose(src_resolution, dst_resolution, rel_tol=1e-12):
        return float(shape[0]), float(shape[1])
    ratio = dst_resolution / src_resolution

    def n(n_src: int) -> float:
        v = n_src / ratio - _EPS
        return float(max(1, math.ceil(v))) if math.isfinite(v) else v

    return n(shape[0]), n(shape[1])


def resample_occupied(occupied: NDArray[np.bool_], src_resolution: float,
                      dst_resolution: float) -> NDArray[np.bool_]:
    """Resample a ground-truth grid conservatively.

    A destination cell is occupied if any source cell overlapping its interior is occupied.
    The destination covers ``ceil(extent / dst_resolution)`` cells per axis; the part beyond
    the source's extent counts as occupied.

    Parameters
    ----------
    occupied : ndarray of bool, shape (n_rows, n_cols)
        Source grid, row 0 at the bottom.
    src_resolution, dst_resolution : float
        Cell sizes [units/cell].

    Examples
    --------
    >>> g = np.zeros((4, 4), dtype=bool); g[0, 3] = True
    >>> resample_occupied(g, 1.0, 2.0).tolist()
    [[False, True], [False, False]]
    """
    src = np.asarray(occupied, dtype=bool)
    if math.isclose(src_resolution, dst_resolution, rel_tol=1e-12):
        return src.copy()
    ratio = dst_resolution / src_resolution

    def axis(n_dst: float) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        k = np.arange(int(n_dst))
        lo = np.floor(k * ratio + _EPS).astype(np.intp)
        hi = np.ceil((k + 1) * ratio - _EPS).astype(np.intp)
        return lo, np.maximum(hi, lo + 1)

    n_rows, n_cols = resampled_shape(src.shape, src_resolution, dst_resolution)
    r_lo, r_hi = axis(n_rows)
    c_lo, c_hi = axis(n_cols)
    # Summed-area table, padded with occupied cells for the part beyond the source.
    n_r = max(int(r_hi[-1]), src.shape[0])
    n_c = max(int(c_hi[-1]), src.shape[1])
    big = np.ones((n_r, n_c), dtype=np.int64)
    big[:src.shape[0], :src.shape[1]] = src
    sat = np.zeros((n_r + 1, n_c + 1), dtype=np.int64)
    sat[1:, 1:] = big.cumsum(axis=0).cumsum(axis=1)
    rl, rh = r_lo[:, None], r_hi[:, None]
    cl, ch = c_lo[None, :], c_hi[None, :]
    total = sat[rh, ch] - sat[rl, ch] - sat[rh, cl] + sat[rl, cl]
    return np.asarray(total > 0)


def largest_clearance_start(occupied: NDArray[np.bool_], resolution: float) -> Pose:
    """The free cell centre farthest from any obstacle or the area border (heading 0).

    Ties are broken by the distance to the area centre, then by row, then by column.

    Parameters
    ----------
    occupied : ndarray of bool
        Ground truth, row 0 at the bottom.
    resolution : float
        Cell size [units/cell].

    Raises
    ------
    MapError
        If there is no free cell.
    """
    from scipy.ndimage import distance_transform_edt

    free = np.pad(~np.asarray(occupied, dtype=bool), 1, constant_values=False)
    dist = np.asarray(distance_transform_edt(free))[1:-1, 1:-1]
    best = float(dist.max()) if dist.size else 0.0
    if best <= 0.0:
        raise MapError("the map has no free cell", field="image")
    rows, cols = np.nonzero(dist == best)
    n_rows, n_cols = occupied.shape
    # Squared distance to the centre in half-cell units (exact integers).
    centre = (2 * rows + 1 - n_rows) ** 2 + (2 * cols + 1 - n_cols) ** 2
    i = int(np.lexsort((cols, rows, centre))[0])
    return Pose(float((cols[i] + 0.5) * resolution), float((rows[i] + 0.5) * resolution), 0.0)
