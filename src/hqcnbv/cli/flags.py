"""Errors of library calls, re-raised as the errors of the command-line flags behind them; the
parsing of a pose flag."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager

from hqcnbv.errors import ConfigError
from hqcnbv.world.pose import Pose

__all__ = ["as_flag", "parse_start"]


@contextmanager
def as_flag(flag: str | Mapping[str, str] | Callable[[ConfigError], str]) -> Iterator[None]:
    """Re-raise a :class:`ConfigError` of the block as the error of a flag: one line
    ``--flag: message`` instead of ``field: message``.

    Parameters
    ----------
    flag : str, mapping or callable
        The flag; or a mapping from the error's ``field`` to the flag (a field it does not
        list keeps the error as it is); or a function of the error returning the flag.

    Examples
    --------
    >>> from hqcnbv.sensor.camera import Camera
    >>> with as_flag({"range": "--range", "fov": "--fov"}):  # doctest: +ELLIPSIS
    ...     Camera(range=-1.0)
    Traceback (most recent call last):
    ...
    hqcnbv.errors.ConfigError: --range: ...
    """
    try:
        yield
    except ConfigError as exc:
        if isinstance(flag, str):
            name: str | None = flag
        elif isinstance(flag, Mapping):
            name = flag.get(exc.field or "")
        else:
            name = flag(exc)
        if name is None:
            raise
        raise type(exc)(exc.message, source=name) from None


def parse_start(text: str, *, source: str = "--start") -> Pose:
    """Parse ``"x,y,theta"`` into a :class:`Pose` (finite numbers) or raise ``ConfigError``
    naming the flag ``source``."""
    parts = [s.strip() for s in text.split(",")]
    if len(parts) != 3:
        raise ConfigError(f"expected x,y,theta (three numbers), got {text!r}", source=source)
    try:
        vals = [float(s) for s in parts]
    except ValueError:
        raise ConfigError(f"expected x,y,theta (three numbers), got {text!r}",
                          source=source) from None
    if not all(math.isfinite(v) for v in vals):
        raise ConfigError(f"expected finite numbers, got {text!r}", source=source)
    return Pose(*vals)
