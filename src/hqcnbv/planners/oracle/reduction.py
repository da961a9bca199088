"""Exact reductions of a weighted partial set-cover problem (rows: sets, columns: elements),
none of which changes the optimum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from hqcnbv.planners.oracle._kernels import dominated_mask

__all__ = ["ReducedCover", "reduce_cover", "dominated_rows"]


@dataclass(frozen=True, kw_only=True)
class ReducedCover:
    """The residual problem after :func:`reduce_cover`.

    Attributes
    ----------
    mat : scipy.sparse.csr_matrix of bool, shape (n_kept, n_elements)
        Kept candidates by merged elements.
    weights : ndarray of int, shape (n_elements,)
        Cells per element.
    kept : ndarray of int, shape (n_kept,)
        Index of each kept row in the original cover matrix.
    n_nonempty : int
        Rows covering at least one residual cell, before dominance pruning.
    """

    mat: sp.csr_matrix
    weights: NDArray[np.int64]
    kept: NDArray[np.intp]
    n_nonempty: int


def _merge_columns(mat: sp.csr_matrix, weights: NDArray[np.int64]
                   ) -> tuple[sp.csr_matrix, NDArray[np.int64]]:
    """Merge identical columns (same set of rows) summing their weights; drop empty columns."""
    csc = mat.tocsc()
    csc.sort_indices()
    groups: dict[bytes, int] = {}
    reps: list[int] = []
    w: list[int] = []
    for c in range(csc.shape[1]):
        lo, hi = csc.indptr[c], csc.indptr[c + 1]
        if hi == lo:
            continue
        key = csc.indices[lo:hi].tobytes()
        e = groups.get(key)
        if e is None:
            e = len(reps)
            groups[key] = e
            reps.append(c)
            w.append(0)
        w[e] += int(weights[c])
    merged = csc[:, reps].tocsr() if reps else sp.csr_matrix((mat.shape[0], 0), dtype=bool)
    return merged, np.array(w, dtype=np.int64)


def dominated_rows(mat: sp.csr_matrix) -> NDArray[np.bool_]:
    """Rows whose set is a subset of another row's (equal sets: all but the first); empty rows.

    Any dominator of a row must contain the row's rarest column (fewest rows, then lowest), so
    each row is compared only with the rows containing it, as packed bit sets restricted to the
    words the row occupies (``A`` is in ``B`` iff ``A & ~B == 0``), in a compiled loop that
    stops at the first dominator.

    Parameters
    ----------
    mat : scipy.sparse matrix of bool, shape (n_rows, n_cols)
        The sets, one per row. A CSR ``mat`` has its indices sorted in place.

    Returns
    -------
    ndarray of bool, shape (n_rows,)
        ``True`` where the row can be dropped without changing the optimum.
    """
    a = mat.tocsr()
    a.sort_indices()
    return dominated_mask(a)


def reduce_cover(cover: sp.csr_matrix, covered: NDArray[np.intp], *, prune: bool = True,
                 merge: bool = True) -> ReducedCover:
    """Residual problem after the covered cells: merge cells, prune dominated candidates, merge.

    Parameters
    ----------
    cover : csr_matrix of bool, shape (n_candidates, n_cells)
        Candidate cover sets.
    covered : ndarray of int
        Cells already covered (the start view's); they are removed.
    prune, merge : bool
        Apply dominance pruning / element merging (both keep the optimum).

    Returns
    -------
    ReducedCover
        The residual problem and which candidates it keeps.

    Notes
    -----
    Removes the cells already covered; merges cells covered by exactly the same rows into one
    element whose weight is their count; drops rows whose element set is a subset of another's
    (equal sets keep the first); then merges elements again. None of these changes the optimum.
    """
    n_cells = cover.shape[1]
    keep_col = np.ones(n_cells, dtype=bool)
    keep_col[covered] = False
    mat = cover[:, np.flatnonzero(keep_col)].tocsr()
    weights = np.ones(mat.shape[1], dtype=np.int64)
    colnnz = np.bincount(mat.indices, minlength=mat.shape[1])  # stored entries per column
    mat = mat[:, np.flatnonzero(colnnz > 0)].tocsr()
    weights = weights[colnnz > 0]
    rows = np.flatnonzero(np.diff(mat.indptr) > 0)
    n_nonempty = int(rows.size)
    mat = mat[rows].tocsr()
    kept = rows.astype(np.intp)
    if merge:
        mat, weights = _merge_columns(mat, weights)
    if prune and mat.shape[0] > 1:
        dom = dominated_rows(mat)
        kept = kept[~dom]
        mat = mat[np.flatnonzero(~dom)].tocsr()
        if merge:
            mat, weights = _merge_columns(mat, weights)
    return ReducedCover(mat=mat, weights=weights, kept=kept, n_nonempty=n_nonempty)
