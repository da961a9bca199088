"""Option validators: every "must be ..." message of the package comes from here."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError

__all__ = ["check_positive", "check_int", "check_real", "check_choice"]


def check_positive(value: float, name: str, *, allow_zero: bool = False) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value`` is a positive finite number
    (non-negative with ``allow_zero``)."""
    check_real(value, name, low=0.0, low_open=not allow_zero)


def check_int(value: Any, name: str, *, minimum: int = 0) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value`` is an int >= ``minimum``."""
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < minimum:
        raise ConfigError(f"must be an integer >= {minimum}, got {value!r}", field=name)


def check_real(value: Any, name: str, *, low: float = -math.inf, high: float = math.inf,
               low_open: bool = False, high_open: bool = False) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value`` is a finite real in range."""
    ok = (isinstance(value, int | float | np.floating) and not isinstance(value, bool)
          and math.isfinite(value))
    if ok:
        ok = (value > low if low_open else value >= low) and (
            value < high if high_open else value <= high)
    if not ok:
        if low == 0.0 and high == math.inf:
            raise ConfigError(f"must be {'positive' if low_open else 'non-negative'}, "
                              f"got {value!r}", field=name)
        lo, hi = ("(" if low_open else "["), (")" if high_open else "]")
        raise ConfigError(f"must be a finite number in {lo}{low}, {high}{hi}, got {value!r}",
                          field=name)


def check_choice(value: Any, name: str, choices: tuple[str, ...]) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value`` is one of ``choices``."""
    if value not in choices:
        raise ConfigError(f"must be one of {', '.join(map(repr, choices))}, got {value!r}",
                          field=name)
