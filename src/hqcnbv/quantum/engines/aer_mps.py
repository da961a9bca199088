"""The ``aer-mps`` engine: Qiskit Aer's ``matrix_product_state`` method for registers too large
for a state vector or a cost table; every energy is estimated from sampled outcomes whose cost a
callable computes (never a ``2^n`` table), and the truncation Aer did is read back from its MPS
log (:class:`MPSOptions`'s Notes). Not in the engine table: the team planners build it
(:mod:`hqcnbv.planners.team.circuit`)."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int, check_real
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines.base import check_shots, check_thetas, resolve_rng
from hqcnbv.quantum.objectives import CVaR, Objective, make_objective

__all__ = ["OutcomeCost", "MPSOptions", "MPSTruncation", "MPSEngine", "MPSProblem",
           "cvar_of_values", "parse_mps_log", "MAX_OUTCOME_QUBITS"]

MAX_OUTCOME_QUBITS = 62
"""Largest register whose outcomes are int64 indices (qubit ``i`` in bit ``i``)."""

AER_TRUNCATION_THRESHOLD = 1e-16
"""Aer's default ``matrix_product_state_truncation_threshold``."""


@runtime_checkable
class OutcomeCost(Protocol):
    """A cost the engine evaluates on sampled outcomes only.

    Attributes
    ----------
    n_qubits : int
    """

    n_qubits: int

    def of_outcomes(self, outcomes: NDArray[np.int64]) -> NDArray[np.float64]:
        """The cost of every outcome index (qubit ``i`` in bit ``i``), same shape."""
        ...


class _TableCost:
    """A :class:`~hqcnbv.quantum.diagonal.DiagonalCost` as an :class:`OutcomeCost`."""

    def __init__(self, cost: DiagonalCost) -> None:
        self.cost = cost
        self.n_qubits = cost.n_qubits

    def of_outcomes(self, outcomes: NDArray[np.int64]) -> NDArray[np.float64]:
        return np.asarray(self.cost.values[outcomes], dtype=np.float64)


@dataclass(frozen=True)
class MPSOptions(OptionsMixin):
    """Options of the ``aer-mps`` engine (Notes).

    Parameters
    ----------
    shots : int
        Outcomes per energy evaluation.
    truncation_threshold : float
        Aer's ``matrix_product_state_truncation_threshold``: at every SVD the smallest Schmidt
        coefficients whose squares sum below it are discarded (Aer's default ``1e-16``).
    max_bond_dimension : int, optional
        Aer's ``matrix_product_state_max_bond_dimension``: Schmidt coefficients beyond this
        many are discarded; None (Aer's default) keeps all.
    seed : int, optional
        Seed of the engine's generator (else the ``rng`` given to ``prepare``).

    Notes
    -----
    Every energy evaluation runs the measured circuit on ``AerSimulator(method=
    "matrix_product_state")`` for ``shots`` outcomes per parameter set (a batch is one run:
    one circuit with Aer parameter bindings, or one bound circuit per set when the ansatz
    binds its own, :class:`MPSProblem`), and the objective is that of the sampled costs
    (:func:`cvar_of_values`). Each run gets a fresh ``seed_simulator`` from the engine's
    generator.

    Truncation is read from Aer's MPS log (``mps_log_data=True``, the ``MPS_log_data`` field
    of the result's metadata: the bond dimensions after every two-qubit operation and a
    ``discarded_value`` at every SVD that dropped coefficients). Aer 0.18 keeps that log for
    the whole process and returns all of it with every result (it is never cleared), so the
    log is switched on only for the readout runs (:meth:`MPSProblem.outcomes` with
    ``log=True``; the energy evaluations run without it) and only the part written since the
    previous logged run of this module is parsed (:func:`parse_mps_log`; another library
    logging MPS runs in the same process would be counted too).

    What the log covers (Aer 0.18.4): two-qubit gates and the internal swaps that bring
    distant qubits together, and there the estimate ``prod(1 - discarded_value)`` tracks the
    true fidelity (``benchmarks/bench_team.py --only-mps`` compares them on 2 x 5 qubits). A
    gate on more than two qubits (QAOA's diagonal gates,
    :class:`~hqcnbv.planners.team.phases.TeamQAOA`) is not logged and not held to
    ``max_bond_dimension`` (the bonds inside its span can exceed it; the log then shows the
    larger bond at the next swap), so for QAOA the reported truncation is a lower bound.
    """

    shots: int = 1024
    truncation_threshold: float = AER_TRUNCATION_THRESHOLD
    max_bond_dimension: int | None = None
    seed: int | None = None

    def __post_init__(self) -> None:
        check_shots(self.shots)
        check_real(self.truncation_threshold, "truncation_threshold", low=0.0, high=1.0,
                   low_open=True)
        check_int(self.max_bond_dimension, "max_bond_dimension", minimum=1, allow_none=True)
        check_int(self.seed, "seed", minimum=0, allow_none=True)

    def backend_options(self) -> dict[str, Any]:
        """The ``AerSimulator`` options of the method and the truncation."""
        out: dict[str, Any] = {"method": "matrix_product_state",
                               "matrix_product_state_truncation_threshold":
                                   float(self.truncation_threshold)}
        if self.max_bond_dimension is not None:
            out["matrix_product_state_max_bond_dimension"] = int(self.max_bond_dimension)
        return out


