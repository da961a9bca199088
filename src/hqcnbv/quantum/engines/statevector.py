"""A fast exact simulator of the HQC ansatz family, batched over parameter vectors, in two
implementations of the same program (option ``kernel``): the compiled kernel of
:mod:`hqcnbv.quantum.engines._kernel` (default) and the batched NumPy path of
:mod:`hqcnbv.quantum.engines._program`, the reference; both agree with Qiskit to 1e-10
(tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int
from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines import _kernel
from hqcnbv.quantum.engines._adjoint import PauliApply, Tape, backward, tape_of
from hqcnbv.quantum.engines._fused import FUSION_THRESHOLD
from hqcnbv.quantum.engines._program import (
    I2,
    SDG,
    H,
    Program,
    apply_chunks,
    chunk_krons,
    compilable,
)
from hqcnbv.quantum.engines.base import (
    check_problem,
    check_shots,
    check_thetas,
    measurement_groups,
    pauli_terms,
    resolve_rng,
    sample_counts,
)
from hqcnbv.quantum.engines.costs import resolve_cost
from hqcnbv.quantum.engines.statevector_diagonal import DiagonalStatevectorProblem
from hqcnbv.quantum.objectives import Objective

__all__ = ["KERNELS", "StatevectorOptions", "StatevectorEngine", "StatevectorProblem",
           "simulate"]

KERNELS: tuple[str, ...] = ("numba", "numpy")
"""Implementations of the simulator: the compiled kernel (default) and the NumPy path."""

ENERGY_FORMS: tuple[str, ...] = ("auto", "groups", "masks")
"""The ``energy`` option's values (:class:`StatevectorProblem`'s Notes)."""


@dataclass(frozen=True)
class StatevectorOptions(OptionsMixin):
    """Options of the ``statevector`` engine.

    Parameters
    ----------
    shots : int, optional
        None (default): exact energies. An integer: emulate finite-shot estimation with this
        many shots per measurement group and parameter set (for a diagonal cost: this many
        outcomes per parameter set, looked up in ``J``).
    seed : int, optional
        Seed of the shot draws (else the ``rng`` given to ``prepare``).
    energy : {"auto", "groups", "masks"}
        How exact energies are evaluated, with either kernel: ``"masks"`` (X-mask weights,
        one gather per distinct X-mask), ``"groups"`` (one basis rotation per qubit-wise
        commuting group, then a diagonal dot product; two groups for the HQC Hamiltonian) or
        ``"auto"`` (default: groups when there are no more groups than off-diagonal X-masks).
        Both are exact. The compiled kernel evaluates the groups form inside its circuit run;
        for the masks form it returns the states, which are then weighted here.
    max_batch : int
        Largest number of statevectors held at once, with either kernel (bounds memory:
        ``max_batch * 2^n * 16`` bytes per array). The compiled kernel's groups energies hold
        one state per parameter set in flight and need no bound.
    kernel : {"numba", "numpy"}
        ``"numba"`` (default): the compiled kernel of :mod:`._kernel` (one parameter set at a
        time, whole circuit and energy in one call). ``"numpy"``: the batched NumPy path of
        :mod:`._program` (the reference the benchmarks compare with).
    fusion_threshold : int
        From this many qubits on, a diagonal cost's states, energies and adjoint gradients
        run the gate tape in cache-blocked passes (:mod:`._fused`, like Aer's
        ``fusion_threshold``); below it, the per-gate kernels. Both are exact; they agree to
        rounding, not bit for bit. The default (17) keeps every stored run (at most 16
        qubits) bit for bit as it was.
    """

    shots: int | None = None
    seed: int | None = None
    max_batch: int = 256
    energy: str = "auto"
    kernel: str = "numba"
    fusion_threshold: int = FUSION_THRESHOLD

    def __post_init__(self) -> None:
        check_choice(self.energy, "energy", ENERGY_FORMS)
        check_choice(self.kernel, "kernel", KERNELS)
        check_shots(self.shots)
        if self.seed is not None:
            check_int(self.seed, "seed", minimum=0)
        check_count(self.max_batch, "max_batch", minimum=1)
        check_int(self.fusion_threshold, "fusion_threshold", minimum=1)


def simulate(ansatz: Ansatz, thetas: NDArray[np.float64], *,
             kernel: str = "numba") -> NDArray[np.complex128]:
    """Statevectors of ``ansatz`` at a batch of parameter sets, ``(B, P) -> (B, 2^n)``.

    ``kernel`` is ``"numba"`` (default) or ``"numpy"`` (see :class:`StatevectorOptions`).
    """
    check_choice(kernel, "kernel", KERNELS)
    a = check_thetas(thetas, ansatz.n_params, batch=True)
    prog = Program(ansatz)
    return prog.run_kernel(a) if kernel == "numba" else prog.run(a)


class StatevectorProblem:
    """A prepared ansatz + Hamiltonian for the fast simulator (Notes).

    Notes
    -----
    Energies are evaluated on the Pauli terms directly, two exact ways (option ``energy``, for
    either kernel): ``"masks"`` groups terms by X-mask ``m`` with a precomputed weight
    ``w_m(k) = sum_j c_j i^{|x_j & z_j|} (-1)^{|z_j & k|}``, so
    ``E = sum_m sum_k conj(psi[k ^ m]) w_m(k) psi[k]``; ``"groups"`` rotates the state once per
    qubit-wise commuting group (``H`` for X, ``H S^dagger`` for Y) and takes
    ``E = c_0 + sum_g sum_k |(R_g psi)[k]|^2 v_g(k)`` with ``v_g(k) = sum_j c_j (-1)^{|s_j & k|}``.
    The HQC Hamiltonian (Z, ZZ, X, XX terms) has two groups, so ``"auto"`` picks groups. The
    compiled kernel evaluates the groups form inside its circuit run (one state per parameter set,
    never a batch of states); every other combination materialises the states, at most
    ``max_batch`` at a time.

    Optional finite-shot emulation (``shots``): the terms are split into qubit-wise commuting
    groups (for the HQC Hamiltonian: one all-Z group and one all-X group), and for each group and
    parameter set ``shots`` outcomes are drawn (one multinomial draw) in the rotated basis (``H``
    for X, ``S^dagger`` then ``H`` for Y), as hardware would; each term is estimated by the mean
    of its ``+-1`` eigenvalue. Identity terms are exact. The draws come from the ``seed`` option
    or the ``rng`` passed to :meth:`StatevectorEngine.prepare`.
    """

    def __init__(self, ansatz: Ansatz, hamiltonian: SparsePauliOp, options: StatevectorOptions,
                 rng: np.random.Generator | None, *, program: Program | None = None) -> None:
        check_problem(ansatz, hamiltonian)
        self.ansatz = ansatz
        self.options = options
        self.n_evaluations = 0
        self.n_gradients = 0
        self._program = program if program is not None else Program(ansatz)
        n = ansatz.n_qubits
        terms = pauli_terms(hamiltonian)
        self._terms = terms
        self._adjoint: tuple[Tape, PauliApply] | None = None  # built on the first gradient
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
                mats = np.stack([H if c == "X" else H @ SDG if c == "Y" else I2
                                 for c in g.basis])
                k_lo_t, k_mid, k_hi = chunk_krons(mats[None], self._program.chunks)
                rot = (k_lo_t[0], k_mid[0], k_hi[0])
            signs = 1.0 - 2.0 * (np.bitwise_count(ks[:, None] & g.masks[None, :]) & 1)
            self._groups.append((rot, signs @ g.coeffs))
        # the groups again as flat arrays for the compiled kernel
        g_mats = np.array([[H if c == "X" else H @ SDG if c == "Y" else I2 for c in g.basis]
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
        self.energy_method = method
        # the compiled kernel's fused circuit-and-energy run (the groups form, exact)
        self._fused = (options.shots is None and options.kernel == "numba"
                       and method == "groups" and bool(self._program.steps))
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
            psi = apply_chunks(psi, rot[0], rot[1], rot[2], self._program.chunks)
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
        if self._fused:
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

    def value_and_gradient(self, theta: NDArray[np.float64], *,
                           alpha: float | None = None) -> tuple[float, NDArray[np.float64]]:
        """``<H>`` and its exact gradient at ``theta`` by adjoint differentiation
        (:mod:`._adjoint`); counts one evaluation and one gradient. Exact even with ``shots``
        (a simulator-only option). ``alpha`` must be None or 1 (the Pauli path has no CVaR).
        """
        if alpha is not None and alpha != 1.0:
            raise ConfigError("CVaR needs a diagonal cost", field="alpha")
        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        if self._adjoint is None:
            self._adjoint = (tape_of(self.ansatz), PauliApply(self._terms))
        tape, apply = self._adjoint
        psi = self._run(a[None, :])[0]
        o_psi = apply(psi)
        grad = backward(tape, a, psi, o_psi)
        self.n_evaluations += 1
        self.n_gradients += 1
        return float(np.real(np.vdot(psi, o_psi))), grad

    def gradient(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`value_and_gradient`'s gradient ``(P,)``."""
        return self.value_and_gradient(theta)[1]


