"""Deprecated: the exact ground-state solver moved to :mod:`hqcnbv.quantum.exact` (removed in
0.3); it is a solver beside the optimizers, not one of them."""

from __future__ import annotations

from typing import Any

from hqcnbv.quantum._deprecated import moved, no_attribute

_MOVED = frozenset({"ExactOptions", "ExactSolver", "exact_ground_state", "ground_energy",
                    "ground_space_probabilities", "lowest_eigenpairs"})


def __getattr__(name: str) -> Any:
    if name in _MOVED:
        from hqcnbv.quantum import exact

        return moved(__name__, name, exact)
    raise no_attribute(__name__, name)
