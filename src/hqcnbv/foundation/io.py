"""File I/O shared by every layer: JSON conversion, atomic writes, timing-field stripping."""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "TIMING_FIELDS",
    "jsonable",
    "default_file_mode",
    "atomic_path",
    "write_json_atomic",
    "write_text_atomic",
    "strip_timing",
]

TIMING_FIELDS: frozenset[str] = frozenset(
    {"plan_time_s", "wall_time_s", "plan_times_s", "elapsed_s", "time_s", "timing"})
"""Keys of wall-clock fields: the only parts of a record that differ between identical runs."""


def jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, tuples and objects with ``to_dict`` into plain JSON values.

    Non-finite floats become ``None`` so that the record is strict JSON.
    """
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.bool_ | bool):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating | float):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, complex | np.complexfloating):
        return [jsonable(obj.real), jsonable(obj.imag)]
    if hasattr(obj, "to_dict"):
        return jsonable(obj.to_dict())
    return obj


def default_file_mode() -> int:
    """Permission bits of a new file under the current umask (``mkstemp`` would give 0o600)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A unique temporary path next to ``path``, renamed onto it if the block succeeds.

    The temporary file is removed if the block raises (any exception, interrupts included).

    Examples
    --------
    >>> with atomic_path("out/x.png") as tmp:  # doctest: +SKIP
    ...     fig.savefig(tmp, format="png")
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.",
                                suffix=path.suffix or ".tmp")
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.chmod(tmp, default_file_mode())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_json_atomic(path: str | Path, data: Any) -> None:
    """Write ``data`` as strict JSON (through :func:`jsonable`) to ``path`` atomically."""
    write_text_atomic(path, json.dumps(jsonable(data), indent=1, allow_nan=False) + "\n")


def strip_timing(obj: Any) -> Any:
    """A copy of a record without its wall-clock fields (:data:`TIMING_FIELDS` and any key
    ending in ``_time_s``)."""
    if isinstance(obj, Mapping):
        return {k: strip_timing(v) for k, v in obj.items()
                if k not in TIMING_FIELDS and not str(k).endswith("_time_s")}
    if isinstance(obj, list):
        return [strip_timing(v) for v in obj]
    return obj
