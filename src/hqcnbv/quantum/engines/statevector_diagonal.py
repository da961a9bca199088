"""The ``statevector`` engine on a diagonal cost: exact probabilities weighted by ``J`` (or CVaR
of them, or shots drawn from them), with exact adjoint gradients.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines import _kernel, _kernel_diag
from hqcnbv.quantum.engines._adjoint import Tape, adjoint_gradient, tape_of, tape_states
from hqcnbv.quantum.engines._fused import FUSION_THRESHOLD, FusedTape
from hqcnbv.quantum.engines._fused_kernel import cvar_weights, weighted_sum
from hqcnbv.quantum.engines._program import Program, compilable
from hqcnbv.quantum.engines.base import check_thetas, sample_counts
from hqcnbv.quantum.engines.costs import (
    DiagonalBookkeeping,
    objective_of_probabilities,
)
from hqcnbv.quantum.objectives import Objective, cvar_reweighted

__all__ = ["DiagonalStatevectorProblem"]


class DiagonalStatevectorProblem(DiagonalBookkeeping):
    """An ansatz and a diagonal cost bound to the fast simulator (Notes).

    Parameters
    ----------
    ansatz : Ansatz
    cost : DiagonalCost
    objective : Objective
    options : StatevectorOptions
    rng : Generator, optional
        Feeds the shot emulation (needed with ``options.shots``).
    program : Program, optional
        The ansatz's compiled program (compiled here if not given).

    Notes
    -----
    What ``StatevectorEngine.prepare(ansatz, cost)`` returns for a
    :class:`~hqcnbv.quantum.diagonal.DiagonalCost` (or for CVaR on a Z-only operator). Per
    parameter set, exactly:

    - expectation: ``<J> = sum_k |psi_k|^2 J_k``, the compiled kernel's fused circuit-and-energy
      run with one all-Z group weighted by ``J`` (no Pauli terms at all);
    - CVaR_alpha: the compiled :func:`~hqcnbv.quantum.engines._kernel_diag.cvar` kernel (the
      basis states walked in increasing ``J`` until the tail mass ``alpha`` is reached);
    - with the ``shots`` option: ``shots`` outcomes drawn per parameter set from the exact
      probabilities (one multinomial draw) and looked up in ``J`` (the mean, or the CVaR of the
      empirical distribution).

    The NumPy kernel option computes the probabilities with the NumPy path and applies the same
    formulas; so does an ansatz the compiled program does not cover (QAOA, whose cost layer is one
    elementwise phase on the gate tape of :mod:`hqcnbv.quantum.engines._adjoint`).
    :meth:`with_cost` re-binds the compiled program to a new cost (same ansatz) without
    recompiling anything; :meth:`value_and_gradient` gives exact adjoint gradients
    (:mod:`hqcnbv.quantum.engines._adjoint`).

    From the engine option ``fusion_threshold`` qubits on (compiled kernel, no shots), states,
    probabilities, energies and gradients all run the gate tape in cache-blocked passes
    (:class:`~hqcnbv.quantum.engines._fused.FusedTape`; the same values to rounding).
    """

    def __init__(self, ansatz: Ansatz, cost: DiagonalCost, objective: Objective, options: object,
                 rng: np.random.Generator | None, *, program: Program | None = None) -> None:
        super().__init__(cost, objective)
        self.ansatz = ansatz
        self.options = options
        self._rng = rng
        self._shots: int | None = getattr(options, "shots", None)
        if self._shots is not None and rng is None:
            raise ConfigError("finite shots need the engine option 'seed' or an rng passed "
                              "to prepare(..., rng=...)", field="shots")
        self._tape: Tape | None = None  # the adjoint gate list, built on the first gradient
        self._fused: FusedTape | None = None
        self._fuse = (getattr(options, "kernel", "numba") == "numba"
                      and ansatz.n_qubits >= getattr(options, "fusion_threshold",
                                                     FUSION_THRESHOLD))
        if program is None and not compilable(ansatz):
            # QAOA and other tape-only ansatzes: the gate tape simulates them
            self._tape = tape_of(ansatz, getattr(ansatz, "phases", None))
            self._program: Program | None = None
            self._kernel = False
            return
        self._program = prog = program if program is not None else Program(ansatz)
        self._kernel = getattr(options, "kernel", "numba") == "numba" and bool(prog.steps)
        n = ansatz.n_qubits
        j = cost.values
        # the expectation as the fused kernel's one all-Z group (see _kernel.energies)
        self._energy_args = (0.0, np.zeros(1, dtype=np.int8),
                             np.zeros((1, n, 2, 2), dtype=np.complex128),
                             np.zeros((1, n), dtype=np.int8),
                             np.ascontiguousarray(np.stack([j, j[prog.to_b]])[None]))
        # CVaR: memory positions of the states by increasing cost, in either layout
        order = cost.order
        self._positions = np.ascontiguousarray(np.stack([order, prog.to_a[order]]))
        self._sorted = np.ascontiguousarray(j[order])

    # -- re-use ---------------------------------------------------------------------------
    def with_cost(self, cost: DiagonalCost, *,
                  objective: Objective | None = None) -> DiagonalStatevectorProblem:
        """The same compiled ansatz bound to a new cost (counts start at 0)."""
        if not isinstance(cost, DiagonalCost) or cost.n_qubits != self.ansatz.n_qubits:
            raise ConfigError(f"need a DiagonalCost on {self.ansatz.n_qubits} qubits",
                              field="cost")
        new = DiagonalStatevectorProblem(self.ansatz, cost, objective or self.objective,
                                         self.options, self._rng, program=self._program)
        new._tape = self._tape
        new._fused = self._fused
        return new

    def _fused_tape(self) -> FusedTape:
        """The blocked tape (built once; :meth:`with_cost` shares it)."""
        if self._fused is None:
            if self._tape is None:
                self._tape = tape_of(self.ansatz, getattr(self.ansatz, "phases", None))
            self._fused = FusedTape(self._tape)
        return self._fused

    # -- states and probabilities (not counted) -------------------------------------------
    def states(self, thetas: NDArray[np.float64]) -> NDArray[np.complex128]:
        """Statevectors ``(B, 2^n)`` (does not count as evaluations)."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        if self._fuse:
            ft = self._fused_tape()
            out = np.empty((a.shape[0], self.cost.size), dtype=np.complex128)
            for b in range(a.shape[0]):
                x = ft.forward(a[b])
                out[b].real, out[b].imag = x[0], x[1]
            return out
        if self._program is None:
            assert self._tape is not None
            return tape_states(self._tape, a)
        return self._program.run_kernel(a) if self._kernel else self._program.run(a)

    def probabilities_batch(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """Exact outcome probabilities of a batch ``(B, P) -> (B, 2^n)`` (not counted)."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        if self._fuse:
            ft = self._fused_tape()
            out = np.empty((a.shape[0], self.cost.size))
            for b in range(a.shape[0]):
                x = ft.forward(a[b])
                np.add(x[0] * x[0], x[1] * x[1], out=out[b])
            return out
        if self._kernel:
            assert self._program is not None
            out = np.empty((a.shape[0], self.cost.size))
            _kernel_diag.probabilities(np.ascontiguousarray(a), *self._program.kernel_args,
                                       out)
            return out
        psi = self.states(a)
        return psi.real ** 2 + psi.imag ** 2  # type: ignore[no-any-return]

    def probabilities(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Exact outcome probabilities ``(P,) -> (2^n,)``."""
        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        return self.probabilities_batch(a[None, :])[0]

    def sample(self, theta: NDArray[np.float64], shots: int,
               rng: np.random.Generator) -> dict[str, int]:
        """``sample_counts(probabilities(theta), shots, rng)``."""
        return sample_counts(self.probabilities(theta), shots, rng)

    # -- the objective (counted) ----------------------------------------------------------
    def energies(self, thetas: NDArray[np.float64], *,
                 alpha: float | None = None) -> NDArray[np.float64]:
        """The objective of a batch ``(B, P) -> (B,)``; counts ``B`` evaluations.

        ``alpha`` overrides the objective's current tail fraction for this call (1: the
        expectation); by default the schedule's value at the current count is used.
        """
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        al = self.resolve_alpha(alpha)
        if self._shots is not None:
            out = self._sampled(a, al)
        elif not self._kernel or (self._fuse and al < 1.0):
            out = objective_of_probabilities(self.probabilities_batch(a), self.cost, al)
        elif self._fuse:
            ft = self._fused_tape()
            out = np.array([ft.energy(theta, self.cost.values) for theta in a])
        else:
            assert self._program is not None
            out = np.empty(a.shape[0])
            x = np.ascontiguousarray(a)
            if al >= 1.0:
                _kernel.energies(x, *self._program.kernel_args, *self._energy_args, out)
            else:
                _kernel_diag.cvar(x, *self._program.kernel_args, self._positions,
                                  self._sorted, al, out)
        self.n_evaluations += a.shape[0]
        return out

    __call__ = energies

    def _sampled(self, a: NDArray[np.float64], alpha: float) -> NDArray[np.float64]:
        assert self._rng is not None and self._shots is not None
        p = np.clip(self.probabilities_batch(a), 0.0, None)
        p /= p.sum(axis=1, keepdims=True)
        freq = self._rng.multinomial(self._shots, p) / self._shots
        return objective_of_probabilities(freq, self.cost, alpha)

    # -- gradients ------------------------------------------------------------------------
    def reweighted(self, probabilities: NDArray[np.float64], alpha: float
                   ) -> tuple[NDArray[np.float64], float]:
        """``(D, c)`` with ``<psi|D|psi> + c`` the objective of the state with these outcome
        ``probabilities`` and ``grad <D>`` its gradient: ``(J, 0)`` for alpha 1, else CVaR
        at this tail set held fixed (:func:`~hqcnbv.quantum.objectives.cvar_reweighted`)."""
        if alpha >= 1.0:
            return np.asarray(self.cost.values, dtype=np.float64), 0.0
        return cvar_reweighted(probabilities, self.cost, alpha)

    def value_and_gradient(self, theta: NDArray[np.float64], *,
                           alpha: float | None = None) -> tuple[float, NDArray[np.float64]]:
        """The objective and its exact gradient at ``theta`` by adjoint differentiation
        (:mod:`hqcnbv.quantum.engines._adjoint`; about 8 energy evaluations' time at 10
        qubits, whatever the number of parameters).

        Counts one evaluation and one gradient (see :class:`DiagonalBookkeeping`). With
        ``shots`` set the gradient is still the exact one (a simulator-only option).
        """
        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        al = self.resolve_alpha(alpha)
        if self._fuse:
            value, grad = self._fused_value_and_gradient(a, al)
            self.n_evaluations += 1
            self.n_gradients += 1
            return value, grad
        psi = self.states(a[None, :])[0]
        d, offset = self.reweighted(psi.real ** 2 + psi.imag ** 2, al)
        if self._tape is None:
            self._tape = tape_of(self.ansatz, getattr(self.ansatz, "phases", None))
        value, grad = adjoint_gradient(self._tape, a, d, psi=psi)
        self.n_evaluations += 1
        self.n_gradients += 1
        return value + offset, grad

    def _fused_value_and_gradient(self, theta: NDArray[np.float64], alpha: float
                                  ) -> tuple[float, NDArray[np.float64]]:
        """:meth:`value_and_gradient` on the blocked tape (no count)."""
        ft = self._fused_tape()
        x = ft.forward(theta, keep=True)
        if alpha >= 1.0:
            d, offset = np.asarray(self.cost.values, dtype=np.float64), 0.0
        else:
            d = np.empty(self.cost.size)
            offset = cvar_weights(x, self.cost.order, self.cost.values, alpha, d)
        lam = ft.adjoint_buffer(x)
        value = float(weighted_sum(x, d, lam))  # and lam = d x, in one sweep
        return value + offset, ft.backward(theta, lam)

    def gradient(self, theta: NDArray[np.float64], *,
                 alpha: float | None = None) -> NDArray[np.float64]:
        """:meth:`value_and_gradient`'s gradient ``(P,)``."""
        return self.value_and_gradient(theta, alpha=alpha)[1]
