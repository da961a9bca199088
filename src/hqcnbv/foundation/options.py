"""``to_dict`` / ``from_dict`` for the frozen option and result dataclasses."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from hqcnbv.errors import ConfigError

__all__ = ["OptionsMixin", "as_record"]


class OptionsMixin:
    """``to_dict`` / ``from_dict`` for frozen option dataclasses, with checked keys.

    Notes
    -----
    ``from_dict`` turns JSON lists back into tuples where the default is a tuple, and ints into
    floats where the default is a float; any :class:`ConfigError`, ``TypeError`` or
    ``ValueError`` of the constructor becomes a :class:`ConfigError` naming ``source``.
    """

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            v = getattr(self, f.name)
            out[f.name] = v.to_dict() if hasattr(v, "to_dict") else (
                list(v) if isinstance(v, tuple) else v)
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None, *, source: str = "options") -> Any:
        d = dict(d or {})
        fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
        unknown = sorted(set(d) - set(fields))
        if unknown:
            raise ConfigError(f"unknown option(s) {', '.join(unknown)} "
                              f"(known: {', '.join(fields)})", source=source, field=unknown[0])
        kw: dict[str, Any] = {}
        for k, v in d.items():
            default = getattr(cls, k, None) if not isinstance(
                fields[k].default, dataclasses._MISSING_TYPE) else None
            if isinstance(default, tuple) and isinstance(v, list):
                v = tuple(tuple(x) if isinstance(x, list) else x for x in v)
            elif isinstance(default, float) and isinstance(v, int) and not isinstance(v, bool):
                v = float(v)
            kw[k] = v
        try:
            return cls(**kw)
        except ConfigError as exc:
            raise ConfigError(exc.message, source=source, field=exc.field) from None
        except (TypeError, ValueError) as exc:
            raise ConfigError(str(exc), source=source) from None


def as_record(value: Any, cls: Any, name: str) -> Any:
    """``value`` as an options record of ``cls`` (an :class:`OptionsMixin` dataclass): the
    record itself, or made from a mapping (``None``: the defaults); anything else is a
    :class:`ConfigError` naming ``name``."""
    if isinstance(value, cls):
        return value
    if value is None or isinstance(value, Mapping):
        return cls.from_dict(value, source=name)
    raise ConfigError(f"expected a mapping, got {type(value).__name__}", field=name)
