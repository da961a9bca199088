"""A fast exact simulator of the HQC ansatz family, batched over parameter vectors.

Two implementations of the same program (option ``kernel``): the compiled kernel of
:mod:`hqcnbv.quantum.engines._kernel` (default; one parameter set at a time, the whole circuit
and the energy in one call) and the batched NumPy path described here, kept as the reference
the benchmarks compare with. Both agree with Qiskit to 1e-10 (tested).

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
- Energies are evaluated on the Pauli terms directly, two exact ways (option ``energy``):
  ``"masks"`` groups terms by X-mask ``m`` with a precomputed weight
  ``w_m(k) = sum_j c_j i^{|x_j & z_j|} (-1)^{|z_j & k|}``, so
  ``E = sum_m sum_k conj(psi[k ^ m]) w_m(k) psi[k]``; ``"groups"`` rotates the state once per
  qubit-wise commuting group (``H`` for X, ``H S^dagger`` for Y) and takes
  ``E = c_0 + sum_g sum_k |(R_g psi)[k]|^2 v_g(k)`` with ``v_g(k) = sum_j c_j (-1)^{|s_j & k|}``.
  The HQC Hamiltonian (Z, ZZ, X, XX terms) has two groups, so ``"auto"`` picks groups.

Optional finite-shot emulation (``shots``): the terms are split into qubit-wise commuting
groups (for the HQC Hamiltonian: one all-Z group and one all-X group), and for each group and
parameter set ``shots`` outcomes are drawn (one multinomial draw) in the rotated basis (``H``
for X, ``S^dagger`` then ``H`` for Y), as hardware would; each term is estimated by the mean of its
``+-1`` eigenvalue. Identity terms are exact. The draws come from the ``seed`` option or the
``rng`` passed to :meth:`StatevectorEngine.prepare`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice
from hqcnbv.quantum.ansatz import Ansatz, Block
from hqcnbv.quantum.engines import _kernel
from hqcnbv.quantum.engines.base import (
    check_problem,
    check_shots,
    check_thetas,
    measurement_groups,
    pauli_terms,
    resolve_rng,
    sample_counts,
)

__all__ = ["KERNELS", "StatevectorOptions", "StatevectorEngine", "StatevectorProblem",
           "simulate"]

KERNELS: tuple[str, ...] = ("numba", "numpy")
"""Implementations of the simulator: the compiled kernel (default) and the NumPy path."""

_H = np.array([[1.0, 1.0], [1.0, -1.0]], dtype=np.complex128) / np.sqrt(2.0)
_SDG = np.array([[1.0, 0.0], [0.0, -1j]], dtype=np.complex128)


@dataclass(frozen=True)
class StatevectorOptions(OptionsMixin):
    """Options of the ``statevector`` engine.

    Parameters
    ----------
    shots : int, optional
        None (default): exact energies. An integer: emulate finite-shot estimation with this
        many shots per measurement group and parameter set.
    seed : int, optional
        Seed of the shot draws (else the ``rng`` given to ``prepare``).
    energy : str
        How exact energies are evaluated: ``"masks"`` (X-mask weights, one gather per
        distinct X-mask), ``"groups"`` (one basis rotation per qubit-wise commuting group,
        then a diagonal dot product; two groups for the HQC Hamiltonian) or ``"auto"``
        (default: groups when there are no more groups than off-diagonal X-masks). Both are
        exact.
    max_batch : int
        Largest number of parameter sets simulated at once (bounds memory:
        ``max_batch * 2^n * 16`` bytes per array).
    kernel : str
        ``"numba"`` (default): the compiled kernel of :mod:`._kernel` (one parameter set at a
        time, whole circuit and energy in one call; exact energies always in the ``"groups"``
        form, so ``energy`` applies to the NumPy path only). ``"numpy"``: the batched NumPy
        path described in the module docstring (the reference the benchmarks compare with).
    """

    shots: int | None = None
    seed: int | None = None
    max_batch: int = 256
    energy: str = "auto"
    kernel: str = "numba"

    def __post_init__(self) -> None:
        check_choice(self.energy, "energy", ("auto", "groups", "masks"))
        check_choice(self.kernel, "kernel", KERNELS)
        check_shots(self.shots)
        if self.seed is not None and (not isinstance(self.seed, int) or self.seed < 0):
            raise ConfigError(f"must be a non-negative integer or null, got {self.seed!r}",
                              field="seed")
        if not isinstance(self.max_batch, int) or self.max_batch < 1:
            raise ConfigError(f"must be a positive integer, got {self.max_batch!r}",
                              field="max_batch")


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


_I2 = np.eye(2, dtype=np.complex128)
_KERNEL_MIN_QUBITS = 6  # from here on the kernel uses its two memory layouts (see _kernel.py)
_RY_S = np.array([[0.0, -1.0], [1.0, 0.0]], dtype=np.complex128)  # R_y = cos I + sin (-iY)
_RX_S = np.array([[0.0, -1j], [-1j, 0.0]], dtype=np.complex128)  # R_x = cos I + sin (-iX)


class _Program:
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
                    a[si, j] = _I2
                elif seg[j].kind == "h":
                    a[si, j] = _H
                    kinds[si, j] = 1
                else:
                    kinds[si, j] = 2 if seg[j].kind == "ry" else 3
                    bc[si, j] = _I2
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
            kron = [k.reshape(len(ks), b, *k.shape[1:]) for k in _chunk_krons(sel, self.chunks)]
        i = 0
        for kind, what in self.steps[1:]:
            if kind == "perm":
                assert isinstance(what, np.ndarray)
                psi = np.take(psi, what, axis=1)
                continue
            psi = _apply_chunks(psi, kron[0][i], kron[1][i], kron[2][i], self.chunks)
            i += 1
        return psi


def _chunks(n: int) -> tuple[int, int, int]:
    """Qubit counts ``(lo, mid, hi)`` of the three index chunks (lo = qubits 0 .. lo-1)."""
    third = n // 3
    return (n - 2 * third, third, third)


def _chunk_krons(mats: NDArray[np.complex128], chunks: tuple[int, int, int]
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


def _apply_chunks(psi: NDArray[np.complex128], k_lo_t: NDArray[np.complex128],
                  k_mid: NDArray[np.complex128], k_hi: NDArray[np.complex128],
                  chunks: tuple[int, int, int]) -> NDArray[np.complex128]:
    """``(K_hi x K_mid x K_lo) psi`` for states ``(B, 2^n)`` as three batched matmuls.

    The state is viewed as ``(B, 2^hi, 2^mid, 2^lo)`` (index ``k = (h*2^mid + m)*2^lo + l``);
    the ``K`` have a leading batch axis ``B`` or none (the same matrices for every state).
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


