"""Deprecated: the exact ground-state solver moved to :mod:`hqcnbv.quantum.exact` (removed in
0.3); it is a solver beside the optimizers, not one of them."""

from __future__ import annotations

from hqcnbv.foundation.deprecation import moved_names
from hqcnbv.quantum import exact

__getattr__ = moved_names(__name__, dict.fromkeys(exact.__all__, lambda: exact))
