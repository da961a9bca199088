"""Errors of library calls, re-raised as the errors of the command-line flags behind them."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager

from hqcnbv.errors import ConfigError

__all__ = ["as_flag"]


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
