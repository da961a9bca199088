"""Deprecated aliases of names that moved out of :mod:`hqcnbv.quantum` (removed in 0.3).

Each old module defines a module-level ``__getattr__`` that imports the new home lazily (the
import line carries the layer-exception marker when the new home is a higher layer) and hands
the attribute over to :func:`moved`, which warns and returns it.
"""

from __future__ import annotations

import warnings
from types import ModuleType
from typing import Any

__all__ = ["REMOVED_IN", "moved", "no_attribute"]

REMOVED_IN = "0.3"
"""The release that drops the aliases."""


def moved(old_module: str, name: str, new_module: ModuleType) -> Any:
    """Warn that ``old_module.name`` moved to ``new_module`` and return the moved object.

    Parameters
    ----------
    old_module : str
        The module the name used to live in (the caller's ``__name__``).
    name : str
        The attribute asked for.
    new_module : ModuleType
        Its new home.
    """
    warnings.warn(f"{old_module}.{name} moved to {new_module.__name__}.{name}; the old name "
                  f"is removed in {REMOVED_IN}", DeprecationWarning, stacklevel=3)
    return getattr(new_module, name)


def no_attribute(module: str, name: str) -> AttributeError:
    """The ``AttributeError`` a module-level ``__getattr__`` raises for an unknown name."""
    return AttributeError(f"module {module!r} has no attribute {name!r}")
