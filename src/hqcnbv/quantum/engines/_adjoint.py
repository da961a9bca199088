"""Exact gradients by adjoint differentiation on the statevector simulator (the rule in
:func:`adjoint_gradient`'s Notes), and the gate tape it walks, a simulator of its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.engines._kernel import _jit
from hqcnbv.quantum.engines._program import _permutation

__all__ = ["Tape", "tape_of", "tape_states", "adjoint_gradient", "backward", "PauliApply"]

_H, _RY, _RX, _PERM, _PHASE = 0, 1, 2, 3, 4


@dataclass(frozen=True)
class Tape:
    """A gate list as flat arrays for the compiled kernels.

    Attributes
    ----------
    ops : ndarray of int64, shape (T, 3)
        ``(code, arg, param)`` per gate: code 0 ``H`` on qubit ``arg``; 1 ``R_y`` and 2
        ``R_x`` on qubit ``arg`` by angle ``scales[t] * theta[param]``; 3 the permutation
        ``perms[arg]`` (gather, ``psi'[k] = psi[perm[k]]``); 4 the phase
        ``exp(-i scales[t] theta[param] phases[arg])``.
    scales : ndarray of float, shape (T,)
    perms, inverse : ndarray of int64, shape (M, 2^n)
        Permutations and their inverses.
    phases : ndarray of float, shape (D, 2^n)
        Diagonals of the phase gates.
    n_qubits, n_params : int
    """

    ops: NDArray[np.int64]
    scales: NDArray[np.float64]
    perms: NDArray[np.int64]
    inverse: NDArray[np.int64]
    phases: NDArray[np.float64]
    n_qubits: int
    n_params: int


def tape_of(ansatz: Any, phases: NDArray[np.float64] | None = None) -> Tape:
    """The tape of an ansatz's blocks (``h``, ``ry``, ``rx``, ``cx`` and, with ``phases``,
    ``cost``: ``exp(-i scale theta phases)``).

    Blocks may carry a ``scale`` attribute (the angle is ``scale * theta``; default 1).

    Notes
    -----
    The tape is the ansatz's :attr:`Ansatz.blocks` expanded to one gate per qubit, with
    consecutive CNOT blocks merged into one basis-state permutation. It is also a simulator of its
    own (:func:`tape_states`), used for ansatzes the
    :class:`~hqcnbv.quantum.engines._program.Program` kernel does not cover (QAOA's cost layer).
    """
    n = int(ansatz.n_qubits)
    n_params = int(ansatz.n_params)
    ops: list[tuple[int, int, int]] = []
    scales: list[float] = []
    perms: list[NDArray[np.int64]] = []
    pairs: list[tuple[int, int]] = []
    diag = [] if phases is None else [np.asarray(phases, dtype=np.float64)]

    def flush() -> None:
        if pairs:
            perms.append(_permutation(tuple(pairs), n).astype(np.int64))
            ops.append((_PERM, len(perms) - 1, 0))
            scales.append(0.0)
            pairs.clear()

    for blk in ansatz.blocks:
        kind = blk.kind
        scale = float(getattr(blk, "scale", 1.0))
        if kind == "cx":
            pairs.extend(blk.pairs)
            continue
        flush()
        if kind == "h":
            ops.extend((_H, q, 0) for q in range(n))
            scales.extend([0.0] * n)
        elif kind in ("ry", "rx"):
            code = _RY if kind == "ry" else _RX
            ops.extend((code, q, int(k)) for q, k in enumerate(blk.params))
            scales.extend([scale] * len(blk.params))
        elif kind == "cost":
            if not diag:
                raise ConfigError("a cost layer needs the cost's diagonal", field="ansatz")
            ops.append((_PHASE, 0, int(blk.params[0])))
            scales.append(scale)
        else:
            raise ConfigError(f"unknown block kind {kind!r}", field="ansatz")
    flush()
    size = 1 << n
    return Tape(ops=np.array(ops, dtype=np.int64).reshape(len(ops), 3),
                scales=np.array(scales, dtype=np.float64),
                perms=np.array(perms, dtype=np.int64).reshape(len(perms), size),
                inverse=np.array([np.argsort(p) for p in perms], dtype=np.int64).reshape(
                    len(perms), size),
                phases=np.array(diag, dtype=np.float64).reshape(len(diag), size),
                n_qubits=n, n_params=n_params)


@_jit(fastmath=True)
def _pair_op(re: NDArray[np.float64], im: NDArray[np.float64], q: int, code: int,
             c: float, sn: float) -> None:
    """Apply ``H`` (code 0), ``[[c, -sn], [sn, c]]`` (1: ``R_y``) or ``[[c, -i sn], [-i sn,
    c]]`` (2: ``R_x``) to qubit ``q`` of the state ``re + i im`` in place."""
    s = 1 << q
    size = re.shape[0]
    if code == _H:
        r = 1.0 / math.sqrt(2.0)
        for blk in range(0, size, 2 * s):
            for a in range(blk, blk + s):
                xr, xi, yr, yi = re[a], im[a], re[a + s], im[a + s]
                re[a], im[a] = r * (xr + yr), r * (xi + yi)
                re[a + s], im[a + s] = r * (xr - yr), r * (xi - yi)
    elif code == _RY:
        for blk in range(0, size, 2 * s):
            for a in range(blk, blk + s):
                xr, xi, yr, yi = re[a], im[a], re[a + s], im[a + s]
                re[a], im[a] = c * xr - sn * yr, c * xi - sn * yi
                re[a + s], im[a + s] = sn * xr + c * yr, sn * xi + c * yi
    else:
        for blk in range(0, size, 2 * s):
            for a in range(blk, blk + s):
                xr, xi, yr, yi = re[a], im[a], re[a + s], im[a + s]
                re[a], im[a] = c * xr + sn * yi, c * xi - sn * yr
                re[a + s], im[a + s] = c * yr + sn * xi, c * yi - sn * xr


@_jit()
def _gather2(x: NDArray[np.float64], idx: NDArray[np.int64], work: NDArray[np.float64]) -> None:
    """``x[c, k] <- x[c, idx[k]]`` for both parts (``work``: scratch ``(2, 2^n)``)."""
    for k in range(idx.shape[0]):
        j = idx[k]
        work[0, k] = x[0, j]
        work[1, k] = x[1, j]
    x[:] = work


@_jit(fastmath=True)
def _phase(x: NDArray[np.float64], d: NDArray[np.float64], angle: float) -> None:
    """``x <- exp(-i angle d) x`` elementwise."""
    for k in range(d.shape[0]):
        c, sn = math.cos(angle * d[k]), math.sin(angle * d[k])
        xr, xi = x[0, k], x[1, k]
        x[0, k] = c * xr + sn * xi
        x[1, k] = c * xi - sn * xr


@_jit()
def _forward(theta: NDArray[np.float64], ops: NDArray[np.int64], scales: NDArray[np.float64],
             perms: NDArray[np.int64], phases: NDArray[np.float64],
             x: NDArray[np.float64], work: NDArray[np.float64]) -> None:
    """Run the tape on ``|0...0>`` into ``x = (re, im)`` (``work``: scratch, same shape)."""
    x[:] = 0.0
    x[0, 0] = 1.0
    for t in range(ops.shape[0]):
        code, arg, k = ops[t, 0], ops[t, 1], ops[t, 2]
        if code <= _RX:
            h = 0.5 * scales[t] * theta[k]
            _pair_op(x[0], x[1], arg, code, math.cos(h), math.sin(h))
        elif code == _PERM:
            _gather2(x, perms[arg], work)
        else:
            _phase(x, phases[arg], scales[t] * theta[k])


@_jit()
def _states(thetas: NDArray[np.float64], ops: NDArray[np.int64], scales: NDArray[np.float64],
            perms: NDArray[np.int64], phases: NDArray[np.float64],
            out: NDArray[np.complex128]) -> None:
    size = out.shape[1]
    x = np.empty((2, size))
    work = np.empty((2, size))
    for b in range(thetas.shape[0]):
        _forward(thetas[b], ops, scales, perms, phases, x, work)
        for k in range(size):
            out[b, k] = complex(x[0, k], x[1, k])


@_jit(fastmath=True)
def _rot_grad(p: NDArray[np.float64], lam: NDArray[np.float64], q: int, code: int, c: float,
              sn: float) -> float:
    """``Re <lam| -iG |p>`` for ``G = Y`` (code 1) or ``X`` (2) on qubit ``q``, then the gate
    ``exp(-i angle G / 2)`` (``c, sn`` of half the angle) un-applied to both states."""
    s = 1 << q
    size = p.shape[1]
    pr, pi, lr, li = p[0], p[1], lam[0], lam[1]
    acc = 0.0
    if code == _RY:
        for blk in range(0, size, 2 * s):
            for a in range(blk, blk + s):
                b = a + s
                # -iY = [[0, -1], [1, 0]]: Re(conj(l_b) p_a - conj(l_a) p_b)
                acc += (lr[b] * pr[a] + li[b] * pi[a]) - (lr[a] * pr[b] + li[a] * pi[b])
                xr, xi, yr, yi = pr[a], pi[a], pr[b], pi[b]
                pr[a], pi[a] = c * xr + sn * yr, c * xi + sn * yi  # R_y(-angle)
                pr[b], pi[b] = c * yr - sn * xr, c * yi - sn * xi
                xr, xi, yr, yi = lr[a], li[a], lr[b], li[b]
                lr[a], li[a] = c * xr + sn * yr, c * xi + sn * yi
                lr[b], li[b] = c * yr - sn * xr, c * yi - sn * xi
    else:
        for blk in range(0, size, 2 * s):
            for a in range(blk, blk + s):
                b = a + s
                # -iX: Im(conj(l_a) p_b + conj(l_b) p_a)
                acc += (lr[a] * pi[b] - li[a] * pr[b]) + (lr[b] * pi[a] - li[b] * pr[a])
                xr, xi, yr, yi = pr[a], pi[a], pr[b], pi[b]
                pr[a], pi[a] = c * xr - sn * yi, c * xi + sn * yr  # R_x(-angle)
                pr[b], pi[b] = c * yr - sn * xi, c * yi + sn * xr
                xr, xi, yr, yi = lr[a], li[a], lr[b], li[b]
                lr[a], li[a] = c * xr - sn * yi, c * xi + sn * yr
                lr[b], li[b] = c * yr - sn * xi, c * yi + sn * xr
    return acc


@_jit(fastmath=True)
def _phase_grad(p: NDArray[np.float64], lam: NDArray[np.float64], d: NDArray[np.float64],
                angle: float) -> float:
    """``sum_k d_k Im(conj(lam_k) p_k)``, then ``exp(-i angle d)`` un-applied to both."""
    acc = 0.0
    for k in range(d.shape[0]):
        acc += d[k] * (lam[0, k] * p[1, k] - lam[1, k] * p[0, k])
    _phase(p, d, -angle)
    _phase(lam, d, -angle)
    return acc


@_jit()
def _backward(theta: NDArray[np.float64], ops: NDArray[np.int64], scales: NDArray[np.float64],
              inverse: NDArray[np.int64], phases: NDArray[np.float64],
              phi: NDArray[np.float64], lam: NDArray[np.float64],
              grad: NDArray[np.float64]) -> None:
    """The backward sweep of :func:`adjoint_gradient`'s Notes on ``phi = (re, im)`` and ``lam``
    (both consumed)."""
    work = np.empty_like(phi)
    grad[:] = 0.0
    for t in range(ops.shape[0] - 1, -1, -1):
        code, arg, k = ops[t, 0], ops[t, 1], ops[t, 2]
        if code == _H:
            _pair_op(phi[0], phi[1], arg, _H, 0.0, 0.0)
            _pair_op(lam[0], lam[1], arg, _H, 0.0, 0.0)
        elif code <= _RX:
            h = 0.5 * scales[t] * theta[k]
            grad[k] += scales[t] * _rot_grad(phi, lam, arg, code, math.cos(h), math.sin(h))
        elif code == _PERM:
            _gather2(phi, inverse[arg], work)
            _gather2(lam, inverse[arg], work)
        else:
            grad[k] += 2.0 * scales[t] * _phase_grad(phi, lam, phases[arg],
                                                      scales[t] * theta[k])


def tape_states(tape: Tape, thetas: NDArray[np.float64]) -> NDArray[np.complex128]:
    """Statevectors ``(B, 2^n)`` of the tape at parameter sets ``(B, P)``."""
    a = np.ascontiguousarray(np.atleast_2d(thetas), dtype=np.float64)
    out = np.empty((a.shape[0], 1 << tape.n_qubits), dtype=np.complex128)
    _states(a, tape.ops, tape.scales, tape.perms, tape.phases, out)
    return out


def backward(tape: Tape, theta: NDArray[np.float64], psi: NDArray[np.complex128],
             o_psi: NDArray[np.complex128]) -> NDArray[np.float64]:
    """``d <psi|O|psi> / d theta`` from ``psi`` and ``O psi`` (neither is modified)."""
    grad = np.empty(tape.n_params)
    _backward(np.ascontiguousarray(theta, dtype=np.float64), tape.ops, tape.scales,
              tape.inverse, tape.phases, np.stack([psi.real, psi.imag]),
              np.stack([o_psi.real, o_psi.imag]), grad)
    return grad


def adjoint_gradient(tape: Tape, theta: NDArray[np.float64], diagonal: NDArray[np.float64],
                     psi: NDArray[np.complex128] | None = None
                     ) -> tuple[float, NDArray[np.float64]]:
    r"""``(<psi|D|psi>, gradient)`` for a diagonal observable ``D`` (``psi``: the state at
    ``theta`` if already computed).

    Notes
    -----
    For ``|psi(theta)> = U_T ... U_1 |0>`` and a Hermitian observable ``O``, with ``phi_t`` the
    state after gate ``t`` and ``lambda_t = U_{t+1}^dagger ... U_T^dagger O |psi>``,

    .. math:: \partial_\theta \langle\psi|O|\psi\rangle
              = \sum_{t:\ \theta \in U_t} 2\,\mathrm{Re}\,\langle\lambda_t|(\partial U_t)\,
                \phi_{t-1}\rangle.

    Every parametrised gate here is ``exp(-i s theta G / 2)`` with ``G`` a Pauli (``R_y``: ``Y``,
    ``R_x``: ``X``) or ``exp(-i s theta D)`` with ``D`` diagonal (the QAOA cost layer), so
    ``(partial U_t) phi_{t-1} = -i (s/2) G phi_t`` (resp. ``-i s D phi_t``) and the term is
    ``s Re <lambda_t| -i G |phi_t>`` (resp. ``2 s sum_k D_k Im(conj(lambda_k) phi_k)``).
    One backward sweep (Jones and Gacon, arXiv:2009.02823) walks the gates from last to first,
    takes each term from the pair ``(phi_t, lambda_t)`` and un-applies the gate to both: one
    forward pass, ``O|psi>`` and one fused backward pass over the gate list, whatever the number
    of parameters (parameter shift needs ``2 P`` circuit runs).
    """
    if psi is None:
        psi = tape_states(tape, theta)[0]
    o_psi = diagonal * psi
    value = float(np.real(np.vdot(psi, o_psi)))
    return value, backward(tape, theta, psi, o_psi)


class PauliApply:
    """``O psi`` for a Pauli sum ``O`` in symplectic form (the adjoint's starting vector).

    Terms are grouped by X-mask ``m`` with ``w_m(k) = sum_j c_j i^{|x_j & z_j|}
    (-1)^{|z_j & k|}``, so ``(O psi)[k ^ m] += w_m(k) psi[k]``.

    Parameters
    ----------
    terms : PauliTerms
    """

    def __init__(self, terms: Any) -> None:
        n = int(terms.n_qubits)
        ks = np.arange(1 << n, dtype=np.int64)
        masks = sorted(set(terms.x.tolist()))
        self._idx = np.array([ks ^ m for m in masks], dtype=np.intp).reshape(len(masks), -1)
        w = np.zeros((len(masks), 1 << n), dtype=np.complex128)
        for i, m in enumerate(masks):
            for j in np.flatnonzero(terms.x == m):
                z = int(terms.z[j])
                phase = 1j ** int(np.bitwise_count(np.int64(m & z)))
                w[i] += terms.coeffs[j] * phase * (1.0 - 2.0 * (np.bitwise_count(ks & z) & 1))
        self._w = w

    def __call__(self, psi: NDArray[np.complex128]) -> NDArray[np.complex128]:
        out = np.zeros_like(psi)
        for idx, w in zip(self._idx, self._w, strict=True):
            out[idx] += w * psi  # k ^ m is a permutation: no repeated index
        return out
