"""The compiled gate list of an ansatz (:class:`Program`: the arrays both implementations of the
``statevector`` engine run, the flat gate codes of :mod:`hqcnbv.quantum.engines._kernel` and
the per-segment matrices) and the batched NumPy simulator path (in :func:`apply_chunks`'s
Notes).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.ansatz import Ansatz, Block
from hqcnbv.quantum.engines import _kernel

__all__ = ["Program", "compilable", "chunk_krons", "apply_chunks", "H", "SDG", "I2"]

H = np.array([[1.0, 1.0], [1.0, -1.0]], dtype=np.complex128) / np.sqrt(2.0)
"""The Hadamard matrix."""
SDG = np.array([[1.0, 0.0], [0.0, -1j]], dtype=np.complex128)
"""``S^dagger``."""
I2 = np.eye(2, dtype=np.complex128)


def _mul2(x: NDArray[np.complex128], y: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """``x @ y`` for stacks of 2x2 matrices (explicit: far faster than matmul at this size)."""
    out = np.empty(np.broadcast_shapes(x.shape, y.shape), dtype=np.complex128)
    for i in (0, 1):
        for j in (0, 1):
            out[..., i, j] = x[..., i, 0] * y[..., 0, j] + x[..., i, 1] * y[..., 1, j]
    return out


def _kron_chain(mats: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """``M_{q-1} x ... x M_0`` of ``mats`` with shape ``(B, q, 2, 2)`` -> ``(B, 2^q, 2^q)``."""
    b, q = mats.shape[:2]
    k = mats[:, 0]
    for i in range(1, q):
        d = k.shape[1]
        k = (mats[:, i][:, :, None, :, None] * k[:, None, :, None, :]).reshape(b, 2 * d, 2 * d)
    return k


def _permutation(pairs: tuple[tuple[int, int], ...], n: int) -> NDArray[np.intp]:
    """Gather index ``g`` with ``(CNOTs psi)[k] = psi[g[k]]``."""
    ks = np.arange(1 << n, dtype=np.int64)
    f = ks.copy()
    for c, t in pairs:
        f ^= ((f >> c) & 1) << t
    inv = np.empty_like(ks)
    inv[f] = ks
    return inv.astype(np.intp)


_KERNEL_MIN_QUBITS = 6  # from here on the kernel uses its two memory layouts (see _kernel.py)
_RY_S = np.array([[0.0, -1.0], [1.0, 0.0]], dtype=np.complex128)  # R_y = cos I + sin (-iY)
_RX_S = np.array([[0.0, -1j], [-1j, 0.0]], dtype=np.complex128)  # R_x = cos I + sin (-iX)


class Program:
    """The compiled gate list of an ansatz.

    Single-qubit runs become segments ``s`` of at most ``J`` blocks; gate ``(s, j)`` on qubit
    ``q`` is ``A + cos(theta[idx]/2) Bc + sin(theta[idx]/2) Bs`` (identity-padded), so the
    matrices of every segment are built at once for the whole batch.
    """

    def __init__(self, ansatz: Ansatz) -> None:
        self.n = n = ansatz.n_qubits
        self.chunks = _chunks(n)
        segs: list[list[Block]] = []
        steps: list[tuple[str, int | NDArray[np.intp]]] = []
        pairs: tuple[tuple[int, int], ...] = ()
        if not compilable(ansatz):
            raise ConfigError("the compiled program covers h/ry/rx/cx blocks of scale 1 only "
                              "(run other ansatzes, e.g. QAOA, on the gate tape)",
                              field="ansatz")
        for blk in ansatz.blocks:
            if blk.kind == "cx":
                pairs += blk.pairs
                continue
            if pairs:
                steps.append(("perm", _permutation(pairs, n)))
                pairs = ()
            if not steps or steps[-1][0] != "rot":
                segs.append([])
                steps.append(("rot", len(segs) - 1))
            segs[-1].append(blk)
        if pairs:
            steps.append(("perm", _permutation(pairs, n)))
        n_seg = len(segs)
        n_j = max((len(g) for g in segs), default=1)
        a = np.zeros((n_seg, n_j, n, 2, 2), dtype=np.complex128)
        bc = np.zeros_like(a)
        bs = np.zeros_like(a)
        idx = np.zeros((n_seg, n_j, n), dtype=np.intp)
        kinds = np.zeros((n_seg, n_j, n), dtype=np.int8)  # the kernel's gate codes
        for si, seg in enumerate(segs):
            for j in range(n_j):
                if j >= len(seg):
                    a[si, j] = I2
                elif seg[j].kind == "h":
                    a[si, j] = H
                    kinds[si, j] = 1
                else:
                    kinds[si, j] = 2 if seg[j].kind == "ry" else 3
                    bc[si, j] = I2
                    bs[si, j] = _RY_S if seg[j].kind == "ry" else _RX_S
                    idx[si, j] = seg[j].params
        self._a, self._bc, self._bs, self._idx = a, bc, bs, idx
        # a leading permutation acts on |0...0> and changes nothing
        while steps and steps[0][0] == "perm":
            steps.pop(0)
        self.steps = steps
        # the same program as flat arrays for the compiled kernel (see _kernel.py)
        codes: list[tuple[int, int]] = []
        perms: list[NDArray[np.intp]] = []
        for kind, what in steps:
            if kind == "rot":
                codes.append((0, int(what)))  # type: ignore[arg-type]
            else:
                assert isinstance(what, np.ndarray)
                codes.append((1, len(perms)))
                perms.append(what)
        ks = np.arange(1 << n, dtype=np.int64)
        low = n // 2 if n >= _KERNEL_MIN_QUBITS else 0
        self.to_a = (ks >> low) | ((ks & ((1 << low) - 1)) << (n - low))  # A[k] = B[to_a[k]]
        self.to_b = ((ks << low) & ((1 << n) - 1)) | (ks >> (n - low))  # B[j] = A[to_b[j]]
        gathers = np.array([(p, self.to_a[p]) for p in perms], dtype=np.int64).reshape(
            len(perms), 2, 1 << n)
        # qubits whose last gate is a lone R_x (see _kernel.energies: dropped before an X
        # measurement)
        self.last_rx = np.zeros(n, dtype=bool)
        if steps and steps[-1][0] == "rot":
            last = kinds[int(steps[-1][1])]  # type: ignore[arg-type]
            self.last_rx = (np.count_nonzero(last, axis=0) == 1) & np.any(last == 3, axis=0)
        self.kernel_args = (kinds, idx.astype(np.int64),
                            np.array(codes, dtype=np.int64).reshape(len(codes), 2),
                            gathers, low, self.to_b, self.to_a)
        self._kron_segs = [int(w) for k, w in steps[1:] if k == "rot"]

    def run_kernel(self, thetas: NDArray[np.float64]) -> NDArray[np.complex128]:
        """:meth:`run` by the compiled kernel."""
        out = np.empty((thetas.shape[0], 1 << self.n), dtype=np.complex128)
        if not self.steps:
            out[:] = 0.0
            out[:, 0] = 1.0
            return out
        _kernel.states(np.ascontiguousarray(thetas, dtype=np.float64), *self.kernel_args, out)
        return out

    def run(self, thetas: NDArray[np.float64]) -> NDArray[np.complex128]:
        """States ``(B, 2^n)`` for parameter sets ``(B, P)`` (NumPy path)."""
        n = self.n
        b = thetas.shape[0]
        if not self.steps:
            psi = np.zeros((b, 1 << n), dtype=np.complex128)
            psi[:, 0] = 1.0
            return psi
        half = 0.5 * thetas[:, self._idx]  # (B, S, J, n)
        u = (self._a + np.cos(half)[..., None, None] * self._bc
             + np.sin(half)[..., None, None] * self._bs)
        m = u[:, :, 0]
        for j in range(1, u.shape[2]):
            m = _mul2(u[:, :, j], m)  # (B, S, n, 2, 2)
        first = int(self.steps[0][1])
        col = m[:, first, :, :, 0]  # (B, n, 2): first segment applied to |0>
        lo, mid, _ = self.chunks
        parts = []
        for q0, q1 in ((0, lo), (lo, lo + mid), (lo + mid, n)):  # product state per chunk
            v = col[:, q0]
            for q in range(q0 + 1, q1):
                v = (col[:, q][:, :, None] * v[:, None, :]).reshape(b, -1)
            parts.append(v)
        psi = ((parts[2][:, :, None, None] * parts[1][:, None, :, None])
               * parts[0][:, None, None, :]).reshape(b, 1 << n)
        ks = self._kron_segs
        if ks:
            sel = m[:, ks].swapaxes(0, 1).reshape(len(ks) * b, n, 2, 2)  # (S' B, n, 2, 2)
            kron = [k.reshape(len(ks), b, *k.shape[1:]) for k in chunk_krons(sel, self.chunks)]
        i = 0
        for kind, what in self.steps[1:]:
            if kind == "perm":
                assert isinstance(what, np.ndarray)
                psi = np.take(psi, what, axis=1)
                continue
            psi = apply_chunks(psi, kron[0][i], kron[1][i], kron[2][i], self.chunks)
            i += 1
        return psi


def compilable(ansatz: Any) -> bool:
    """Whether :class:`Program` covers the ansatz: only ``h``, ``ry``, ``rx`` and ``cx``
    blocks, every angle of scale 1."""
    return all(b.kind in ("h", "ry", "rx", "cx") and getattr(b, "scale", 1.0) == 1.0
               for b in ansatz.blocks)


def _chunks(n: int) -> tuple[int, int, int]:
    """Qubit counts ``(lo, mid, hi)`` of the three index chunks (lo = qubits 0 .. lo-1)."""
    third = n // 3
    return (n - 2 * third, third, third)


def chunk_krons(mats: NDArray[np.complex128], chunks: tuple[int, int, int]
                 ) -> tuple[NDArray[np.complex128], NDArray[np.complex128],
                            NDArray[np.complex128]]:
    """``(K_lo^T, K_mid, K_hi)`` of per-qubit matrices ``(B, n, 2, 2)``.

    ``K_lo^T`` is built as the Kronecker product of the transposes so that it is contiguous
    (BLAS wants contiguous operands).
    """
    lo, mid, _ = chunks
    k_lo_t = _kron_chain(np.ascontiguousarray(mats[:, :lo].swapaxes(-1, -2)))
    k_mid = _kron_chain(mats[:, lo:lo + mid])
    k_hi = _kron_chain(mats[:, lo + mid:])
    return k_lo_t, k_mid, k_hi


def apply_chunks(psi: NDArray[np.complex128], k_lo_t: NDArray[np.complex128],
                  k_mid: NDArray[np.complex128], k_hi: NDArray[np.complex128],
                  chunks: tuple[int, int, int]) -> NDArray[np.complex128]:
    """``(K_hi x K_mid x K_lo) psi`` for states ``(B, 2^n)`` as three batched matmuls.

    The state is viewed as ``(B, 2^hi, 2^mid, 2^lo)`` (index ``k = (h*2^mid + m)*2^lo + l``);
    the ``K`` have a leading batch axis ``B`` or none (the same matrices for every state).

    Notes
    -----
    How the NumPy path works (``n`` qubits, state index ``k`` with qubit ``i`` in bit ``i``):

    - The gate list (:attr:`Ansatz.blocks`) is cut into *segments* of single-qubit gates and
      *permutations*. Consecutive single-qubit blocks (``H``, the ``R_x`` of one layer and the
      ``R_y`` of the next) merge into one ``2x2`` matrix per qubit; consecutive CNOTs merge into
      one precomputed index permutation (a CNOT block maps basis states to basis states).
    - The first segment acts on ``|0...0>``, so it produces a product state directly.
    - Every other segment is applied as three batched matrix products: with the state viewed as
      ``(B, 2^hi, 2^mid, 2^lo)`` (qubits split into three chunks, ``(lo, mid, hi) = (4, 3, 3)``
      for 10 qubits, low qubits last), each chunk's Kronecker product of per-qubit matrices
      (``K_lo = M_{lo-1} x ... x M_0`` etc.) multiplies its axis. Three chunks instead of two
      halve the multiply-adds (``16 + 8 + 8`` instead of ``32 + 32`` per amplitude) and the
      Kronecker products are 5x smaller; measured faster on this workload.
    """
    lo, mid, hi = chunks
    b = psi.shape[0]
    n_h, n_m, n_l = 1 << hi, 1 << mid, 1 << lo
    s = np.matmul(psi.reshape(b, n_h * n_m, n_l), k_lo_t)
    # bring the middle chunk to the front so that K_mid is one (2^mid x 2^mid) @ (2^mid x
    # 2^(hi+lo)) product per state instead of 2^hi tiny ones (measured 14 % faster at B=64)
    s = s.reshape(b, n_h, n_m, n_l).transpose(0, 2, 1, 3).reshape(b, n_m, n_h * n_l)
    s = np.matmul(k_mid, s)
    s = s.reshape(b, n_m, n_h, n_l).transpose(0, 2, 1, 3).reshape(b, n_h, n_m * n_l)
    s = np.matmul(k_hi, s)
    return s.reshape(b, -1)
