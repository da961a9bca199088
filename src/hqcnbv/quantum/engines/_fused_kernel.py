"""Compiled (numba) cache-blocked passes of the gate tape above the fusion threshold (the plan
and its driver are :mod:`hqcnbv.quantum.engines._fused`): every pass applies a run of
single-qubit gates on distinct qubits to one cache-sized block of the state at a time instead
of one sweep over the whole state per gate (one thread: on the shared two-core machine numba's
``parallel=True`` was measured slower, its threads waiting on each other's time slices).

Two block shapes: a *low* pass takes ``2^L`` contiguous amplitudes (gates on qubits ``q < L``);
a *high* pass fixes every index bit except the run bits ``0 .. m-1`` and the (at most
``L - m``) gate qubits, so a block is ``2^h`` contiguous runs of ``2^m`` amplitudes. The
backward passes return one partial sum per block and gate (summed by the caller in block
order) and may un-apply their gates to the adjoint state in the same sweep (after the block's
terms, while it is in cache).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hqcnbv.quantum.engines._kernel import _jit

__all__ = ["low_forward", "high_forward", "low_backward", "high_backward", "gather_pair",
           "cvar_weights", "weighted_sum"]

_H, _RY, _RX = 0, 1, 2
_CHUNK = 4096  # amplitudes per partial sum of weighted_sum (bounds the rounding of one sum)
_SMALL = 16  # strides below this take one scalar loop (views of fewer amplitudes do not pay)


@_jit(fastmath=True)
def _rotate(ar: NDArray[np.float64], ai: NDArray[np.float64], br: NDArray[np.float64],
            bi: NDArray[np.float64], code: int, c: float, sn: float) -> None:
    """The gate (``H``, ``R_y`` or ``R_x`` with ``c, sn`` of half the angle) on the pairs
    ``(a[k], b[k])`` of four equally long views (separate views: the compiler vectorises)."""
    if code == _H:
        r = 1.0 / math.sqrt(2.0)
        for k in range(ar.shape[0]):
            xr, xi, yr, yi = ar[k], ai[k], br[k], bi[k]
            ar[k] = r * (xr + yr)
            ai[k] = r * (xi + yi)
            br[k] = r * (xr - yr)
            bi[k] = r * (xi - yi)
    elif code == _RY:
        for k in range(ar.shape[0]):
            xr, xi, yr, yi = ar[k], ai[k], br[k], bi[k]
            ar[k] = c * xr - sn * yr
            ai[k] = c * xi - sn * yi
            br[k] = sn * xr + c * yr
            bi[k] = sn * xi + c * yi
    else:
        for k in range(ar.shape[0]):
            xr, xi, yr, yi = ar[k], ai[k], br[k], bi[k]
            ar[k] = c * xr + sn * yi
            ai[k] = c * xi - sn * yr
            br[k] = c * yr + sn * xi
            bi[k] = c * yi - sn * xr


@_jit(fastmath=True)
def _pairs(re: NDArray[np.float64], im: NDArray[np.float64], a: int, s: int, m: int,
           code: int, c: float, sn: float) -> None:
    """The gate of :func:`_rotate` on the ``m`` amplitude pairs ``(a + k, a + k + s)``."""
    _rotate(re[a:a + m], im[a:a + m], re[a + s:a + s + m], im[a + s:a + s + m], code, c, sn)


@_jit(fastmath=True)
def _small(re: NDArray[np.float64], im: NDArray[np.float64], a0: int, a1: int, s: int,
           code: int, c: float, sn: float) -> None:
    """:func:`_pairs` on every pair of ``[a0, a1)`` for a small stride ``s`` (one loop: views
    of a few amplitudes cost more than they save)."""
    for a in range(a0, a1, 2 * s):
        for i in range(a, a + s):
            j = i + s
            xr, xi, yr, yi = re[i], im[i], re[j], im[j]
            if code == _H:
                r = 1.0 / math.sqrt(2.0)
                re[i], im[i] = r * (xr + yr), r * (xi + yi)
                re[j], im[j] = r * (xr - yr), r * (xi - yi)
            elif code == _RY:
                re[i], im[i] = c * xr - sn * yr, c * xi - sn * yi
                re[j], im[j] = sn * xr + c * yr, sn * xi + c * yi
            else:
                re[i], im[i] = c * xr + sn * yi, c * xi - sn * yr
                re[j], im[j] = c * yr + sn * xi, c * yi - sn * xr


@_jit(fastmath=True)
def _terms(pr: NDArray[np.float64], pi: NDArray[np.float64], lr: NDArray[np.float64],
           li: NDArray[np.float64], a: int, s: int, m: int, code: int) -> float:
    """``Re <lam| -iG |p>`` (``G = Y`` for code 1, ``X`` for 2) over the ``m`` pairs
    ``(a + k, a + k + s)``."""
    par, pai, pbr, pbi = pr[a:a + m], pi[a:a + m], pr[a + s:a + s + m], pi[a + s:a + s + m]
    lar, lai, lbr, lbi = lr[a:a + m], li[a:a + m], lr[a + s:a + s + m], li[a + s:a + s + m]
    acc = 0.0
    if code == _RY:
        for k in range(m):
            acc += (lbr[k] * par[k] + lbi[k] * pai[k]) - (lar[k] * pbr[k] + lai[k] * pbi[k])
    elif code == _RX:
        for k in range(m):
            acc += (lar[k] * pbi[k] - lai[k] * pbr[k]) + (lbr[k] * pai[k] - lbi[k] * par[k])
    return acc


@_jit(fastmath=True)
def _small_terms(pr: NDArray[np.float64], pi: NDArray[np.float64], lr: NDArray[np.float64],
                 li: NDArray[np.float64], a0: int, a1: int, s: int, code: int) -> float:
    """:func:`_terms` over every pair of ``[a0, a1)`` for a small stride ``s``."""
    acc = 0.0
    for a in range(a0, a1, 2 * s):
        for i in range(a, a + s):
            j = i + s
            if code == _RY:
                acc += (lr[j] * pr[i] + li[j] * pi[i]) - (lr[i] * pr[j] + li[i] * pi[j])
            elif code == _RX:
                acc += (lr[i] * pi[j] - li[i] * pr[j]) + (lr[j] * pi[i] - li[j] * pr[i])
    return acc


@_jit()
def _high_base(block: int, m: int, qs: NDArray[np.int64]) -> np.int64:
    """First index of high-pass block ``block``: its number spread over the free bits (every
    bit but ``0 .. m-1`` and the gate qubits ``qs``, ascending)."""
    base = np.int64(block) << m
    for g in qs:
        base = ((base >> g) << (g + 1)) | (base & ((1 << g) - 1))
    return base


@_jit()
def _offsets(qs: NDArray[np.int64]) -> NDArray[np.int64]:
    """Offset of each of the ``2^h`` runs of a high-pass block from its first index."""
    h = qs.shape[0]
    offs = np.zeros(1 << h, dtype=np.int64)
    for c in range(1 << h):
        o = 0
        for i in range(h):
            if c >> i & 1:
                o += 1 << qs[i]
        offs[c] = o
    return offs


@_jit(fastmath=True)
def low_forward(re: NDArray[np.float64], im: NDArray[np.float64], low: int,
                codes: NDArray[np.int64], qubits: NDArray[np.int64], cs: NDArray[np.float64],
                sns: NDArray[np.float64]) -> None:
    """Gates ``(codes, qubits, cs, sns)`` (all qubits ``< low``) in order, block by block of
    ``2^low`` contiguous amplitudes."""
    size = re.shape[0]
    blk = 1 << low
    for b in range(size >> low):
        base = np.int64(b) << low
        for g in range(codes.shape[0]):
            s = 1 << qubits[g]
            if s < _SMALL:
                _small(re, im, base, base + blk, s, codes[g], cs[g], sns[g])
                continue
            for a in range(base, base + blk, 2 * s):
                _pairs(re, im, a, s, s, codes[g], cs[g], sns[g])


@_jit(fastmath=True)
def high_forward(re: NDArray[np.float64], im: NDArray[np.float64], m: int,
                 codes: NDArray[np.int64], qubits: NDArray[np.int64], cs: NDArray[np.float64],
                 sns: NDArray[np.float64], qs: NDArray[np.int64]) -> None:
    """Gates on the high qubits ``qs`` (ascending; ``qubits`` is each gate's) in order, block
    by block of ``2^h`` runs of ``2^m`` amplitudes."""
    size = re.shape[0]
    h = qs.shape[0]
    run = 1 << m
    offs = _offsets(qs)
    for b in range(size >> (m + h)):
        base = _high_base(b, m, qs)
        for g in range(codes.shape[0]):
            s = 1 << qubits[g]
            for c in range(1 << h):
                if offs[c] & s:
                    continue
                _pairs(re, im, base + offs[c], s, run, codes[g], cs[g], sns[g])


@_jit(fastmath=True)
def low_backward(p: NDArray[np.float64], lam: NDArray[np.float64], low: int,
                 codes: NDArray[np.int64], qubits: NDArray[np.int64], cs: NDArray[np.float64],
                 sns: NDArray[np.float64], undo: bool, part: NDArray[np.float64]) -> None:
    """The terms of a low pass's gates on ``p, lam`` (each ``(2, 2^n)``): ``part[block, g]``
    = that block's ``Re <lam| -iG_g |p>``, every term at the same cut (the gates of one layer
    commute); then, when ``undo``, the gates un-applied to that block of ``lam`` alone while it
    is in cache (``p`` is left as it is)."""
    size = p.shape[1]
    blk = 1 << low
    pr = p[0]
    pi = p[1]
    lr = lam[0]
    li = lam[1]
    for b in range(size >> low):
        base = np.int64(b) << low
        for g in range(codes.shape[0]):
            s = 1 << qubits[g]
            if s < _SMALL:
                part[np.int64(b), g] = _small_terms(pr, pi, lr, li, base, base + blk, s,
                                                    codes[g])
                continue
            acc = 0.0
            for a in range(base, base + blk, 2 * s):
                acc += _terms(pr, pi, lr, li, a, s, s, codes[g])
            part[np.int64(b), g] = acc
        if not undo:
            continue
        for g in range(codes.shape[0]):
            s = 1 << qubits[g]
            if s < _SMALL:
                _small(lr, li, base, base + blk, s, codes[g], cs[g], -sns[g])
                continue
            for a in range(base, base + blk, 2 * s):
                _pairs(lr, li, a, s, s, codes[g], cs[g], -sns[g])


@_jit(fastmath=True)
def high_backward(p: NDArray[np.float64], lam: NDArray[np.float64], m: int,
                  codes: NDArray[np.int64], qubits: NDArray[np.int64], cs: NDArray[np.float64],
                  sns: NDArray[np.float64], qs: NDArray[np.int64], undo: bool,
                  part: NDArray[np.float64]) -> None:
    """:func:`low_backward` for a high pass (blocks as in :func:`high_forward`)."""
    size = p.shape[1]
    h = qs.shape[0]
    run = 1 << m
    offs = _offsets(qs)
    pr = p[0]
    pi = p[1]
    lr = lam[0]
    li = lam[1]
    for b in range(size >> (m + h)):
        base = _high_base(b, m, qs)
        for g in range(codes.shape[0]):
            s = 1 << qubits[g]
            acc = 0.0
            for c in range(1 << h):
                if offs[c] & s:
                    continue
                acc += _terms(pr, pi, lr, li, base + offs[c], s, run, codes[g])
            part[np.int64(b), g] = acc
        if not undo:
            continue
        for g in range(codes.shape[0]):
            s = 1 << qubits[g]
            for c in range(1 << h):
                if offs[c] & s:
                    continue
                _pairs(lr, li, base + offs[c], s, run, codes[g], cs[g], -sns[g])


@_jit()
def gather_pair(src: NDArray[np.float64], idx: NDArray[np.int64],
                dst: NDArray[np.float64]) -> None:
    """``dst[c, k] = src[c, idx[k]]`` for both parts (a basis-state permutation)."""
    sr = src[0]
    si = src[1]
    dr = dst[0]
    di = dst[1]
    for k in range(idx.shape[0]):
        j = idx[k]
        dr[k] = sr[j]
        di[k] = si[j]


@_jit()
def cvar_weights(x: NDArray[np.float64], order: NDArray[np.int64],
                 values: NDArray[np.float64], alpha: float, d: NDArray[np.float64]) -> float:
    """:func:`~hqcnbv.quantum.objectives.cvar_reweighted` of the state ``x = (re, im)`` into
    ``d`` (same arithmetic: the probabilities clipped at 0, their running sum in cost order,
    the boundary the first state whose running mass reaches ``alpha``); returns ``J_b``.
    Touches only the tail states (plus one pass zeroing ``d``)."""
    size = order.shape[0]
    d[:] = 0.0
    acc = 0.0
    jb = size - 1
    for j in range(size):
        k = order[j]
        pk = max(x[0, k] * x[0, k] + x[1, k] * x[1, k], 0.0)
        acc += pk
        if (acc - pk) + pk >= alpha:
            jb = j
            break
    vb = values[order[jb]]
    for j in range(jb):
        k = order[j]
        d[k] = (values[k] - vb) / alpha
    return vb



@_jit(fastmath=True)
def weighted_sum(x: NDArray[np.float64], d: NDArray[np.float64],
                 lam: NDArray[np.float64]) -> float:
    """``sum_k d_k |x_k|^2`` of the state ``x = (re, im)`` in one sweep (no temporaries), and
    ``lam = d x`` (the adjoint start ``O psi``) in the same sweep when ``lam`` has the shape
    of ``x`` (pass a ``(0, 0)`` array for the sum alone). Partial sums per chunk of
    :data:`_CHUNK` amplitudes, added in order: rounding as a pairwise sum's, not a running
    sum's over ``2^n`` terms."""
    size = x.shape[1]
    xr = x[0]
    xi = x[1]
    out = lam.shape[0] == 2
    total = 0.0
    for a in range(0, size, _CHUNK):
        b = min(a + _CHUNK, size)
        acc = 0.0
        if out:
            lr = lam[0]
            li = lam[1]
            for k in range(a, b):
                wr = d[k] * xr[k]
                wi = d[k] * xi[k]
                lr[k] = wr
                li[k] = wi
                acc += wr * xr[k] + wi * xi[k]
        else:
            for k in range(a, b):
                acc += d[k] * (xr[k] * xr[k] + xi[k] * xi[k])
        total += acc
    return total