@dataclass(frozen=True)
class MPSTruncation(OptionsMixin):
    """What Aer discarded in one logged run (:func:`parse_mps_log`).

    Attributes
    ----------
    discarded_weight : float
        Sum of Aer's ``discarded_value`` over the run's SVDs (each the squared weight of the
        Schmidt coefficients that SVD dropped).
    max_discarded : float
        The largest single ``discarded_value``.
    n_truncations : int
        SVDs that discarded something.
    fidelity_estimate : float
        ``prod(1 - discarded_value)``, the usual estimate of the truncated state's fidelity to
        the exact one (each truncation keeps ``1 - discarded_value`` of the norm).
    largest_bond : int
        The largest bond dimension the log shows.
    """

    discarded_weight: float
    max_discarded: float
    n_truncations: int
    fidelity_estimate: float
    largest_bond: int


_DISCARDED = re.compile(r"discarded_value=([-+0-9.eE]+)")
_BONDS = re.compile(r"BD=\[([0-9 ]*)\]")
_log_seen = 0  # characters of Aer's process-wide MPS log already parsed (MPSOptions' Notes)


def parse_mps_log(text: str) -> MPSTruncation:
    """The :class:`MPSTruncation` of an MPS log (the text of ``MPS_log_data``)."""
    d = np.array([float(v) for v in _DISCARDED.findall(text)], dtype=np.float64)
    bonds = [int(v) for m in _BONDS.findall(text) for v in m.split()]
    return MPSTruncation(discarded_weight=float(d.sum()),
                         max_discarded=float(d.max()) if d.size else 0.0,
                         n_truncations=int(d.size),
                         fidelity_estimate=float(np.prod(1.0 - np.clip(d, 0.0, 1.0))),
                         largest_bond=max(bonds, default=1))


def _new_log(text: str) -> str:
    """The part of Aer's cumulative MPS log written since the last call (all of it if the
    log is shorter than what was seen: a process whose log was cleared)."""
    global _log_seen
    start = _log_seen if len(text) >= _log_seen else 0
    _log_seen = len(text)
    return text[start:]


def cvar_of_values(values: NDArray[np.float64], alpha: float) -> NDArray[np.float64]:
    """CVaR_alpha of sampled costs ``(B, shots) -> (B,)`` (alpha 1: the mean): the mean of
    the lowest ``alpha shots`` values, the boundary one by its fraction (the empirical
    distribution's CVaR, as :func:`~hqcnbv.quantum.objectives.cvar_of_outcomes`)."""
    v = np.sort(np.atleast_2d(np.asarray(values, dtype=np.float64)), axis=-1)
    shots = v.shape[-1]
    if alpha >= 1.0:
        return np.asarray(v.mean(axis=-1), dtype=np.float64)
    m = alpha * shots
    full = min(int(math.floor(m + 1e-9)), shots)
    total = v[:, :full].sum(axis=-1)
    frac = m - full if full < shots else 0.0
    if frac > 1e-12:
        total = total + frac * v[:, full]
    return np.asarray(total / m, dtype=np.float64)


