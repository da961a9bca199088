"""Deprecated aliases of names that moved between modules of :mod:`hqcnbv.experiments`."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import Any

__all__ = ["moved_names"]


def moved_names(module: str, moves: Mapping[str, ModuleType]) -> Callable[[str], Any]:
    """A module-level ``__getattr__`` for ``module`` that serves each name of ``moves`` from its
    new module with a :class:`DeprecationWarning` (aliases kept for one release)."""

    def __getattr__(name: str) -> Any:
        if name not in moves:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        warnings.warn(f"{module}.{name} moved to {moves[name].__name__}", DeprecationWarning,
                      stacklevel=2)
        return getattr(moves[name], name)

    return __getattr__
