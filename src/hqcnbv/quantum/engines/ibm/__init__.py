"""The ``ibm`` engine: the ansatz on IBM backends, fake and real, with their noise.

The circuit is compiled once for the backend (:mod:`.compiler`) and evaluated on one of three
paths: ``fast`` (a named approximation, :mod:`.fast`), ``faithful`` (Aer with the device's
noise model, :mod:`.faithful`) or ``runtime`` (``qiskit_ibm_runtime``'s primitives, real
hardware or local testing mode, :mod:`.runtime`); readout errors can be mitigated
(:mod:`.assignment`). Needs the optional extra ``ibm`` (``pip install 'hqcnbv[ibm]'``); the
options import without it, so a planner's options are checked even where it is missing.
"""

from __future__ import annotations

from hqcnbv.quantum.engines.ibm.engine import IBMEngine
from hqcnbv.quantum.engines.ibm.options import IBMOptions

__all__ = ["IBMEngine", "IBMOptions"]
