"""The ``hqc`` planner (HQC-NBV) in one package: :class:`HQCPlanner` (:mod:`.planner`, Algorithm 1
per planning step) with its options (:mod:`.options`, :mod:`.surrogate_options`,
:mod:`.teamoptions`) and circuit (:mod:`.circuit`); the map features behind every coefficient
(:mod:`.features`, one function per ``e_mode``), the five-component Hamiltonian
(:mod:`.hamiltonian`), the decode tables (:mod:`.decode_tables`), decoding with map-ranking and
clipping (:mod:`.decoding`), the candidate moves (:mod:`.moves`) and view gains (:mod:`.views`);
the formulations are :mod:`.surrogate` and the subpackages ``objective`` and ``lookahead``. The
generic variational-circuit machinery (qubit layout, ansatz, engines, optimizers, the exact
solver, readout) is :mod:`hqcnbv.quantum`.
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
