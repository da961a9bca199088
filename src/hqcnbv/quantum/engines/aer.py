"""The Aer engine: ``qiskit_aer.primitives.EstimatorV2`` / ``SamplerV2`` (what the paper ran),
exact, at a finite precision or with shots, optionally noisy; the energy modes, the noise and
the seeding are in :class:`AerOptions`'s Notes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.circuit import QuantumCircuit
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines.aer_diagonal import DiagonalAerProblem, outcome_indices
from hqcnbv.quantum.engines.base import (
    MeasurementGroup,
    check_problem,
    check_shots,
    check_thetas,
    check_unit,
    measurement_groups,
    pauli_terms,
    resolve_rng,
)
from hqcnbv.quantum.engines.costs import resolve_cost
from hqcnbv.quantum.objectives import Objective

__all__ = ["NoiseSpec", "parse_noise", "noise_model", "AerOptions", "AerEngine", "AerProblem"]

_ONE_QUBIT_GATES = ("h", "rx", "ry", "sdg")
_METHODS = ("automatic", "statevector", "density_matrix")


@dataclass(frozen=True)
class NoiseSpec:
    """A simple noise model.

    Attributes
    ----------
    p1 : float
        Depolarising probability after each one-qubit gate, in ``[0, 1]``.
    p2 : float
        Depolarising probability after each CNOT, in ``[0, 1]``.
    readout : float
        Probability that a measured bit flips, in ``[0, 1]``.
    """

    p1: float = 0.0
    p2: float = 0.0
    readout: float = 0.0

    def __post_init__(self) -> None:
        for name in ("p1", "p2", "readout"):
            check_unit(getattr(self, name), name)

    @property
    def is_noiseless(self) -> bool:
        """All probabilities are zero."""
        return self.p1 == 0.0 and self.p2 == 0.0 and self.readout == 0.0


def parse_noise(spec: str) -> NoiseSpec:
    """Parse ``"p1=0.001,p2=0.01,readout=0.02"`` (any subset, any order).

    Raises
    ------
    ConfigError
        On unknown or repeated keys, missing ``=``, non-numbers or values outside ``[0, 1]``.
    """
    if not isinstance(spec, str) or not spec.strip():
        raise ConfigError(f"empty noise spec {spec!r}", field="noise")
    values: dict[str, float] = {}
    for part in spec.split(","):
        key, sep, val = part.partition("=")
        key = key.strip()
        if not sep:
            raise ConfigError(f"expected key=value, got {part.strip()!r}", field="noise")
        if key not in ("p1", "p2", "readout"):
            raise ConfigError(f"unknown noise key {key!r} (known: p1, p2, readout)",
                              field="noise")
        if key in values:
            raise ConfigError(f"noise key {key!r} given twice", field="noise")
        try:
            x = float(val)
        except ValueError:
            raise ConfigError(f"{key}: not a number: {val.strip()!r}", field="noise") from None
        if not (math.isfinite(x) and 0.0 <= x <= 1.0):
            raise ConfigError(f"{key}: must be in [0, 1], got {x}", field="noise")
        values[key] = x
    return NoiseSpec(**values)


def noise_model(spec: NoiseSpec) -> Any:
    """The ``qiskit_aer.noise.NoiseModel`` of ``spec``."""
    from qiskit_aer.noise import NoiseModel, ReadoutError, depolarizing_error

    model = NoiseModel()
    if spec.p1 > 0:
        model.add_all_qubit_quantum_error(depolarizing_error(spec.p1, 1), list(_ONE_QUBIT_GATES))
    if spec.p2 > 0:
        model.add_all_qubit_quantum_error(depolarizing_error(spec.p2, 2), ["cx"])
    if spec.readout > 0:
        r = spec.readout
        model.add_all_qubit_readout_error(ReadoutError([[1 - r, r], [r, 1 - r]]))
    return model


@dataclass(frozen=True)
class AerOptions(OptionsMixin):
    """Options of the ``aer`` engine (Notes).

    Parameters
    ----------
    precision : float
        Aer EstimatorV2 precision: Gaussian noise of this standard deviation on each energy;
        0 (default) is exact.
    shots : int, optional
        Shots per measurement group and parameter set for hardware-style energies (SamplerV2;
        for a diagonal cost: shots of the measured ansatz, looked up in ``J``); None
        (default) uses the Estimator (for a diagonal cost: exact probabilities). Not
        together with ``precision``.
    seed : int, optional
        Seed of the engine's generator (else the ``rng`` given to ``prepare``).
    noise : str, optional
        Noise spec ``"p1=...,p2=...,readout=..."``; None is noiseless.
    method : str
        Aer simulation method: ``"automatic"`` (density matrix when noisy), ``"statevector"``
        or ``"density_matrix"``.

    Notes
    -----
    Energies:

    - default (``precision = 0``, ``shots = None``): Aer's ``EstimatorV2`` computes exact
      expectation values (``save_expectation_value``), all parameter sets in one PUB;
    - ``precision > 0``: Aer's own finite-precision model, a Gaussian ``N(<H>, precision^2)``
      draw on each energy (not true shot noise; Aer's EstimatorV2 has no shots);
    - ``shots = N``: hardware-style estimation, as the ``statevector`` engine's emulation: the
      terms are split into qubit-wise commuting groups, each group's circuit (ansatz, basis
      change, measurement) is run with ``SamplerV2`` for ``N`` shots per parameter set (one PUB
      per group holding the whole batch), and each term is the mean of its ``+-1`` parity.

    Noise (option ``noise``, e.g. ``"p1=0.001,p2=0.01,readout=0.02"``): depolarising error
    ``p1`` after every one-qubit gate (``h``, ``rx``, ``ry``, ``sdg``), ``p2`` after every CNOT,
    and a symmetric readout bit-flip ``readout``. Readout errors act on measurements only, so they
    change ``sample`` and ``shots`` energies but not the Estimator's expectation values or
    ``probabilities``. With noise and ``method = "automatic"`` the density-matrix method is used
    (exact noisy expectations, no trajectory sampling).

    Random draws (Gaussian precision, shots, ``sample``) are seeded from numpy generators: each
    Aer call gets a fresh ``seed_simulator`` drawn from the engine's generator (the ``seed``
    option, else the ``rng`` given to ``prepare``); ``sample`` draws it from its ``rng``.
    """

    precision: float = 0.0
    shots: int | None = None
    seed: int | None = None
    noise: str | None = None
    method: str = "automatic"

    def __post_init__(self) -> None:
        if not (isinstance(self.precision, int | float) and math.isfinite(self.precision)
                and self.precision >= 0):
            raise ConfigError(f"must be a non-negative number, got {self.precision!r}",
                              field="precision")
        check_shots(self.shots)
        if self.shots is not None and self.precision > 0:
            raise ConfigError("give either shots or precision, not both", field="shots")
        if self.seed is not None and (not isinstance(self.seed, int) or self.seed < 0):
            raise ConfigError(f"must be a non-negative integer or null, got {self.seed!r}",
                              field="seed")
        object.__setattr__(self, "_noise_spec", NoiseSpec() if self.noise is None
                           else parse_noise(self.noise))
        if self.method not in _METHODS:
            raise ConfigError(f"unknown method {self.method!r} (known: {', '.join(_METHODS)})",
                              field="method")

    @property
    def noise_spec(self) -> NoiseSpec:
        """The noise spec, parsed once when the options are made (all zero when ``noise`` is
        None)."""
        spec: NoiseSpec = self._noise_spec  # type: ignore[attr-defined]
        return spec


def _measurement_circuit(circuit: QuantumCircuit, basis: str) -> QuantumCircuit:
    """``circuit`` + basis change (``basis[i]`` for qubit ``i``) + ``measure_all``."""
    qc = circuit.copy()
    for q, c in enumerate(basis):
        if c == "X":
            qc.h(q)
        elif c == "Y":
            qc.sdg(q)
            qc.h(q)
    qc.measure_all()
    return qc


class AerProblem:
    """An ansatz and a Hamiltonian bound to Aer's primitives."""

    def __init__(self, ansatz: Ansatz, hamiltonian: SparsePauliOp, options: AerOptions,
                 rng: np.random.Generator | None) -> None:
        from qiskit_aer import AerSimulator
        from qiskit_aer.primitives import EstimatorV2

        check_problem(ansatz, hamiltonian)
        terms = pauli_terms(hamiltonian)
        self.ansatz = ansatz
        self.hamiltonian = hamiltonian
        self.options = options
        self.n_evaluations = 0
        self._rng = rng
        spec = options.noise_spec
        backend: dict[str, Any] = {}
        if not spec.is_noiseless:
            backend["noise_model"] = noise_model(spec)
        method = options.method
        if method == "automatic" and not spec.is_noiseless:
            method = "density_matrix"
        if method != "automatic":
            backend["method"] = method
        self._backend_options = backend
        noisy_trajectories = (spec.p1 > 0 or spec.p2 > 0) and method == "statevector"
        if rng is None and (options.precision > 0 or options.shots is not None
                            or noisy_trajectories):
            raise ConfigError("random energies need the engine option 'seed' or an rng passed "
                              "to prepare(..., rng=...)", field="seed")
        self._estimator = EstimatorV2(options={"backend_options": dict(backend),
                                               "run_options": {}})
        self._simulator = AerSimulator(**backend)
        self._constant, self._groups = measurement_groups(terms)
        self._group_circuits = [_measurement_circuit(ansatz.circuit, g.basis)
                                for g in self._groups]
        self._meas_circuit = _measurement_circuit(ansatz.circuit, "Z" * ansatz.n_qubits)

    def _seed(self) -> int | None:
        return None if self._rng is None else int(self._rng.integers(2**31 - 1))

    def energies(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """Energies of a batch ``(B, P) -> (B,)``, all sets in one PUB (per group)."""
        a = check_thetas(thetas, self.ansatz.n_params, batch=True)
        if self.options.shots is None:
            seed = self._seed()
            run_options = self._estimator.options.run_options
            run_options.clear()
            if seed is not None:
                run_options["seed_simulator"] = seed
            res = self._estimator.run([(self.ansatz.circuit, self.hamiltonian, a)],
                                      precision=self.options.precision).result()
            out = np.asarray(res[0].data.evs, dtype=np.float64).reshape(a.shape[0])
        else:
            out = self._sampled(a)
        self.n_evaluations += a.shape[0]
        return out

    def _sampled(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        from qiskit_aer.primitives import SamplerV2

        shots = self.options.shots
        assert shots is not None
        sampler = SamplerV2(seed=self._seed(),
                            options={"backend_options": dict(self._backend_options)})
        pubs = [(qc, a) for qc in self._group_circuits]
        res = sampler.run(pubs, shots=shots).result() if pubs else []
        out = np.full(a.shape[0], self._constant)
        for g, r in zip(self._groups, res, strict=True):
            out += _group_estimate(g, outcome_indices(r.data.meas))
        return out

    def probabilities(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Outcome probabilities before measurement (gate noise included, readout not)."""
        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        qc = self.ansatz.circuit.assign_parameters(a)
        qc.save_probabilities()
        seed = self._seed()
        kw = {} if seed is None else {"seed_simulator": seed}
        res = self._simulator.run(qc, **kw).result()
        return np.asarray(res.data(0)["probabilities"], dtype=np.float64)

    def sample(self, theta: NDArray[np.float64], shots: int,
               rng: np.random.Generator) -> dict[str, int]:
        """``shots`` outcomes from Aer's ``SamplerV2`` seeded from ``rng``."""
        from qiskit_aer.primitives import SamplerV2

        a = check_thetas(theta, self.ansatz.n_params, batch=False)
        check_shots(shots)
        sampler = SamplerV2(seed=int(rng.integers(2**31 - 1)),
                            options={"backend_options": dict(self._backend_options)})
        res = sampler.run([(self._meas_circuit, a)], shots=shots).result()
        counts: dict[str, int] = res[0].data.meas.get_counts()
        return dict(sorted(counts.items(), key=lambda kv: int(kv[0], 2)))


def _group_estimate(group: MeasurementGroup, outcomes: NDArray[np.int64]) -> NDArray[np.float64]:
    """``sum_j c_j mean((-1)^{|mask_j & k|})`` over the shots axis (last)."""
    parity = np.bitwise_count(outcomes[..., None] & group.masks) & 1  # (B, shots, T)
    means = 1.0 - 2.0 * parity.mean(axis=-2)
    return np.asarray(means @ group.coeffs, dtype=np.float64)


class AerEngine:
    """Qiskit Aer primitives, optionally with finite precision, shots and noise."""

    name = "aer"
    Options = AerOptions

    def __init__(self, options: AerOptions | None = None) -> None:
        self.options = options or AerOptions()

    def prepare(self, ansatz: Ansatz, hamiltonian: SparsePauliOp | DiagonalCost, *,
                rng: np.random.Generator | None = None, objective: Objective | str | None = None
                ) -> AerProblem | DiagonalAerProblem:
        """Bind to ``ansatz`` and a cost; ``rng`` seeds random energies.

        A :class:`~hqcnbv.quantum.diagonal.DiagonalCost` (or CVaR on a Z-only operator) gives
        a :class:`~hqcnbv.quantum.engines.aer_diagonal.DiagonalAerProblem` (sampled bitstrings
        looked up in ``J``); see :mod:`hqcnbv.quantum.engines.costs`.
        """
        diag, obj = resolve_cost(ansatz, hamiltonian, objective)
        gen = resolve_rng(self.options.seed, rng)
        if diag is not None:
            # the Pauli-path problem on a trivial operator carries the backend and circuits
            base = AerProblem(ansatz, SparsePauliOp("I" * ansatz.n_qubits), self.options, gen)
            return DiagonalAerProblem(base, diag, obj)
        return AerProblem(ansatz, hamiltonian, self.options, gen)
