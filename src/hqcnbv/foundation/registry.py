"""Declarative registries of pluggable parts (planners, engines, optimizers): tables of
``name -> "module:Class"`` entries resolved lazily on first use, as Gymnasium registers its
environments.
"""

from __future__ import annotations

import importlib
import logging
from collections.abc import Mapping
from importlib.metadata import entry_points
from typing import Any

from hqcnbv.errors import ConfigError, UnknownNameError
from hqcnbv.foundation.limits import show_number

__all__ = ["Registry"]

log = logging.getLogger(__name__)


def _resolve(target: str, *, source: str) -> Any:
    module, _, attr = target.partition(":")
    if not module or not attr:
        raise ConfigError(f"entry {target!r} is not of the form 'module:Class'", source=source)
    obj: Any = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


class Registry:
    """Classes of one pluggable kind, by name, resolved lazily.

    Parameters
    ----------
    kind : str
        What is registered (``"planner"``, ``"engine"``, ``"optimizer"``), for messages.
    entries : Mapping of str to str
        The shipped parts: name -> ``"module:Class"``.
    group : str, optional
        Entry-point group through which other packages add parts (e.g. ``"hqcnbv.planners"``).

    Notes
    -----
    Every registered class has a class attribute ``name`` equal to its registry name and an
    ``Options`` attribute (a frozen dataclass with ``from_dict``), and takes its options as its
    only constructor argument. :meth:`get` checks the first of these when it resolves an entry.
    A shipped name wins over an entry point of the same name (the entry point is logged and
    ignored).
    """

    def __init__(self, kind: str, entries: Mapping[str, str], *, group: str | None = None):
        self.kind = kind
        self.group = group
        self._entries: dict[str, str | type] = dict(entries)
        self._resolved: dict[str, type] = {}
        self._plugins_loaded = group is None

    def _load_plugins(self) -> None:
        if self._plugins_loaded:
            return
        self._plugins_loaded = True
        for ep in entry_points(group=self.group or ""):
            if ep.name in self._entries:
                log.warning("%s entry point %r (%s) ignored: the name is taken", self.kind,
                            ep.name, ep.value)
                continue
            self._entries[ep.name] = ep.value

    def register(self, name: str, target: str | type) -> None:
        """Add ``name`` at run time: a class, or a ``"module:Class"`` string resolved lazily."""
        self._load_plugins()
        if name in self._entries:
            raise ConfigError(f"{self.kind} {name!r} is already registered", source=self.kind)
        self._entries[name] = target

    def unregister(self, name: str) -> None:
        """Remove a name added with :meth:`register` (tests, notebooks)."""
        self._entries.pop(name, None)
        self._resolved.pop(name, None)

    def names(self) -> list[str]:
        """Every registered name, sorted (nothing is imported)."""
        self._load_plugins()
        return sorted(self._entries)

    def get(self, name: str) -> Any:
        """The class registered under ``name``; :class:`UnknownNameError` if there is none."""
        if not isinstance(name, str):
            article = "an" if self.kind[:1] in "aeiou" else "a"
            raise UnknownNameError(f"expected {article} {self.kind} name, got "
                                   f"{show_number(name)}", source=self.kind)
        if name in self._resolved:
            return self._resolved[name]
        self._load_plugins()
        if name not in self._entries:
            raise UnknownNameError(
                f"unknown {self.kind} {name!r} (known: {', '.join(self.names())})",
                source=self.kind)
        target = self._entries[name]
        cls = _resolve(target, source=f"{self.kind} {name}") if isinstance(target, str) \
            else target
        if getattr(cls, "name", None) != name:
            raise ConfigError(f"{cls!r} has name {getattr(cls, 'name', None)!r}, "
                              f"registered as {name!r}", source=self.kind)
        self._resolved[name] = cls
        return cls

    def make(self, name: str, options: Mapping[str, Any] | Any | None = None) -> Any:
        """Build ``name`` from a mapping of options or an instance of its ``Options``."""
        cls = self.get(name)
        if options is None or isinstance(options, Mapping):
            opts = cls.Options.from_dict(options, source=f"{self.kind} {name}")
        elif isinstance(options, cls.Options):
            opts = options
        else:
            raise ConfigError(f"expected a mapping or {cls.Options.__name__}, "
                              f"got {type(options).__name__}", source=f"{self.kind} {name}",
                              field="options")
        return cls(opts)
