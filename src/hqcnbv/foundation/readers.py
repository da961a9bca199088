"""Checked readers: an input is a regular file (a FIFO, a socket or a device would block or never
end, so it is refused before it is read), read within a size, and what it holds has a bounded
nesting depth and bounded strings (the limits of :mod:`hqcnbv.foundation.limits`).
"""

from __future__ import annotations

import json
import os
import stat
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import Limits, active_limits

__all__ = ["check_input_file", "read_input_bytes", "read_json_file", "parse_json",
           "check_tree", "inflate"]


def _kind(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def _refuse_special(mode: int, src: str, field: str | None, error: type[ConfigError]) -> None:
    if stat.S_ISDIR(mode):
        raise error("cannot read: is a directory, not a file", source=src, field=field)
    if not stat.S_ISREG(mode):
        raise error(f"cannot read: is {_kind(mode)}, not a regular file",
                    source=src, field=field)


def check_input_file(path: str | Path, *, field: str | None = None, allow_dir: bool = False,
                     error: type[ConfigError] = ConfigError) -> Path:
    """``path`` if it is an existing regular file (or a folder, with ``allow_dir``), else
    ``error`` naming it (and ``field``, e.g. the flag that gave it).

    A FIFO, a socket or a device is refused without being opened: reading one blocks or
    never ends.
    """
    src = str(path)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise error("no such file", source=src, field=field) from None
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}", source=src, field=field) from None
    if allow_dir and stat.S_ISDIR(mode):
        return Path(path)
    _refuse_special(mode, src, field, error)
    return Path(path)


def read_input_bytes(path: str | Path, *, max_bytes: int, what: str = "Limits.max_record_bytes",
                     field: str | None = None,
                     error: type[ConfigError] = ConfigError) -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` of them.

    The file is opened without blocking and checked once open (so that a FIFO put in its
    place after a check is still refused), and its size is checked before it is read.
    ``what`` names the limit in the error.
    """
    src = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise error("no such file", source=src, field=field) from None
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}", source=src, field=field) from None
    try:
        st = os.fstat(fd)
        _refuse_special(st.st_mode, src, field, error)
        if st.st_size > max_bytes:
            raise error(f"{st.st_size} bytes, above the limit of {max_bytes} bytes ({what})",
                        source=src, field=field)
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as fh:
            raw = fh.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}", source=src, field=field) from None
    finally:
        os.close(fd)
    if len(raw) > max_bytes:  # grew while being read
        raise error(f"more than {max_bytes} bytes ({what})", source=src, field=field)
    return raw


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON value")


def parse_json(text: str | bytes, *, source: str, field: str | None = None,
               limits: Limits | None = None, error: type[ConfigError] = ConfigError) -> Any:
    """Parse strict JSON (no ``NaN`` / ``Infinity``) and :func:`check_tree` it.

    Raises
    ------
    ConfigError
        Of class ``error``: not UTF-8, malformed (with its line), nested too deeply, a string
        too long.
    """
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError:
            raise error("not a UTF-8 text file", source=source, field=field) from None
    try:
        data = json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        where = f"line {exc.lineno}" if field is None else f"{field}: line {exc.lineno}"
        raise error(f"malformed JSON ({exc.msg})", source=source, field=where) from None
    except RecursionError:
        lim = active_limits() if limits is None else limits
        raise error(f"nested more than {lim.max_json_depth} levels deep "
                    "(Limits.max_json_depth)", source=source, field=field) from None
    except ValueError as exc:  # NaN, or an integer of more than 4,300 digits
        raise error(f"malformed JSON ({exc})", source=source, field=field) from None
    check_tree(data, source=source, field=field, limits=limits, error=error)
    return data


def read_json_file(path: str | Path, *, limits: Limits | None = None,
                   error: type[ConfigError] = ConfigError) -> Any:
    """A JSON file read by :func:`read_input_bytes` (``Limits.max_record_bytes``) and parsed
    by :func:`parse_json`; errors name the file as given."""
    lim = active_limits() if limits is None else limits
    raw = read_input_bytes(path, max_bytes=lim.max_record_bytes, error=error)
    return parse_json(raw, source=str(path), limits=lim, error=error)


def _label(parent: str, key: Any) -> str:
    if isinstance(key, int):
        return f"{parent}[{key}]"
    return f"{parent}.{key}" if parent else str(key)


def check_tree(data: Any, *, source: str, field: str | None = None,
               limits: Limits | None = None, error: type[ConfigError] = ConfigError) -> None:
    """Raise ``error`` naming the key path if ``data`` (parsed JSON) nests deeper than
    ``Limits.max_json_depth`` or holds a string (or key) longer than
    ``Limits.max_string_chars``. Iterative: no recursion, whatever the depth."""
    lim = active_limits() if limits is None else limits
    stack: list[tuple[Any, int, str]] = [(data, 0, field or "")]
    while stack:
        value, depth, where = stack.pop()
        if isinstance(value, str):
            if len(value) > lim.max_string_chars:
                raise error(f"a string of {len(value)} characters, above the limit of "
                            f"{lim.max_string_chars} (Limits.max_string_chars)",
                            source=source, field=where or None)
            continue
        if not isinstance(value, Mapping | list):
            continue
        if depth >= lim.max_json_depth:
            raise error(f"nested more than {lim.max_json_depth} levels deep "
                        "(Limits.max_json_depth)", source=source, field=where or None)
        items = value.items() if isinstance(value, Mapping) else enumerate(value)
        for key, item in items:
            if isinstance(key, str) and len(key) > lim.max_string_chars:
                raise error(f"a key of {len(key)} characters, above the limit of "
                            f"{lim.max_string_chars} (Limits.max_string_chars)",
                            source=source, field=where or None)
            stack.append((item, depth + 1, _label(where, key)))


def inflate(data: bytes, *, source: str, field: str | None = None,
            limits: Limits | None = None, error: type[ConfigError] = ConfigError) -> bytes:
    """``data`` zlib-inflated, refused as soon as it would exceed
    ``Limits.max_record_bytes`` (never inflated in full first)."""
    lim = active_limits() if limits is None else limits
    inflater = zlib.decompressobj()
    out = bytearray()
    pending = data
    try:
        # in steps, so that memory follows what the data really inflates to
        while pending and not inflater.eof:
            out += inflater.decompress(pending, _STEP)
            pending = inflater.unconsumed_tail
            if len(out) > lim.max_record_bytes:
                raise error(f"inflates to more than {lim.max_record_bytes} bytes "
                            "(Limits.max_record_bytes)", source=source, field=field)
    except zlib.error as exc:
        raise error(f"malformed compressed data ({exc})", source=source, field=field) from None
    if not inflater.eof:
        raise error("malformed compressed data (truncated)", source=source, field=field)
    return bytes(out)


_STEP = 1 << 20
