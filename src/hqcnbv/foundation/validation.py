"""Option validators: every "must be ..." message of the package comes from here, each raising
``error`` (a :class:`ConfigError` by default, or a subclass such as
:class:`~hqcnbv.errors.SceneError`) naming ``source`` and the field ``name``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError

__all__ = ["check_positive", "check_int", "check_real", "check_choice", "check_bool",
           "check_vector", "check_mapping", "check_str"]


def check_positive(value: float, name: str, *, allow_zero: bool = False,
                   source: str | None = None, error: type[ConfigError] = ConfigError) -> float:
    """``value`` as a float; ``error`` naming ``name`` unless it is a positive finite number
    (non-negative with ``allow_zero``)."""
    return check_real(value, name, low=0.0, low_open=not allow_zero, source=source,
                      error=error)


def check_int(value: Any, name: str, *, minimum: int = 0, maximum: int | None = None,
              allow_none: bool = False, source: str | None = None,
              error: type[ConfigError] = ConfigError) -> Any:
    """``value``; ``error`` naming ``name`` unless it is an int in ``[minimum, maximum]``
    (or ``None`` with ``allow_none``)."""
    if value is None and allow_none:
        return None
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool) and value >= minimum
    if ok and maximum is not None and value > maximum:
        raise error(f"must be an integer in [{minimum}, {maximum}], got {value!r}",
                    source=source, field=name)
    if not ok:
        tail = " or null" if allow_none else ""
        raise error(f"must be an integer >= {minimum}{tail}, got {value!r}", source=source,
                    field=name)
    return value


def check_real(value: Any, name: str, *, low: float = -math.inf, high: float = math.inf,
               low_open: bool = False, high_open: bool = False, allow_none: bool = False,
               source: str | None = None, error: type[ConfigError] = ConfigError) -> Any:
    """``value`` as a float; ``error`` naming ``name`` unless it is a finite real in range
    (or ``None`` with ``allow_none``, returned as it is)."""
    if value is None and allow_none:
        return None
    ok = (isinstance(value, int | float | np.floating | np.integer)
          and not isinstance(value, bool | np.bool_) and math.isfinite(value))
    if ok:
        ok = (value > low if low_open else value >= low) and (
            value < high if high_open else value <= high)
    if not ok:
        raise error(f"must be {_range_text(low, high, low_open, high_open)}, got {value!r}",
                    source=source, field=name)
    return float(value)


def _range_text(low: float, high: float, low_open: bool, high_open: bool) -> str:
    if low == 0.0 and high == math.inf:
        return "positive" if low_open else "non-negative"
    if low == -math.inf and high == math.inf:
        return "a finite number"
    if high == math.inf:
        return f"a finite number {'>' if low_open else '>='} {low}"
    if low == -math.inf:
        return f"a finite number {'<' if high_open else '<='} {high}"
    lo, hi = ("(" if low_open else "["), (")" if high_open else "]")
    return f"a finite number in {lo}{low}, {high}{hi}"


def check_choice(value: Any, name: str, choices: tuple[str, ...], *, source: str | None = None,
                 error: type[ConfigError] = ConfigError) -> None:
    """Raise ``error`` naming ``name`` unless ``value`` is one of ``choices``."""
    if value not in choices:
        raise error(f"must be one of {', '.join(map(repr, choices))}, got {value!r}",
                    source=source, field=name)


def check_bool(value: Any, name: str, *, source: str | None = None,
               error: type[ConfigError] = ConfigError) -> None:
    """Raise ``error`` naming ``name`` unless ``value`` is ``True`` or ``False``."""
    if not isinstance(value, bool | np.bool_):
        raise error(f"must be true or false, got {value!r}", source=source, field=name)


def check_vector(value: Any, name: str, n: int, *, source: str | None = None,
                 error: type[ConfigError] = ConfigError) -> tuple[float, ...]:
    """``value`` as ``n`` floats, or ``error`` naming ``name``: it must be a list, tuple or
    1-D array of ``n`` finite real numbers (no strings, booleans, mappings or complex
    numbers, which ``float()`` or ``numpy`` would convert or truncate)."""
    if isinstance(value, np.ndarray):
        ok = value.ndim == 1 and (np.issubdtype(value.dtype, np.integer)
                                  or np.issubdtype(value.dtype, np.floating))
        items: list[Any] = value.tolist() if ok else []
    else:
        ok = isinstance(value, list | tuple)
        items = list(value) if ok else []
    ok = ok and len(items) == n and all(
        isinstance(v, int | float | np.integer | np.floating)
        and not isinstance(v, bool | np.bool_) and math.isfinite(v) for v in items)
    if not ok:
        shown = repr(value)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise error(f"expected {n} components, each a finite real number, got {shown}",
                    source=source, field=name)
    return tuple(float(v) for v in items)


def _kind(value: Any) -> str:
    """The type of a parsed value as a message names it (JSON's ``null`` for ``None``)."""
    return "null" if value is None else type(value).__name__


def check_mapping(value: Any, name: str, *, source: str | None = None,
                  error: type[ConfigError] = ConfigError) -> dict[str, Any]:
    """``value``; ``error`` naming ``name`` unless it is a mapping with string keys."""
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise error(f"expected a mapping, got {_kind(value)}", source=source, field=name)
    return value


def check_str(value: Any, name: str, *, allow_none: bool = False, source: str | None = None,
              error: type[ConfigError] = ConfigError) -> None:
    """Raise ``error`` naming ``name`` unless ``value`` is a string (or ``None`` with
    ``allow_none``)."""
    if not (isinstance(value, str) or (allow_none and value is None)):
        raise error(f"expected a string, got {_kind(value)}", source=source, field=name)
