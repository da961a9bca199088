"""Deprecated aliases of moved names, kept for one release (removed in :data:`REMOVED_IN`).

An old module sets its module-level ``__getattr__`` to :func:`moved_names` of the names that
left it. A new home in a higher layer is given as a loader (a function importing it on call),
whose import line carries the layer-exception marker of :mod:`hqcnbv.testing.layers`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import Any

__all__ = ["REMOVED_IN", "moved", "moved_names"]

REMOVED_IN = "0.3"
"""The release that drops the aliases."""

Home = ModuleType | Callable[[], ModuleType]


def moved(old_module: str, name: str, new_module: ModuleType, *, stacklevel: int = 3) -> Any:
    """Warn that ``old_module.name`` moved to ``new_module`` and return the moved object."""
    warnings.warn(f"{old_module}.{name} moved to {new_module.__name__}.{name}; the old name "
                  f"is removed in {REMOVED_IN}", DeprecationWarning, stacklevel=stacklevel)
    return getattr(new_module, name)


def moved_names(module: str, homes: Mapping[str, Home]) -> Callable[[str], Any]:
    """A module-level ``__getattr__`` for ``module`` that serves each moved name from its home.

    Parameters
    ----------
    module : str
        The old module (its ``__name__``).
    homes : mapping of str to module or callable
        Moved name -> the module that holds it now, or a function returning that module
        (imported only when the name is asked for).

    Returns
    -------
    callable
        ``__getattr__(name)``: the moved object with a :class:`DeprecationWarning`, or
        :class:`AttributeError` for any other name.
    """
    table = dict(homes)

    def __getattr__(name: str) -> Any:
        if name not in table:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        home = table[name]
        return moved(module, name, home if isinstance(home, ModuleType) else home())

    return __getattr__
