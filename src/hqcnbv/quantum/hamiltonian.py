"""Deprecated: the HQC-NBV Hamiltonian moved to :mod:`hqcnbv.planners.hqc.hamiltonian` (removed
in 0.3)."""

from __future__ import annotations

from types import ModuleType

from hqcnbv.foundation.deprecation import moved_names


def _hamiltonian() -> ModuleType:
    from hqcnbv.planners.hqc import (  # layer-exception: deprecated alias, removed in 0.3
        hamiltonian,
    )
    return hamiltonian


__getattr__ = moved_names(__name__, dict.fromkeys(
    ("HamiltonianWeights", "HamiltonianStructure", "VARIANTS", "COMPONENTS", "build_hamiltonian",
     "hamiltonian_components", "h_dir", "h_dist", "h_adj", "h_orient", "h_coh",
     "direction_coefficients", "coh_pairs", "pauli_terms"), _hamiltonian))
