"""Registries of pluggable parts by name (planners, engines, optimizers).

One mechanism serves every pluggable kind: a class decorator registers a class with an
``Options`` attribute (a frozen dataclass with ``from_dict``) under a name, and ``make`` builds
it from a mapping of options or an options instance. Built-in modules are imported on first
use, so that asking for names never misses a shipped part.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from hqcnbv.errors import ConfigError, UnknownNameError

__all__ = ["Registry"]


class Registry:
    """Classes of one pluggable kind, by name.

    Parameters
    ----------
    kind : str
        What is registered (``"planner"``, ``"engine"``, ``"optimizer"``), for messages.
    load_builtin : callable, optional
        Imports the shipped modules (which register themselves); called before any look-up.
    """

    def __init__(self, kind: str, load_builtin: Callable[[], None] | None = None):
        self.kind = kind
        self.classes: dict[str, Any] = {}
        self._load_builtin = load_builtin

    def register(self, name: str) -> Callable[[type], type]:
        """Class decorator: register ``cls`` under ``name`` (and set ``cls.name``)."""

        def deco(cls: type) -> type:
            cls.name = name  # type: ignore[attr-defined]
            self.classes[name] = cls
            return cls

        return deco

    def _load(self) -> None:
        if self._load_builtin is not None:
            self._load_builtin()

    def names(self) -> list[str]:
        """Every registered name, sorted."""
        self._load()
        return sorted(self.classes)

    def get(self, name: str) -> Any:
        """The class registered under ``name``; :class:`UnknownNameError` if there is none."""
        self._load()
        try:
            return self.classes[name]
        except KeyError:
            raise UnknownNameError(
                f"unknown {self.kind} {name!r} (known: {', '.join(sorted(self.classes))})",
                source=self.kind) from None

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
