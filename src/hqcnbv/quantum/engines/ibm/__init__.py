"""The ``ibm`` engine: the ansatz on IBM backends, fake and real, with their noise, compiled once
(:mod:`.compiler`) and evaluated on the ``fast`` (:mod:`.fast`), ``faithful``
(:mod:`.faithful`) or ``runtime`` (:mod:`.runtime`) path, readout errors optionally mitigated
(:mod:`.assignment`). Needs the optional extra ``ibm`` (``pip install 'hqcnbv[ibm]'``); the
options import without it, so a planner's options are checked even where it is missing.
"""

from __future__ import annotations

from hqcnbv.quantum.engines.ibm.engine import IBMEngine
from hqcnbv.quantum.engines.ibm.options import IBMOptions

__all__ = ["IBMEngine", "IBMOptions"]
