"""Compiled kernels of the oracle bound over 0/1 sparse matrices (CSR ``indptr``/``indices``,
every stored entry 1): row sums in scipy's own summation order, column counts of chosen rows
and the dominance test of :func:`~hqcnbv.planners.oracle.reduction.dominated_rows`; each gives
bit for bit what the plain NumPy/SciPy expression it replaces gives.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from hqcnbv.foundation.jit import jit

__all__ = ["BinaryCSR", "dominated_mask"]


_LANES = 4  # rows summed side by side (the chains of dependent additions overlap)


@jit()
def _interleave(indptr: NDArray[np.int64], indices: NDArray[np.int64], order: NDArray[np.int64],
                data: NDArray[Any], lead: NDArray[np.int64], start: NDArray[np.int64]) -> None:
    """Fill ``data`` with the entries of the rows in ``order``, group by group of ``_LANES``.

    A group's ``lead[g]`` first entries of each row (its shortest row's length) come interleaved
    (entry ``t`` of lane ``i`` at ``start[g] + _LANES * t + i``), then each row's rest in turn,
    lane by lane; rows past the last full group follow one after the other. Every row keeps its
    own stored order: only where its entries lie changes.
    """
    n = order.size
    n_groups = n // _LANES
    q = 0
    for g in range(n_groups):
        m = indptr[order[g * _LANES] + 1] - indptr[order[g * _LANES]]
        for i in range(1, _LANES):
            r = order[g * _LANES + i]
            m = min(m, indptr[r + 1] - indptr[r])
        lead[g] = m
        start[g] = q
        for i in range(_LANES):
            r = order[g * _LANES + i]
            for t in range(m):
                data[q + _LANES * t + i] = indices[indptr[r] + t]
        q += _LANES * m
        for i in range(_LANES):
            r = order[g * _LANES + i]
            for t in range(indptr[r] + m, indptr[r + 1]):
                data[q] = indices[t]
                q += 1
    start[n_groups] = q
    for k in range(n_groups * _LANES, n):
        r = order[k]
        for t in range(indptr[r], indptr[r + 1]):
            data[q] = indices[t]
            q += 1


@jit()
def _finish_row(data: NDArray[Any], q: int, stop: int, s: float, x: NDArray[np.float64],
                out: NDArray[np.float64], r: int, reduced: bool) -> None:
    """Add ``x[data[q:stop]]`` to ``s`` in turn and store row ``r``'s result."""
    while q < stop:
        s += x[data[q]]
        q += 1
    out[r] = 1.0 - s if reduced else s


@jit()
def _count_row(data: NDArray[Any], q0: int, lead: int, step: int, q1: int, stop: int,
               counts: NDArray[np.float64]) -> None:
    """Add 1 to ``counts`` at one row's entries: ``lead`` of them ``step`` apart from ``q0``,
    the rest in ``data[q1:stop]``."""
    for t in range(lead):
        counts[data[q0 + step * t]] += 1.0
    for q in range(q1, stop):
        counts[data[q]] += 1.0


@jit()
def _sums(data: NDArray[Any], lead: NDArray[np.int64], start: NDArray[np.int64],
          order: NDArray[np.int64], length: NDArray[np.int64], x: NDArray[np.float64],
          out: NDArray[np.float64], reduced: bool, counts: NDArray[np.float64]) -> None:
    """Row sums over the layout of :func:`_interleave`, each added left to right from 0.0.

    ``out[r]`` is row ``r``'s sum, or with ``reduced`` ``1.0 - sum``; then ``counts`` (if not
    empty; only with ``reduced``) also gets 1 at every entry of each row whose ``out`` is
    negative. Each row's
    additions are scipy's ``csr_matvec``'s (``sum = 0; sum += 1.0 * x[j]`` over the stored
    entries in turn, and ``1.0 * v == v``), so the sums are equal bit for bit.
    """
    n_groups = lead.size
    count = counts.size > 0
    for g in range(n_groups):
        m = lead[g]
        o = start[g]
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        for t in range(m):
            q = o + _LANES * t
            s0 += x[data[q]]
            s1 += x[data[q + 1]]
            s2 += x[data[q + 2]]
            s3 += x[data[q + 3]]
        b = g * _LANES
        q0 = o + _LANES * m
        q1 = q0 + length[order[b]] - m
        q2 = q1 + length[order[b + 1]] - m
        q3 = q2 + length[order[b + 2]] - m
        q4 = q3 + length[order[b + 3]] - m
        _finish_row(data, q0, q1, s0, x, out, order[b], reduced)
        _finish_row(data, q1, q2, s1, x, out, order[b + 1], reduced)
        _finish_row(data, q2, q3, s2, x, out, order[b + 2], reduced)
        _finish_row(data, q3, q4, s3, x, out, order[b + 3], reduced)
        if count:
            if out[order[b]] < 0.0:
                _count_row(data, o, m, _LANES, q0, q1, counts)
            if out[order[b + 1]] < 0.0:
                _count_row(data, o + 1, m, _LANES, q1, q2, counts)
            if out[order[b + 2]] < 0.0:
                _count_row(data, o + 2, m, _LANES, q2, q3, counts)
            if out[order[b + 3]] < 0.0:
                _count_row(data, o + 3, m, _LANES, q3, q4, counts)
    q = start[n_groups]
    for k in range(n_groups * _LANES, order.size):
        r = order[k]
        stop = q + length[r]
        _finish_row(data, q, stop, 0.0, x, out, r, reduced)
        if count and out[r] < 0.0:
            _count_row(data, q, 0, 1, q, stop, counts)
        q = stop


