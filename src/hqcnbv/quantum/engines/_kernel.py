"""Compiled (numba) kernels of the ``statevector`` engine: one parameter set at a time, the whole
circuit and the energy in one call, no Python in the loop (at the optimiser's batch sizes the
NumPy path spends most of its time in array operations rather than arithmetic). The program
representation is in :func:`_run`'s Notes; compiled code is cached as
:mod:`hqcnbv.foundation.jit` says (a user directory, never the package).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hqcnbv.foundation.jit import CACHE_DIR, jit

__all__ = ["energies", "states", "CACHE_DIR"]

_jit = jit


@_jit()
def _segment_matrices(theta: NDArray[np.float64], kinds: NDArray[np.int8],
                      index: NDArray[np.int64], out: NDArray[np.complex128]) -> None:
    """``out[s, q]`` = product of the gates of segment ``s`` on qubit ``q`` (2x2)."""
    n_seg, n_j, n = kinds.shape
    r = 1.0 / math.sqrt(2.0)
    for s in range(n_seg):
        for q in range(n):
            m00, m01, m10, m11 = 1.0 + 0j, 0j, 0j, 1.0 + 0j
            for j in range(n_j):
                k = kinds[s, j, q]
                if k == 0:
                    continue
                if k == 1:
                    g00, g01, g10, g11 = r + 0j, r + 0j, r + 0j, -r + 0j
                else:
                    h = 0.5 * theta[index[s, j, q]]
                    c, si = math.cos(h), math.sin(h)
                    if k == 2:
                        g00, g01, g10, g11 = c + 0j, -si + 0j, si + 0j, c + 0j
                    else:
                        g00, g01, g10, g11 = c + 0j, -1j * si, -1j * si, c + 0j
                m00, m01, m10, m11 = (g00 * m00 + g01 * m10, g00 * m01 + g01 * m11,
                                      g10 * m00 + g11 * m10, g10 * m01 + g11 * m11)
            out[s, q, 0, 0] = m00
            out[s, q, 0, 1] = m01
            out[s, q, 1, 0] = m10
            out[s, q, 1, 1] = m11


@_jit()
def _product_state(mats: NDArray[np.complex128], re: NDArray[np.float64],
                   im: NDArray[np.float64]) -> None:
    """``re + i im`` = the product state ``(x_q M_q)|0...0>`` of per-qubit matrices
    ``(n, 2, 2)``."""
    n = mats.shape[0]
    re[0] = 1.0
    im[0] = 0.0
    size = 1
    for q in range(n):
        a0r, a0i = mats[q, 0, 0].real, mats[q, 0, 0].imag
        a1r, a1i = mats[q, 1, 0].real, mats[q, 1, 0].imag
        for k in range(size):
            xr, xi = re[k], im[k]
            re[k + size] = a1r * xr - a1i * xi
            im[k + size] = a1r * xi + a1i * xr
            re[k] = a0r * xr - a0i * xi
            im[k] = a0r * xi + a0i * xr
        size *= 2


@_jit(inline="always")
def _halves(re: NDArray[np.float64], im: NDArray[np.float64], blk: int, s: int
            ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                       NDArray[np.float64]]:
    """Views of the pair halves of block ``blk``: amplitudes ``blk .. blk+s`` (bit clear) and
    ``blk+s .. blk+2s`` (bit set), real and imaginary parts."""
    return re[blk:blk + s], im[blk:blk + s], re[blk + s:blk + 2 * s], im[blk + s:blk + 2 * s]


@_jit(fastmath=True)
def _butterfly(re: NDArray[np.float64], im: NDArray[np.float64], s: int,
               u: NDArray[np.complex128]) -> None:
    """Apply the 2x2 matrix ``u`` to the memory bit of stride ``s`` in place.

    The inner loop runs over ``s`` contiguous amplitudes (vectorised when ``s >= 8``).
    """
    size = re.shape[0]
    u00r, u00i = u[0, 0].real, u[0, 0].imag
    u01r, u01i = u[0, 1].real, u[0, 1].imag
    u10r, u10i = u[1, 0].real, u[1, 0].imag
    u11r, u11i = u[1, 1].real, u[1, 1].imag
    for blk in range(0, size, 2 * s):
        a_r, a_i, b_r, b_i = _halves(re, im, blk, s)
        for k in range(s):
            ar, ai, br, bi = a_r[k], a_i[k], b_r[k], b_i[k]
            a_r[k] = u00r * ar - u00i * ai + u01r * br - u01i * bi
            a_i[k] = u00r * ai + u00i * ar + u01r * bi + u01i * br
            b_r[k] = u10r * ar - u10i * ai + u11r * br - u11i * bi
            b_i[k] = u10r * ai + u10i * ar + u11r * bi + u11i * br


@_jit(fastmath=True)
def _hadamard(re: NDArray[np.float64], im: NDArray[np.float64], s: int) -> None:
    """Apply ``H`` to the memory bit of stride ``s`` in place (a fifth of the flops of a
    general 2x2 matrix)."""
    size = re.shape[0]
    r = 1.0 / math.sqrt(2.0)
    for blk in range(0, size, 2 * s):
        a_r, a_i, b_r, b_i = _halves(re, im, blk, s)
        for k in range(s):
            ar, ai, br, bi = a_r[k], a_i[k], b_r[k], b_i[k]
            a_r[k] = r * (ar + br)
            a_i[k] = r * (ai + bi)
            b_r[k] = r * (ar - br)
            b_i[k] = r * (ai - bi)


@_jit(fastmath=True)
def _butterfly_real(re: NDArray[np.float64], im: NDArray[np.float64], s: int,
                    u00: float, u01: float, u10: float, u11: float) -> None:
    """:func:`_butterfly` for a real matrix (``R_y``; half the flops)."""
    size = re.shape[0]
    for blk in range(0, size, 2 * s):
        a_r, a_i, b_r, b_i = _halves(re, im, blk, s)
        for k in range(s):
            ar, ai, br, bi = a_r[k], a_i[k], b_r[k], b_i[k]
            a_r[k] = u00 * ar + u01 * br
            a_i[k] = u00 * ai + u01 * bi
            b_r[k] = u10 * ar + u11 * br
            b_i[k] = u10 * ai + u11 * bi


@_jit(fastmath=True)
def _butterfly_rx(re: NDArray[np.float64], im: NDArray[np.float64], s: int, c: float,
                  sn: float) -> None:
    """:func:`_butterfly` for ``[[c, -i sn], [-i sn, c]]`` (``R_x``; half the flops)."""
    size = re.shape[0]
    for blk in range(0, size, 2 * s):
        a_r, a_i, b_r, b_i = _halves(re, im, blk, s)
        for k in range(s):
            ar, ai, br, bi = a_r[k], a_i[k], b_r[k], b_i[k]
            a_r[k] = c * ar + sn * bi
            a_i[k] = c * ai - sn * br
            b_r[k] = c * br + sn * ai
            b_i[k] = c * bi - sn * ar


@_jit()
def _transpose(src: NDArray[np.float64], dst: NDArray[np.float64], n_r: int, n_c: int) -> None:
    """``dst[c, j * n_r + i] = src[c, i * n_c + j]``: the state viewed as an ``n_r x n_c``
    matrix, transposed (the switch between the two memory layouts)."""
    for part in range(2):
        a = src[part]
        b = dst[part]
        for i in range(n_r):
            row = a[i * n_c:(i + 1) * n_c]
            for j in range(n_c):
                b[j * n_r + i] = row[j]


@_jit()
def _gather(src: NDArray[np.float64], idx: NDArray[np.int64],
            dst: NDArray[np.float64]) -> None:
    """``dst[c, k] = src[c, idx[k]]`` for the real (c = 0) and imaginary (c = 1) parts."""
    sr, si = src[0], src[1]
    dr, di = dst[0], dst[1]
    for k in range(idx.shape[0]):
        j = idx[k]
        dr[k] = sr[j]
        di[k] = si[j]


@_jit()
def _apply_phase(x: NDArray[np.float64], mats: NDArray[np.complex128], layout: int,
                 low: int) -> None:
    """Apply the matrices of the qubits whose stride in ``layout`` is at least ``2^low``
    (identities skipped; Hadamards, real matrices and ``R_x`` by their cheaper butterflies).
    Fusing two or three qubits into one pass was measured no faster: the butterflies are
    compute-bound."""
    n = mats.shape[0]
    r = 1.0 / math.sqrt(2.0)
    for q in range(n):
        if (q < low) != (layout == 1):
            continue
        u = mats[q]
        if u[0, 1] == 0 and u[1, 0] == 0 and u[0, 0] == 1 and u[1, 1] == 1:
            continue
        s = 1 << (q if layout == 0 else (q - low if q >= low else n - low + q))
        if u[0, 0] == r and u[0, 1] == r and u[1, 0] == r and u[1, 1] == -r:
            _hadamard(x[0], x[1], s)
        elif (u[0, 0].imag == 0 and u[0, 1].imag == 0 and u[1, 0].imag == 0
              and u[1, 1].imag == 0):
            _butterfly_real(x[0], x[1], s, u[0, 0].real, u[0, 1].real, u[1, 0].real,
                            u[1, 1].real)
        elif (u[0, 0] == u[1, 1] and u[0, 1] == u[1, 0] and u[0, 0].imag == 0
              and u[0, 1].real == 0):
            _butterfly_rx(x[0], x[1], s, u[0, 0].real, -u[0, 1].imag)
        else:
            _butterfly(x[0], x[1], s, u)


@_jit()
def _apply_layer(buf: NDArray[np.float64], cur: int, layout: int, mats: NDArray[np.complex128],
                 low: int, to_b: NDArray[np.int64], to_a: NDArray[np.int64]
                 ) -> tuple[int, int]:
    """Apply one 2x2 matrix per qubit (``mats (n, 2, 2)``) to the state ``buf[cur]``.

    Two memory layouts of the state: ``A`` (0; qubit ``q`` at memory bit ``q``) and ``B`` (1;
    the index rotated right by ``low`` bits, so qubit ``q < low`` sits at memory bit
    ``n - low + q`` and qubit ``q >= low`` at bit ``q - low``; i.e. ``B`` is ``A`` viewed as a
    ``2^(n-low) x 2^low`` matrix and transposed). Every qubit is applied in the layout where
    its stride is at least ``2^low``, with one transposition (into the other buffer) between.
    Returns the new ``(cur, layout)``.
    """
    _apply_phase(buf[cur], mats, layout, low)
    if low == 0:
        return cur, layout
    n_lo, n_hi = 1 << low, to_b.shape[0] >> low
    if layout == 0:  # A viewed as (2^(n-low), 2^low) -> B = its transpose (see to_b)
        _transpose(buf[cur], buf[1 - cur], n_hi, n_lo)
    else:
        _transpose(buf[cur], buf[1 - cur], n_lo, n_hi)
    cur, layout = 1 - cur, 1 - layout
    _apply_phase(buf[cur], mats, layout, low)
    return cur, layout


@_jit()
def _run(theta: NDArray[np.float64], kinds: NDArray[np.int8], index: NDArray[np.int64],
         steps: NDArray[np.int64], n_steps: int, perms: NDArray[np.int64], low: int,
         to_b: NDArray[np.int64], to_a: NDArray[np.int64], mats: NDArray[np.complex128],
         buf: NDArray[np.float64]) -> tuple[int, int]:
    """The first ``n_steps`` steps for one parameter set into ``buf[cur]`` (``buf (2, 2,
    2^n)``: two buffers of real and imaginary parts); returns ``(cur, layout)`` (layout 0 = A,
    1 = B). Fills ``mats`` with every segment's matrices.

    ``perms[p, layout]`` is permutation ``p`` as a gather from that layout into ``A``.

    Notes
    -----
    Representation (shared with the NumPy path; see
    :class:`hqcnbv.quantum.engines._program.Program`):

    - ``kinds[s, j, q]`` / ``index[s, j, q]``: gate ``j`` of single-qubit segment ``s`` on qubit
      ``q`` is the identity (0), ``H`` (1), ``R_y(theta[index])`` (2) or ``R_x(theta[index])``
      (3); the gates of a segment act in ``j`` order.
    - ``steps[t] = (kind, arg)``: segment ``arg`` (kind 0) or gather permutation ``perms[arg]``
      (kind 1, ``psi'[k] = psi[perm[k]]``). The first step is a segment acting on ``|0...0>``.
    - The state is held as separate real and imaginary arrays, in one of two memory layouts (the
      natural index, or the index rotated by ``low = n // 2`` bits; see :func:`_apply_layer`), so
      that every butterfly runs over contiguous runs of at least ``2^low`` amplitudes, which the
      compiler vectorises; the layout switch is a transposition, and each CNOT permutation
      gathers from either layout into the natural one.
    """
    _segment_matrices(theta, kinds, index, mats)
    cur, layout = 0, 0
    _product_state(mats[steps[0, 1]], buf[0, 0], buf[0, 1])
    for t in range(1, n_steps):
        arg = steps[t, 1]
        if steps[t, 0] == 1:
            _gather(buf[cur], perms[arg, layout], buf[1 - cur])
            cur, layout = 1 - cur, 0
        else:
            cur, layout = _apply_layer(buf, cur, layout, mats[arg], low, to_b, to_a)
    return cur, layout


@_jit()
def energies(thetas: NDArray[np.float64], kinds: NDArray[np.int8], index: NDArray[np.int64],
             steps: NDArray[np.int64], perms: NDArray[np.int64], low: int,
             to_b: NDArray[np.int64], to_a: NDArray[np.int64], constant: float,
             has_rot: NDArray[np.int8], rot: NDArray[np.complex128], drop: NDArray[np.int8],
             weights: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """Exact energies of a batch ``thetas (B, P)`` into ``out (B,)``.

    ``weights[g, layout]`` is group ``g``'s weight vector in that memory layout. When the
    circuit ends with a single-qubit segment (it does for every ansatz here), each group's
    basis rotation is multiplied into that last segment's matrices, so the last layer is
    applied once per group instead of once plus once per rotated group. Where
    ``drop[g, q]`` is set (the caller's promise: the last segment's gate on ``q`` is an
    ``R_x`` and group ``g`` measures ``q`` in the X basis) the ``R_x`` is left out:
    ``H R_x(phi) = R_z(phi) H`` and the final diagonal ``R_z`` phases change no
    probability.

    Notes
    -----
    Energy: ``E = c_0 + sum_g sum_k |(R_g psi)[k]|^2 w_g[k]`` over qubit-wise commuting groups
    ``g``; ``R_g`` is one ``2x2`` matrix per qubit (``rot[g, q]``; ``has_rot[g] = 0`` for the
    all-Z group, which needs no rotation). The hand-written kernel exists because SPSA evaluates 3
    parameter sets per iteration, where the NumPy path's ~60 array operations per call dominate.
    """
    size = to_b.shape[0]
    n = rot.shape[1]
    n_groups = weights.shape[0]
    mats = np.empty((kinds.shape[0], n, 2, 2), dtype=np.complex128)
    fused = np.empty((n, 2, 2), dtype=np.complex128)
    buf = np.empty((2, 2, size))
    work = np.empty((2, 2, size))
    n_steps = steps.shape[0]
    fuse = n_steps > 1 and steps[n_steps - 1, 0] == 0
    for b in range(thetas.shape[0]):
        cur, layout = _run(thetas[b], kinds, index, steps, n_steps - 1 if fuse else n_steps,
                           perms, low, to_b, to_a, mats, buf)
        e = constant
        for g in range(n_groups):
            if fuse:
                last = mats[steps[n_steps - 1, 1]]
                for q in range(n):
                    if not has_rot[g]:
                        fused[q] = last[q]
                    elif drop[g, q]:
                        fused[q] = rot[g, q]
                    else:
                        fused[q] = rot[g, q] @ last[q]
            elif not has_rot[g]:
                e += _dot(buf[cur], weights[g, layout])
                continue
            else:
                fused[:] = rot[g]
            if g == n_groups - 1:  # the last group may use the state itself
                c, lay = _apply_layer(buf, cur, layout, fused, low, to_b, to_a)
                e += _dot(buf[c], weights[g, lay])
            else:
                work[0] = buf[cur]
                c, lay = _apply_layer(work, 0, layout, fused, low, to_b, to_a)
                e += _dot(work[c], weights[g, lay])
        out[b] = e


@_jit(fastmath=True)
def _dot(x: NDArray[np.float64], w: NDArray[np.float64]) -> float:
    """``sum_k |x[k]|^2 w[k]`` of a state held as ``x = (re, im)``."""
    re, im = x[0], x[1]
    acc = 0.0
    for k in range(re.shape[0]):
        acc += (re[k] * re[k] + im[k] * im[k]) * w[k]
    return acc


@_jit()
def states(thetas: NDArray[np.float64], kinds: NDArray[np.int8], index: NDArray[np.int64],
           steps: NDArray[np.int64], perms: NDArray[np.int64], low: int,
           to_b: NDArray[np.int64], to_a: NDArray[np.int64], out: NDArray[np.complex128]) -> None:
    """Statevectors of a batch ``thetas (B, P)`` into ``out (B, 2^n)`` (natural order)."""
    size = to_b.shape[0]
    n = index.shape[2]
    mats = np.empty((kinds.shape[0], n, 2, 2), dtype=np.complex128)
    buf = np.empty((2, 2, size))
    for b in range(thetas.shape[0]):
        cur, layout = _run(thetas[b], kinds, index, steps, steps.shape[0], perms, low, to_b,
                           to_a, mats, buf)
        if layout == 1:
            _gather(buf[cur], to_a, buf[1 - cur])
            cur = 1 - cur
        for k in range(size):
            out[b, k] = complex(buf[cur, 0, k], buf[cur, 1, k])
