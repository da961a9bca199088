"""The quantum part of HQC-NBV: encoding, features, Hamiltonian, ansatz, engines, optimizers."""

from __future__ import annotations

from hqcnbv.quantum.ansatz import (
    ANSATZ_VARIANTS,
    Ansatz,
    build_ansatz,
    initial_parameters,
)
from hqcnbv.quantum.encoding import (
    DIRECTIONS,
    Decoded,
    DecodeTables,
    QubitLayout,
    bits_of,
    bitstring_of,
    decode,
    group_value,
    heading_bits,
    index_of_bits,
)
from hqcnbv.quantum.engines import (
    Engine,
    PreparedProblem,
    engine_names,
    make_engine,
    sample_counts,
)
from hqcnbv.quantum.features import FeatureOptions, Features, compute_features
from hqcnbv.quantum.hamiltonian import (
    HamiltonianStructure,
    HamiltonianWeights,
    build_hamiltonian,
    hamiltonian_components,
)
from hqcnbv.quantum.optimizers import (
    Optimizer,
    OptimizeResult,
    exact_ground_state,
    make_optimizer,
    optimizer_names,
)

__all__ = [
    "ANSATZ_VARIANTS",
    "Ansatz",
    "build_ansatz",
    "initial_parameters",
    "DIRECTIONS",
    "DecodeTables",
    "Decoded",
    "QubitLayout",
    "bits_of",
    "bitstring_of",
    "decode",
    "group_value",
    "heading_bits",
    "index_of_bits",
    "Engine",
    "PreparedProblem",
    "engine_names",
    "make_engine",
    "sample_counts",
    "Features",
    "FeatureOptions",
    "compute_features",
    "HamiltonianStructure",
    "HamiltonianWeights",
    "build_hamiltonian",
    "hamiltonian_components",
    "OptimizeResult",
    "Optimizer",
    "exact_ground_state",
    "make_optimizer",
    "optimizer_names",
]
