"""The ``hqc`` planner (HQC-NBV) in one package.

======================  ======================================================================
module                  what it holds
======================  ======================================================================
``planner``             :class:`HQCPlanner`, Algorithm 1 per planning step
``options``             :class:`HQCOptions`: the common options, one record per formulation
``surrogate_options``   :class:`SurrogateOptions`, the surrogate formulation's record
``features``            the map features behind every coefficient, one function per ``e_mode``
``hamiltonian``         the paper's five-component Hamiltonian built from the features
``tables``              the decode tables: what each qubit group's value means as a move
``decoding``            DecodeParameters: tables and map-ranked decoding, clipping
``moves``               the candidate moves and where the motion rules let them end
``views``               the best camera heading at a position (view gains)
======================  ======================================================================

The generic variational-circuit machinery (qubit layout, ansatz, engines, optimizers, the
exact solver, readout) is :mod:`hqcnbv.quantum`.
"""

from __future__ import annotations

from hqcnbv.planners.hqc.decode_tables import (
    DIRECTION_ANGLES,
    DIRECTIONS,
    DecodeTables,
    heading_bits,
)
from hqcnbv.planners.hqc.decoding import Decoded, decode
from hqcnbv.planners.hqc.features import FeatureOptions, Features, compute_features
from hqcnbv.planners.hqc.hamiltonian import (
    HamiltonianStructure,
    HamiltonianWeights,
    build_hamiltonian,
    hamiltonian_components,
)
from hqcnbv.planners.hqc.options import TUNED_ADAPTIVE_SPSA, HQCOptions
from hqcnbv.planners.hqc.planner import HQCPlanner
from hqcnbv.planners.hqc.surrogate_options import (
    DEFAULT_OFFSETS,
    DEFAULT_STEPS,
    RANKED_OFFSETS,
    RANKED_STEPS,
    SurrogateOptions,
)

__all__ = [
    "HQCPlanner",
    "HQCOptions",
    "SurrogateOptions",
    "DEFAULT_STEPS",
    "DEFAULT_OFFSETS",
    "RANKED_STEPS",
    "RANKED_OFFSETS",
    "TUNED_ADAPTIVE_SPSA",
    "FeatureOptions",
    "Features",
    "compute_features",
    "HamiltonianStructure",
    "HamiltonianWeights",
    "build_hamiltonian",
    "hamiltonian_components",
    "DIRECTIONS",
    "DIRECTION_ANGLES",
    "DecodeTables",
    "heading_bits",
    "Decoded",
    "decode",
]