def simulate(ansatz: Ansatz, thetas: NDArray[np.float64], *,
             kernel: str = "numba") -> NDArray[np.complex128]:
    """Statevectors of ``ansatz`` at a batch of parameter sets, ``(B, P) -> (B, 2^n)``.

    ``kernel`` is ``"numba"`` (default) or ``"numpy"`` (see :class:`StatevectorOptions`).
    """
    check_choice(kernel, "kernel", KERNELS)
    a = check_thetas(thetas, ansatz.n_params, batch=True)
    prog = _Program(ansatz)
    return prog.run_kernel(a) if kernel == "numba" else prog.run(a)


class StatevectorProblem:
    """A prepared ansatz + Hamiltonian for the fast simulator (see the module docstring)."""

    def __init__(self, ansatz: Ansatz, hamiltonian: SparsePauliOp, options: StatevectorOptions,
                 rng: np.random.Generator | None, *, program: _Program | None = None) -> None:
        check_problem(ansatz, hamiltonian)
        self.ansatz = ansatz
        self.options = options
        self.n_evaluations = 0
        self._program = program if program is not None else _Program(ansatz)
        n = ansatz.n_qubits
        terms = pauli_terms(hamiltonian)
        ks = np.arange(1 << n, dtype=np.int64)
        # measurement-group form: E = c0 + sum_g sum_k |(R_g psi)[k]|^2 v_g(k)
        self._constant, groups = measurement_groups(terms)
        numpy_groups = (options.kernel == "numpy" or options.shots is not None
                        or not self._program.steps)
        self._groups: list[tuple[tuple[NDArray[np.complex128], NDArray[np.complex128],
                                       NDArray[np.complex128]] | None,
                                 NDArray[np.float64]]] = []
        for g in groups:
            rot = None
            if set(g.basis) != {"Z"} and numpy_groups:
                mats = np.stack([_H if c == "X" else _H @ _SDG if c == "Y" else _I2
                                 for c in g.basis])
                k_lo_t, k_mid, k_hi = _chunk_krons(mats[None], self._program.chunks)
                rot = (k_lo_t[0], k_mid[0], k_hi[0])
            signs = 1.0 - 2.0 * (np.bitwise_count(ks[:, None] & g.masks[None, :]) & 1)
            self._groups.append((rot, signs @ g.coeffs))
        # the groups again as flat arrays for the compiled kernel
        g_mats = np.array([[_H if c == "X" else _H @ _SDG if c == "Y" else _I2 for c in g.basis]
                           for g in groups], dtype=np.complex128).reshape(len(groups), n, 2, 2)
        g_w = np.array([w for _, w in self._groups], dtype=np.float64).reshape(
            len(groups), 1 << n)
        self._kernel_energy = (
            float(self._constant),
            np.array([set(g.basis) != {"Z"} for g in groups], dtype=np.int8),
            g_mats,
            np.array([[c == "X" and bool(self._program.last_rx[q]) for q, c in enumerate(g.basis)]
                      for g in groups], dtype=np.int8).reshape(len(groups), n),
            np.ascontiguousarray(np.stack([g_w, g_w[:, self._program.to_b]], axis=1)))
        masks = sorted(set(terms.x.tolist()))
        off = [m for m in masks if m != 0]
        method = options.energy
        if method == "auto":
            method = "groups" if len(self._groups) <= len(off) else "masks"
        self.energy_method = "groups" if options.kernel == "numba" else method
        if self.energy_method == "masks":
            # X-mask form: E = sum_m sum_k conj(psi[k ^ m]) w_m(k) psi[k]
            w = np.zeros((len(masks), 1 << n), dtype=np.complex128)
            for i, m in enumerate(masks):
                for j in np.flatnonzero(terms.x == m):
                    z = int(terms.z[j])
                    phase = 1j ** int(np.bitwise_count(np.int64(m & z)))
                    sign = 1.0 - 2.0 * (np.bitwise_count(ks & z) & 1)
                    w[i] += terms.coeffs[j] * phase * sign
            self._diag = w[masks.index(0)].real.copy() if 0 in masks else None
            self._off_w = w[[i for i, m in enumerate(masks) if m != 0]]
            self._off_idx = np.array([ks ^ m for m in off], dtype=np.intp).reshape(
                len(off), 1 << n)
        self._rng = rng
        if options.shots is not None and rng is None:
            raise ConfigError("finite shots need the engine option 'seed' or an rng passed "
                              "to prepare(..., rng=...)", field="shots")

    def _run(self, thetas: NDArray[np.float64]) -> NDArray[np.complex128]:
        if self.options.kernel == "numba":
            return self._program.run_kernel(thetas)
        return self._program.run(thetas)

    def states(self, thetas: NDArray[np.float64]) -> NDArray[np.complex128]:
        """Statevectors ``(B, 2^n)`` (does not count as evaluations)."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        return self._run(a)

    def _group_probs(self, psi: NDArray[np.complex128],
                     rot: tuple[NDArray[np.complex128], NDArray[np.complex128],
                                NDArray[np.complex128]] | None) -> NDArray[np.float64]:
        if rot is not None:
            psi = _apply_chunks(psi, rot[0], rot[1], rot[2], self._program.chunks)
        return psi.real ** 2 + psi.imag ** 2  # type: ignore[no-any-return]

    def _exact(self, psi: NDArray[np.complex128]) -> NDArray[np.float64]:
        if self.energy_method == "groups":
            e = np.full(psi.shape[0], self._constant)
            for rot, weight in self._groups:
                e += self._group_probs(psi, rot) @ weight
            return e
        e = np.zeros(psi.shape[0])
        if self._diag is not None:
            e += (psi.real ** 2 + psi.imag ** 2) @ self._diag
        if self._off_idx.shape[0]:
            phi = psi[:, self._off_idx]  # (B, M, K): psi[k ^ m]
            e += np.einsum("bmk,bmk->b", phi.conj(), psi[:, None, :] * self._off_w[None]).real
        return e

    def _sampled(self, psi: NDArray[np.complex128]) -> NDArray[np.float64]:
        assert self._rng is not None and self.options.shots is not None
        shots = self.options.shots
        e = np.full(psi.shape[0], self._constant)
        for rot, weight in self._groups:
            p = np.clip(self._group_probs(psi, rot), 0.0, None)
            p /= p.sum(axis=1, keepdims=True)
            counts = self._rng.multinomial(shots, p)
            e += counts @ weight / shots
        return e

    def energies(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """Energies ``<H>`` of a batch ``(B, P) -> (B,)``; counts ``B`` evaluations."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        out = np.empty(a.shape[0])
        if self.options.shots is None and self.options.kernel == "numba" and self._program.steps:
            _kernel.energies(np.ascontiguousarray(a), *self._program.kernel_args,
                             *self._kernel_energy, out)
            self.n_evaluations += a.shape[0]
            return out
        step = self.options.max_batch
        for i in range(0, a.shape[0], step):
            psi = self._run(a[i:i + step])
            out[i:i + step] = self._exact(psi) if self.options.shots is None \
                else self._sampled(psi)
        self.n_evaluations += a.shape[0]
        return out

    def probabilities(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Exact outcome probabilities ``(P,) -> (2^n,)``."""
        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        psi = self._run(a[None, :])[0]
        return psi.real ** 2 + psi.imag ** 2  # type: ignore[no-any-return]

    def sample(self, theta: NDArray[np.float64], shots: int,
               rng: np.random.Generator) -> dict[str, int]:
        """``sample_counts(probabilities(theta), shots, rng)``."""
        return sample_counts(self.probabilities(theta), shots, rng)


class StatevectorEngine:
    """The default engine: exact (or shot-emulated) batched statevector simulation."""

    name = "statevector"
    Options = StatevectorOptions

    def __init__(self, options: StatevectorOptions | None = None) -> None:
        self.options = options or StatevectorOptions()
        self._last: tuple[Ansatz, _Program] | None = None  # the compiled program of the
        # last ansatz: a planner prepares the same ansatz with a new Hamiltonian every view

    def prepare(self, ansatz: Ansatz, hamiltonian: SparsePauliOp, *,
                rng: np.random.Generator | None = None) -> StatevectorProblem:
        """Bind to ``ansatz`` and ``hamiltonian``; ``rng`` feeds the shot emulation."""
        if self._last is None or self._last[0] is not ansatz:
            self._last = (ansatz, _Program(ansatz))
        return StatevectorProblem(ansatz, hamiltonian, self.options,
                                  resolve_rng(self.options.seed, rng), program=self._last[1])
