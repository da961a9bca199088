"""An ansatz and a cost bound to a device path: energies, samples, probabilities, diagnostics,
for a Pauli Hamiltonian (:class:`DeviceProblem`) and a diagonal cost
(:class:`DiagonalDeviceProblem`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.engines.base import check_shots, check_thetas, measurement_groups, pauli_terms
from hqcnbv.quantum.engines.ibm.assignment import (
    mitigate,
    nearest_probability,
    round_counts,
    total_variation,
)
from hqcnbv.quantum.engines.ibm.compiler import CompiledAnsatz, laid_out_observable
from hqcnbv.quantum.readout import majority_vote

__all__ = ["DeviceProblem", "DiagonalDeviceProblem", "FaithfulCheck", "Device"]

Device = Any
"""A path object: :class:`~.fast.FastDevice`, :class:`~.faithful.FaithfulDevice` or
:class:`~.runtime.RuntimeDevice` (``distributions``, ``calibration``, ``info``, ``n_runs``)."""


@dataclass(frozen=True)
class FaithfulCheck:
    """Re-runs a fast-path step's final state on the faithful path.

    Attributes
    ----------
    device : FaithfulDevice
    seed : int
        Seed of the check's own draws (never the planner's or the engine's generator, so a
        checked episode equals an unchecked one).
    """

    device: Any
    seed: int


class _Base:
    """What both problem kinds share (Notes).

    Notes
    -----
    With readout mitigation the frequencies are replaced by their mitigated quasi-probabilities
    (the Pauli energies use them as they are; the diagonal objectives and the samples use the
    closest probability vector, :mod:`.assignment`). A mitigated ``sample`` returns that vector
    rounded to ``shots`` counts, so the majority vote reads the mitigated distribution.

    Every problem reports :meth:`info` (backend, path, layout, depth, two-qubit gates, shots,
    fidelity estimate, job ids; the planner puts it in each step's diagnostics), and the
    first ``faithful_check`` problems of a fast-path engine also re-run their final sample on the
    faithful path (:class:`FaithfulCheck`) and record the agreement.
    """

    def __init__(self, ansatz: Ansatz, compiled: CompiledAnsatz, device: Device, *,
                 shots: int | None, mitigation: NDArray[np.float64] | None,
                 rng: np.random.Generator, record: dict[str, Any],
                 check: FaithfulCheck | None = None) -> None:
        self.ansatz = ansatz
        self.compiled = compiled
        self.device = device
        self.shots = shots
        self.mitigation = mitigation
        self._rng = rng
        self._record = record
        self._check = check
        self._checked: dict[str, Any] | None = None
        self._last: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self.n_qubits = ansatz.n_qubits
        self._z = "Z" * ansatz.n_qubits

    # -- distributions -------------------------------------------------------------------
    def _mitigated(self, dist: NDArray[np.float64]) -> NDArray[np.float64]:
        return dist if self.mitigation is None else mitigate(dist, self.mitigation)

    def _readout(self, dist: NDArray[np.float64]) -> NDArray[np.float64]:
        """A measured distribution as the probability vector a decision reads."""
        return dist if self.mitigation is None else nearest_probability(self._mitigated(dist))

    def sample(self, theta: NDArray[np.float64], shots: int,
               rng: np.random.Generator) -> dict[str, int]:
        """``shots`` computational-basis outcomes (mitigated: the rounded mitigated
        distribution); draws from ``rng`` (seeds of Aer and local runtime jobs too)."""
        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        check_shots(shots)
        if getattr(self.device, "name", "") == "fast":
            p = self.device.distributions(a[None], [self._z], None, None)[0, 0]
            draws = rng.multinomial(shots, np.clip(p, 0.0, None) / p.clip(0.0, None).sum())
            freq = np.asarray(draws / shots, dtype=np.float64)
        else:
            freq = self.device.distributions(a[None], [self._z], shots, rng)[0, 0]
        self._last = (a.copy(), freq)
        counts = (round_counts(freq, shots) if self.mitigation is None
                  else round_counts(self._readout(freq), shots))
        if self._check is not None and self._checked is None:
            self._checked = self._faithful_check(a, counts, shots)
        return counts

    def probabilities(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Outcome probabilities: the path's exact measured distribution where it has one
        (fast; faithful with a density matrix), else the last sample's frequencies at this
        ``theta`` (or a new ``shots`` run); mitigated if mitigation is on."""
        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        exact = getattr(self.device, "name", "") == "fast" or (
            getattr(self.device, "name", "") == "faithful"
            and self.device.method != "statevector")
        if exact:
            dist = self.device.distributions(a[None], [self._z], None, None)[0, 0]
        elif self._last is not None and np.array_equal(self._last[0], a):
            dist = self._last[1]
        else:
            dist = self.device.distributions(a[None], [self._z], self.shots or 1024,
                                             self._rng)[0, 0]
        return np.asarray(self._readout(dist), dtype=np.float64)

    # -- the faithful check ---------------------------------------------------------------
    def _value_of(self, dists: dict[str, NDArray[np.float64]]) -> float:
        raise NotImplementedError

    def _faithful_check(self, a: NDArray[np.float64], counts: dict[str, int],
                        shots: int) -> dict[str, Any]:
        assert self._check is not None
        faithful = self._check.device
        bases = self._bases()
        fast = self.device.distributions(a[None], bases, None, None)[:, 0]
        slow = faithful.exact(a[None], bases)[:, 0]
        z = bases.index(self._z) if self._z in bases else None
        p_fast = self._readout(fast[z] if z is not None else
                               self.device.distributions(a[None], [self._z], None, None)[0, 0])
        p_slow = self._readout(slow[z] if z is not None else
                               faithful.exact(a[None], [self._z])[0, 0])
        gen = np.random.default_rng(self._check.seed)
        draws = gen.multinomial(shots, np.clip(p_slow, 0.0, None) / p_slow.clip(0.0, None).sum())
        slow_counts = {format(int(k), f"0{self.n_qubits}b"): int(draws[k])
                       for k in np.flatnonzero(draws)}
        maj_fast, _ = majority_vote(counts)
        maj_slow, _ = majority_vote(slow_counts)
        return {"tvd": float(total_variation(p_fast, p_slow)),
                "energy_fast": self._value_of(dict(zip(bases, fast, strict=True))),
                "energy_faithful": self._value_of(dict(zip(bases, slow, strict=True))),
                "majority_fast": maj_fast, "majority_faithful": maj_slow,
                "same_majority": maj_fast == maj_slow,
                "faithful_probability_of_majority_fast": float(p_slow[int(maj_fast, 2)])}

    def _bases(self) -> list[str]:
        raise NotImplementedError

    # -- diagnostics ----------------------------------------------------------------------
    def info(self) -> dict[str, Any]:
        """Backend, path, compiled-circuit figures, shots, job ids (the class
        Notes)."""
        out = dict(self._record)
        out.update(self.compiled.info())
        out.update(self.device.info())
        out["shots"] = self.shots
        out["measurement_groups"] = len(self._bases())
        out["circuit_executions"] = int(self.device.n_runs)
        if self._checked is not None:
            out["faithful_check"] = dict(self._checked)
        return out


class DeviceProblem(_Base):
    """A Pauli Hamiltonian on a device path (the surrogate formulation).

    Notes
    -----
    The paper's surrogate: the terms are split into qubit-wise commuting groups
    (:func:`~hqcnbv.quantum.engines.base.measurement_groups`); each group's circuit is run with
    ``shots`` shots per parameter set and each term is the mean of its ``+-1`` parity,
    ``E = c_0 + sum_g sum_k f_g(k) v_g(k)`` with the group's (mitigated) frequencies ``f_g``;
    on the runtime path with ``estimator_options`` one ``EstimatorV2`` job computes them on the
    laid-out observable instead.
    """

    def __init__(self, ansatz: Ansatz, hamiltonian: SparsePauliOp, compiled: CompiledAnsatz,
                 device: Device, *, estimator: bool = False, **kw: Any) -> None:
        super().__init__(ansatz, compiled, device, **kw)
        self.hamiltonian = hamiltonian
        self.n_evaluations = 0
        self._constant, self.groups = measurement_groups(pauli_terms(hamiltonian))
        ks = np.arange(1 << ansatz.n_qubits, dtype=np.int64)
        self._weights = np.stack([
            (1.0 - 2.0 * (np.bitwise_count(ks[:, None] & g.masks[None, :]) & 1)) @ g.coeffs
            for g in self.groups]) if self.groups else np.zeros((0, ks.size))
        self._estimator = estimator
        self._observable = laid_out_observable(hamiltonian, compiled) if estimator else None

    def _bases(self) -> list[str]:
        return [g.basis for g in self.groups]

    def _value_of(self, dists: dict[str, NDArray[np.float64]]) -> float:
        return float(self._constant + sum(
            self._mitigated(dists[g.basis]) @ w for g, w in zip(self.groups, self._weights,
                                                                 strict=True)))

    def energies(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """Energies ``(B, P) -> (B,)``: one run of every group's circuit for the batch."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        if self._estimator:
            assert self.shots is not None and self._observable is not None
            out = self.device.energies(self._observable, a, self.shots,
                                       int(self._rng.integers(2**31 - 1)))
        else:
            out = np.full(a.shape[0], self._constant)
            if self.groups:
                dists = self.device.distributions(a, self._bases(), self.shots, self._rng)
                for g in range(len(self.groups)):
                    out += self._mitigated(dists[g]) @ self._weights[g]
        self.n_evaluations += a.shape[0]
        return out


def _diagonal_bookkeeping() -> type:
    from hqcnbv.quantum.engines.costs import DiagonalBookkeeping

    return DiagonalBookkeeping  # type: ignore[no-any-return]


class DiagonalDeviceProblem(_Base):
    """A diagonal cost on a device path: sampled bitstrings looked up in ``J``.

    Carries the cost, the objective, its alpha schedule and the evaluation counts of
    :class:`~hqcnbv.quantum.engines.costs.DiagonalBookkeeping`.

    Notes
    -----
    The objective and lookahead formulations: the computational-basis outcomes are looked up in
    ``J`` (the mean, or the CVaR of the empirical distribution,
    :mod:`hqcnbv.quantum.engines.costs`).
    """

    def __init__(self, ansatz: Ansatz, cost: Any, objective: Any, compiled: CompiledAnsatz,
                 device: Device, **kw: Any) -> None:
        super().__init__(ansatz, compiled, device, **kw)
        self._book = _diagonal_bookkeeping()(cost, objective)
        self.cost = cost
        self.objective = objective

    @property
    def n_evaluations(self) -> int:
        """Parameter sets whose objective was evaluated."""
        return int(self._book.n_evaluations)

    @property
    def alpha(self) -> float:
        """The tail fraction the next batch uses (1 for the expectation)."""
        return float(self._book.alpha)

    def _bases(self) -> list[str]:
        return [self._z]

    def _objective(self, dist: NDArray[np.float64], alpha: float) -> NDArray[np.float64]:
        from hqcnbv.quantum.engines.costs import objective_of_probabilities

        return objective_of_probabilities(self._readout(dist), self.cost, alpha)

    def _value_of(self, dists: dict[str, NDArray[np.float64]]) -> float:
        return float(self._objective(dists[self._z][None], self.alpha)[0])

    def energies(self, thetas: NDArray[np.float64], *,
                 alpha: float | None = None) -> NDArray[np.float64]:
        """The objective of a batch ``(B, P) -> (B,)`` from the batch's sampled (or exact)
        computational-basis distributions; counts ``B`` evaluations."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        al = self._book.resolve_alpha(alpha)
        dist = self.device.distributions(a, [self._z], self.shots, self._rng)[0]
        out = self._objective(dist, al)
        self._book.n_evaluations += a.shape[0]
        return out

    __call__ = energies
