"""Generic variational-circuit machinery: qubit layout and bits, ansatz, engines, optimizers,
the exact ground-state solver and readout.

What turns a map into a Hamiltonian and a measurement into a view (features, the five-component
Hamiltonian, the decode tables) belongs to the ``hqc`` planner, :mod:`hqcnbv.planners.hqc`;
this package imports nothing above itself.
"""

from __future__ import annotations

from typing import Any

from hqcnbv.quantum._deprecated import moved, no_attribute
from hqcnbv.quantum.ansatz import (
    ANSATZ_VARIANTS,
    Ansatz,
    build_ansatz,
    initial_parameters,
)
from hqcnbv.quantum.encoding import (
    QubitLayout,
    bits_of,
    bitstring_of,
    group_value,
    index_of_bits,
)
from hqcnbv.quantum.engines import (
    Engine,
    PreparedProblem,
    engine_names,
    make_engine,
    sample_counts,
)
from hqcnbv.quantum.exact import ExactSolver, exact_ground_state, ground_energy
from hqcnbv.quantum.optimizers import (
    Optimizer,
    OptimizeResult,
    make_optimizer,
    optimizer_names,
)

__all__ = [
    "ANSATZ_VARIANTS",
    "Ansatz",
    "build_ansatz",
    "initial_parameters",
    "QubitLayout",
    "bits_of",
    "bitstring_of",
    "group_value",
    "index_of_bits",
    "Engine",
    "PreparedProblem",
    "engine_names",
    "make_engine",
    "sample_counts",
    "ExactSolver",
    "exact_ground_state",
    "ground_energy",
    "OptimizeResult",
    "Optimizer",
    "make_optimizer",
    "optimizer_names",
]

_MOVED: dict[str, str] = {
    **dict.fromkeys(("DIRECTIONS", "DecodeTables", "heading_bits"), "tables"),
    **dict.fromkeys(("Decoded", "decode"), "decoding"),
    **dict.fromkeys(("Features", "FeatureOptions", "compute_features"), "features"),
    **dict.fromkeys(("HamiltonianStructure", "HamiltonianWeights", "build_hamiltonian",
                     "hamiltonian_components"), "hamiltonian"),
}
"""Moved name -> its module in :mod:`hqcnbv.planners.hqc`."""


def __getattr__(name: str) -> Any:
    """Deprecated aliases of the names that moved to the ``hqc`` planner (removed in 0.3)."""
    if name in _MOVED:
        from hqcnbv.planners.hqc import (  # layer-exception: deprecated alias, removed in 0.3
            decoding,
            features,
            hamiltonian,
            tables,
        )
        homes = {"tables": tables, "decoding": decoding, "features": features,
                 "hamiltonian": hamiltonian}
        return moved(__name__, name, homes[_MOVED[name]])
    raise no_attribute(__name__, name)
