"""Deprecated: the HQC-NBV Hamiltonian moved to :mod:`hqcnbv.planners.hqc.hamiltonian` (removed
in 0.3)."""

from __future__ import annotations

from typing import Any

from hqcnbv.quantum._deprecated import moved, no_attribute

_MOVED = frozenset({"HamiltonianWeights", "HamiltonianStructure", "VARIANTS", "COMPONENTS",
                    "build_hamiltonian", "hamiltonian_components", "h_dir", "h_dist", "h_adj",
                    "h_orient", "h_coh", "direction_coefficients", "coh_pairs", "pauli_terms"})


def __getattr__(name: str) -> Any:
    if name in _MOVED:
        from hqcnbv.planners.hqc import (  # layer-exception: deprecated alias, removed in 0.3
            hamiltonian,
        )
        return moved(__name__, name, hamiltonian)
    raise no_attribute(__name__, name)
