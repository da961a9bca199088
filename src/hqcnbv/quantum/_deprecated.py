"""Deprecated aliases of names that moved out of :mod:`hqcnbv.quantum` (removed in 0.3).

Each old module sets its module-level ``__getattr__`` to :func:`lazy_aliases` of its moved
names, each with a loader that imports the new home only when a moved name is asked for (the
loader's import line carries the layer-exception marker when the new home is a higher layer).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import Any

__all__ = ["REMOVED_IN", "moved", "no_attribute", "lazy_aliases"]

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


def lazy_aliases(module: str, homes: Mapping[str, Callable[[], ModuleType]]
                 ) -> Callable[[str], Any]:
    """A module-level ``__getattr__`` for ``module`` whose moved names resolve in their homes.

    Parameters
    ----------
    module : str
        The old module (its ``__name__``).
    homes : mapping of str to callable
        Moved name -> a function returning the module that holds it now (imported on call).

    Returns
    -------
    callable
        ``__getattr__(name)``: the moved object with a :class:`DeprecationWarning`
        (:func:`moved`), or :class:`AttributeError` for any other name.
    """
    table = dict(homes)

    def __getattr__(name: str) -> Any:
        if name in table:
            return moved(module, name, table[name]())
        raise no_attribute(module, name)

    return __getattr__
