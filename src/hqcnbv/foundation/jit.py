"""Compiling hot kernels with numba, cached in a user directory, never in the package."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from numba import njit
from numba.core import config as _config

__all__ = ["CACHE_DIR", "jit"]

_NUMBA_CONFIG: Any = _config  # its settings are module attributes made at run time


def _writable_cache_dir() -> str | None:
    """The cache directory (see :func:`jit`) if it can be created and written."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    xdg = os.environ.get("XDG_CACHE_HOME", "")  # a relative one is ignored, as XDG says
    base = Path(xdg if os.path.isabs(xdg) else os.path.expanduser("~/.cache"))
    if not (user or base.is_absolute()):  # no home: no cache (never a relative "~/.cache")
        return None
    path = Path(user) if user else base / "hqcnbv" / "numba"
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return None
    return str(path)


CACHE_DIR: str | None = _writable_cache_dir()
"""Where compiled kernels are cached; ``None``: not cached (nothing writable)."""


def jit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``njit(nogil=True, **options)``, cached in :data:`CACHE_DIR` if any.

    Notes
    -----
    numba picks the cache directory at decoration, trying ``config.CACHE_DIR`` before the
    package's ``__pycache__``: it is set only around the decoration, so it stays as it was for
    anyone else's functions.

    Compiled code is cached in ``$NUMBA_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/hqcnbv/numba``
    (default ``~/.cache/hqcnbv/numba``): the package may be a read-only install. When that
    directory cannot be created or written, kernels are compiled in memory on first use in each
    process instead (same results, no cache).
    """
    def wrap(func: Callable[..., Any]) -> Any:
        if CACHE_DIR is None:
            return njit(cache=False, nogil=True, **options)(func)
        saved = _NUMBA_CONFIG.CACHE_DIR
        _NUMBA_CONFIG.CACHE_DIR = CACHE_DIR
        try:
            return njit(cache=True, nogil=True, **options)(func)
        finally:
            _NUMBA_CONFIG.CACHE_DIR = saved

    return wrap