class BinaryCSR:
    """Products of one 0/1 matrix ``a`` with many vectors, equal bit for bit to SciPy's.

    The entries are laid out once so that four rows of similar length are summed side by side
    from one stream of (16-bit when the columns allow) column numbers; each row's sum is still
    added in SciPy's order.

    Parameters
    ----------
    mat : scipy.sparse matrix, shape (n_rows, n_cols)
        The matrix. If a stored entry is not 1, SciPy's products are used instead.
    """

    def __init__(self, mat: sp.spmatrix | sp.sparray) -> None:
        a = sp.csr_matrix(mat)
        self.shape: tuple[int, int] = (int(a.shape[0]), int(a.shape[1]))
        self._a = a
        self._ones = bool(np.all(a.data == 1))
        indptr = a.indptr.astype(np.int64)
        self._length = np.diff(indptr)
        # similar lengths side by side: the rows summed together end nearly together
        self._order = np.argsort(self._length, kind="stable").astype(np.int64)
        n_groups = self.shape[0] // _LANES
        self._lead = np.zeros(n_groups, dtype=np.int64)
        self._start = np.zeros(n_groups + 1, dtype=np.int64)
        dtype = np.uint16 if self.shape[1] <= 1 << 16 else np.int64
        self._data = np.empty(a.indices.size, dtype=dtype)
        if self._ones:
            _interleave(indptr, a.indices.astype(np.int64), self._order, self._data,
                        self._lead, self._start)
        self._none = np.zeros(0, dtype=np.float64)

    def _run(self, x: NDArray[np.float64], reduced: bool, counts: NDArray[np.float64]
             ) -> NDArray[np.float64]:
        out = np.zeros(self.shape[0], dtype=np.float64)
        _sums(self._data, self._lead, self._start, self._order, self._length,
              np.ascontiguousarray(x, dtype=np.float64), out, reduced, counts)
        return out

    def row_sums(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """``a.astype(float64) @ x``, shape ``(n_rows,)``, bit for bit."""
        if not self._ones:
            return np.asarray(self._a.astype(np.float64) @ np.asarray(x, dtype=np.float64),
                              dtype=np.float64).ravel()
        return self._run(x, False, self._none)

    def reduced_costs(self, u: NDArray[np.float64]
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``red = 1.0 - a @ u`` (bit for bit) and ``a.T @ (red < 0)`` (column counts).

        The counts equal ``a[red < 0].sum(axis=0)`` and ``a.astype(float64).T @ (red < 0)``:
        both add ones and zeros only, and sums of whole numbers below ``2**53`` are exact in
        any order.
        """
        if not self._ones:
            af = self._a.astype(np.float64)
            red = 1.0 - np.asarray(af @ np.asarray(u, dtype=np.float64)).ravel()
            return red, np.asarray(af.T @ (red < 0.0).astype(np.float64)).ravel()
        counts = np.zeros(self.shape[1], dtype=np.float64)
        if counts.size == 0:  # the kernel reads an empty ``counts`` as "do not count"
            return self._run(u, True, self._none), counts
        return self._run(u, True, counts), counts


@jit()
def _dominated(indptr: NDArray[np.int32], indices: NDArray[np.int32], n_cols: int
               ) -> NDArray[np.bool_]:
    """The dominance mask of :func:`dominated_mask` (indices sorted within each row)."""
    n = indptr.size - 1
    size = np.empty(n, dtype=np.int64)
    for r in range(n):
        size[r] = indptr[r + 1] - indptr[r]
    cnt = np.zeros(n_cols, dtype=np.int64)
    for t in range(indptr[n]):
        cnt[indices[t]] += 1
    # the rows of each column, ascending (CSC without values)
    cptr = np.zeros(n_cols + 1, dtype=np.int64)
    for c in range(n_cols):
        cptr[c + 1] = cptr[c] + cnt[c]
    fill = cptr[:-1].copy()
    crow = np.empty(indptr[n], dtype=np.int64)
    for r in range(n):
        for t in range(indptr[r], indptr[r + 1]):
            c = indices[t]
            crow[fill[c]] = r
            fill[c] += 1
    words = (n_cols + 63) // 64
    bits = np.zeros((n, words), dtype=np.uint64)
    for r in range(n):
        for t in range(indptr[r], indptr[r + 1]):
            c = indices[t]
            bits[r, c // 64] |= np.uint64(1) << np.uint64(c % 64)
    out = np.zeros(n, dtype=np.bool_)
    for r in range(n):
        lo = indptr[r]
        hi = indptr[r + 1]
        if hi == lo:
            out[r] = True
            continue
        # a dominator holds every column of r, the rarest (fewest rows, then lowest) among them
        rare = indices[lo]
        for t in range(lo + 1, hi):
            c = indices[t]
            if cnt[c] < cnt[rare] or (cnt[c] == cnt[rare] and c < rare):
                rare = c
        w0 = indices[lo] // 64
        w1 = indices[hi - 1] // 64 + 1
        sr = size[r]
        for q in range(cptr[rare], cptr[rare + 1]):
            p = crow[q]
            sp_ = size[p]
            if not (sp_ > sr or (sp_ == sr and p < r)):
                continue
            inside = True
            for w in range(w0, w1):
                if bits[r, w] & ~bits[p, w]:
                    inside = False
                    break
            if inside:
                out[r] = True
                break
    return out


def dominated_mask(a: sp.csr_matrix) -> NDArray[np.bool_]:
    """Rows that are a subset of another row (equal sets: all but the first; otherwise the
    larger row wins) and empty rows, of a CSR matrix whose indices are sorted in each row.

    Parameters
    ----------
    a : csr_matrix, shape (n_rows, n_cols)
        The sets, one per row (the stored entries; their values are not read).

    Returns
    -------
    ndarray of bool, shape (n_rows,)
        ``True``: dominated or empty.
    """
    return np.asarray(_dominated(a.indptr, a.indices, int(a.shape[1])))

