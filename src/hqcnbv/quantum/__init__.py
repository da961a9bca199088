"""The quantum part of HQC-NBV: encoding, ansatz, engines (and Hamiltonian, optimizers).

Other modules add their re-exports below; keep this a plain list of imports.
"""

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
]