class MPSProblem:
    """An ansatz and an :class:`OutcomeCost` bound to Aer's MPS method.

    Parameters
    ----------
    ansatz : Ansatz-like
        ``n_qubits``, ``n_params`` and either ``bind(theta) -> QuantumCircuit`` (one bound,
        unmeasured circuit per parameter set) or ``circuit`` and ``parameters`` (one
        parameterised circuit, the batch bound by Aer).
    cost : OutcomeCost
    objective : Expectation or CVaR
    options : MPSOptions
    rng : Generator
        Seeds of the simulator runs.

    Attributes
    ----------
    n_evaluations : int
        Parameter sets whose energy was estimated.
    last_truncation : MPSTruncation or None
        Of the last logged run (:meth:`outcomes` with ``log=True``).
    """

    def __init__(self, ansatz: Any, cost: OutcomeCost, objective: Objective,
                 options: MPSOptions, rng: np.random.Generator) -> None:
        from qiskit_aer import AerSimulator

        n = int(ansatz.n_qubits)
        if n > MAX_OUTCOME_QUBITS:
            raise ConfigError(f"{n} qubits exceed the {MAX_OUTCOME_QUBITS} of int64 outcome "
                              "indices", field="n_qubits")
        if cost.n_qubits != n:
            raise ConfigError(f"cost on {cost.n_qubits} qubits, ansatz on {n}",
                              field="hamiltonian")
        self.ansatz = ansatz
        self.cost = cost
        self.objective = objective
        self.options = options
        self.n_evaluations = 0
        self.last_truncation: MPSTruncation | None = None
        self._rng = rng
        backend = options.backend_options()
        self._simulator = AerSimulator(**backend)
        self._logged = AerSimulator(**backend, mps_log_data=True)
        self._bind = getattr(ansatz, "bind", None)
        self._measured: Any = None
        if self._bind is None:
            self._measured = ansatz.circuit.copy()
            self._measured.measure_all()

    @property
    def n_qubits(self) -> int:
        return int(self.ansatz.n_qubits)

    @property
    def alpha(self) -> float:
        """The tail fraction the next batch uses (1 for the expectation)."""
        return float(self.objective.alpha_at(self.n_evaluations))

    def outcomes(self, thetas: NDArray[np.float64], shots: int, *,
                 log: bool = False) -> NDArray[np.int64]:
        """Sampled outcome indices ``(B, shots)`` of a batch, one simulator run; ``log``:
        with Aer's MPS log, parsed into :attr:`last_truncation` (of the last parameter set)."""
        a = check_thetas(thetas, int(self.ansatz.n_params), batch=True)
        check_shots(shots)
        sim = self._logged if log else self._simulator
        seed = int(self._rng.integers(2**31 - 1))
        if self._bind is not None:
            circuits = []
            for t in a:
                qc = self._bind(t)
                qc.measure_all()
                circuits.append(qc)
            res = sim.run(circuits, shots=shots, memory=True, seed_simulator=seed).result()
        else:
            binds = [{p: a[:, i].tolist() for i, p in enumerate(self.ansatz.parameters)}]
            res = sim.run(self._measured, parameter_binds=binds, shots=shots, memory=True,
                          seed_simulator=seed).result()
        out = np.empty((a.shape[0], shots), dtype=np.int64)
        for b in range(a.shape[0]):
            out[b] = [int(s, 2) for s in res.get_memory(b)]
        if log:
            meta = res.results[a.shape[0] - 1].metadata
            self.last_truncation = parse_mps_log(_new_log(str(meta.get("MPS_log_data", ""))))
        return out

    def energies(self, thetas: NDArray[np.float64], *,
                 alpha: float | None = None) -> NDArray[np.float64]:
        """The objective of a batch ``(B, P) -> (B,)`` from ``shots`` outcomes per set;
        counts ``B`` evaluations."""
        a = check_thetas(thetas, int(self.ansatz.n_params), batch=True)
        al = self.alpha if alpha is None else float(alpha)
        if alpha is not None:
            CVaR(alpha=al)  # validates
        values = self.cost.of_outcomes(self.outcomes(a, self.options.shots))
        self.n_evaluations += a.shape[0]
        return cvar_of_values(values, al)

    __call__ = energies

    def sample(self, theta: NDArray[np.float64], shots: int,
               rng: np.random.Generator) -> dict[str, int]:
        """``shots`` outcomes as Qiskit bitstring counts (the run seeded from ``rng``)."""
        saved, self._rng = self._rng, rng
        try:
            o = self.outcomes(np.asarray(theta)[None, :], shots)[0]
        finally:
            self._rng = saved
        keys, counts = np.unique(o, return_counts=True)
        return {format(int(k), f"0{self.n_qubits}b"): int(c)
                for k, c in zip(keys, counts, strict=True)}


class MPSEngine:
    """Aer's ``matrix_product_state`` method with sampled energies (:class:`MPSOptions`)."""

    name = "aer-mps"
    Options = MPSOptions

    def __init__(self, options: MPSOptions | None = None) -> None:
        self.options = options or MPSOptions()

    def prepare(self, ansatz: Any, cost: OutcomeCost | DiagonalCost, *,
                rng: np.random.Generator | None = None, objective: Any = None) -> MPSProblem:
        """Bind to ``ansatz`` and a cost (an :class:`OutcomeCost`, or a
        :class:`~hqcnbv.quantum.diagonal.DiagonalCost` looked up per outcome)."""
        obj = make_objective(objective)
        gen = resolve_rng(self.options.seed, rng)
        if gen is None:
            raise ConfigError("sampled energies need the engine option 'seed' or an rng passed "
                              "to prepare(..., rng=...)", field="seed")
        c = _TableCost(cost) if isinstance(cost, DiagonalCost) else cost
        if not isinstance(c, OutcomeCost):
            raise ConfigError(f"expected an OutcomeCost or a DiagonalCost, got "
                              f"{type(cost).__name__}", field="hamiltonian")
        return MPSProblem(ansatz, c, obj, self.options, gen)