class StatevectorEngine:
    """The default engine: exact (or shot-emulated) batched statevector simulation."""

    name = "statevector"
    Options = StatevectorOptions

    def __init__(self, options: StatevectorOptions | None = None) -> None:
        self.options = options or StatevectorOptions()
        self._last: tuple[Ansatz, Program] | None = None  # the compiled program of the
        # last ansatz: a planner prepares the same ansatz with a new Hamiltonian every view

    def prepare(self, ansatz: Ansatz, hamiltonian: SparsePauliOp | DiagonalCost, *,
                rng: np.random.Generator | None = None, objective: Objective | str | None = None
                ) -> StatevectorProblem | DiagonalStatevectorProblem:
        """Bind to ``ansatz`` and a cost; ``rng`` feeds the shot emulation.

        A ``SparsePauliOp`` with the expectation objective gives a :class:`StatevectorProblem`
        (the Pauli path); a :class:`~hqcnbv.quantum.diagonal.DiagonalCost`, or CVaR on a
        Z-only operator, gives a
        :class:`~hqcnbv.quantum.engines.statevector_diagonal.DiagonalStatevectorProblem`
        (see :mod:`hqcnbv.quantum.engines.costs`).
        """
        if not compilable(ansatz):
            # QAOA runs on the gate tape, which takes its cost as a diagonal
            diag, obj = resolve_cost(ansatz, hamiltonian, objective, force_diagonal=True)
            assert diag is not None
            return DiagonalStatevectorProblem(ansatz, diag, obj, self.options,
                                              resolve_rng(self.options.seed, rng))
        diag, obj = resolve_cost(ansatz, hamiltonian, objective)
        if self._last is None or self._last[0] is not ansatz:
            self._last = (ansatz, Program(ansatz))
        gen = resolve_rng(self.options.seed, rng)
        if diag is not None:
            return DiagonalStatevectorProblem(ansatz, diag, obj, self.options, gen,
                                              program=self._last[1])
        return StatevectorProblem(ansatz, hamiltonian, self.options, gen,
                                  program=self._last[1])
