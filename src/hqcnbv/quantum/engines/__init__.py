"""Engines: how the ansatz's energies, probabilities and samples are computed: ``statevector``
(default, fast batched NumPy simulator), ``qiskit`` (Qiskit's exact primitives, the reference)
and ``aer`` (Qiskit Aer primitives, optionally noisy).
"""

from __future__ import annotations

from hqcnbv.quantum.engines.aer import AerEngine, AerOptions, NoiseSpec, parse_noise
from hqcnbv.quantum.engines.base import (
    ENGINES,
    Engine,
    PreparedProblem,
    engine_names,
    make_engine,
    measurement_groups,
    pauli_terms,
    sample_counts,
)
from hqcnbv.quantum.engines.qiskit_engine import QiskitEngine, QiskitOptions
from hqcnbv.quantum.engines.statevector import StatevectorEngine, StatevectorOptions, simulate

__all__ = [
    "Engine",
    "PreparedProblem",
    "engine_names",
    "make_engine",
    "ENGINES",
    "sample_counts",
    "pauli_terms",
    "measurement_groups",
    "StatevectorEngine",
    "StatevectorOptions",
    "simulate",
    "QiskitEngine",
    "QiskitOptions",
    "AerEngine",
    "AerOptions",
    "NoiseSpec",
    "parse_noise",
]
