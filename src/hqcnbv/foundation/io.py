"""File I/O shared by every layer: JSON conversion, atomic writes, output-path checks,
timing-field stripping.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError

__all__ = [
    "TIMING_FIELDS",
    "jsonable",
    "default_file_mode",
    "atomic_path",
    "write_json_atomic",
    "write_text_atomic",
    "check_output_dir",
    "check_output_file",
    "remove_stale_temporaries",
    "strip_timing",
]

TIMING_FIELDS: frozenset[str] = frozenset(
    {"plan_time_s", "wall_time_s", "plan_times_s", "elapsed_s", "time_s", "timing"})
"""Keys of wall-clock fields: the only parts of a record that differ between identical runs."""


def jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, tuples and objects with ``to_dict`` into plain JSON values.

    Non-finite floats become ``None`` so that the record is strict JSON.
    """
    kind = type(obj)
    if obj is None or kind is str or kind is int or kind is bool:  # the bulk of a record
        return obj
    if kind is float:
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        # integer, boolean and finite float arrays convert to plain values in one call
        if obj.dtype.kind in "iub" or (obj.dtype.kind == "f" and bool(np.isfinite(obj).all())):
            return obj.tolist()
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
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        # a write error (a full disk) names no file, or the temporary one: name the output
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None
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


def _writable_ancestor(path: Path, flag: str) -> None:
    """Raise :class:`ConfigError` unless the nearest existing ancestor of ``path`` is a folder
    in which a folder can be created (tried: a probe folder is made and removed at once,
    so that read-only mounts, ``/proc`` and missing permissions are caught even as root)."""
    anc = path.parent
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise ConfigError(f"cannot create or write in {str(anc)!r} (not a folder)",
                          source=str(path), field=flag)
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".hqcnbv-probe-", dir=anc))
    except OSError as exc:
        raise ConfigError(f"cannot create or write in {str(anc)!r} "
                          f"({exc.strerror or exc})", source=str(path), field=flag) from None


def check_output_dir(path: str | Path, *, flag: str = "--out") -> Path:
    """An output folder that can be created or written, or :class:`ConfigError` naming
    ``flag``; nothing is left behind.

    An empty name, an existing file and a folder whose nearest existing ancestor cannot take
    new entries are refused.
    """
    if not str(path).strip():
        raise ConfigError("must not be empty (give a folder)", source=flag)
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ConfigError("exists and is not a directory", source=str(out), field=flag)
    _writable_ancestor(out / "probe" if out.is_dir() else out, flag)
    return out


def check_output_file(path: str | Path, *, flag: str = "--out",
                      inputs: Iterable[str | Path] = (),
                      suffixes: Iterable[str] | None = None) -> Path:
    """An output file that can be written atomically (its folder created), or
    :class:`ConfigError` naming ``flag``; nothing is left behind.

    Parameters
    ----------
    path : str or Path
        The output file.
    flag : str
        The option that gave it.
    inputs : iterable of str or Path
        The command's input files: the output must be none of them (it would replace the
        input).
    suffixes : iterable of str, optional
        The suffixes (lower case, without the dot) the file may have; ``""`` allows none.
    """
    if not str(path).strip():
        raise ConfigError("must not be empty (give a file name)", source=flag)
    out = Path(path)
    if suffixes is not None:
        allowed = tuple(suffixes)
        if out.suffix[1:].lower() not in allowed:
            shown = ", ".join(s for s in allowed if s)
            raise ConfigError(f"suffix {out.suffix or 'none'!r} is not one of the formats "
                              f"{shown}", source=str(out), field=flag)
    if out.is_dir():
        raise ConfigError("is a directory (give a file name)", source=str(out), field=flag)
    for given in inputs:
        if _same_file(out, Path(given)):
            raise ConfigError(f"is the input {str(given)!r}; writing it would replace the "
                              "input (give another file)", source=str(out), field=flag)
    if out.exists() and not out.is_file():
        raise ConfigError("exists and is not a regular file", source=str(out), field=flag)
    _writable_ancestor(out, flag)
    return out


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return a.resolve() == b.resolve()


_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.[A-Za-z0-9_]{8}(?P<suffix>\.[^.]+)$")


def remove_stale_temporaries(folder: str | Path, names: Iterable[str] | None = None
                             ) -> list[Path]:
    """Remove the temporary files :func:`atomic_path` left in ``folder`` when a process was
    killed (``SIGKILL``, power loss) before it could clean up.

    Parameters
    ----------
    folder : str or Path
        Where to look (not recursively).
    names : iterable of str, optional
        Only the temporaries of these final file names (default: of any name).

    Call it only while no other process writes in ``folder`` (e.g. holding its lock).
    Returns the files removed.
    """
    wanted = None if names is None else set(names)
    removed: list[Path] = []
    try:
        entries = list(Path(folder).iterdir())
    except OSError:
        return removed
    for tmp in entries:
        m = _TEMPORARY.match(tmp.name)
        if m is None or (wanted is not None and m["name"] not in wanted):
            continue
        if (Path(m["name"]).suffix or ".tmp") != m["suffix"] or not tmp.is_file():
            continue
        with contextlib.suppress(OSError):
            tmp.unlink()
            removed.append(tmp)
    return removed


def strip_timing(obj: Any) -> Any:
    """A copy of a record without its wall-clock fields (:data:`TIMING_FIELDS` and any key
    ending in ``_time_s``)."""
    if isinstance(obj, Mapping):
        return {k: strip_timing(v) for k, v in obj.items()
                if k not in TIMING_FIELDS and not str(k).endswith("_time_s")}
    if isinstance(obj, list):
        return [strip_timing(v) for v in obj]
    return obj
