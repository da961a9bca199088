"""An exclusive lock on a folder (``DIR/.lock``), so that two processes never write one
sweep folder at once.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import socket
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from hqcnbv.errors import HqcnbvError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no locking
    fcntl = None  # type: ignore[assignment]

__all__ = ["LOCK_NAME", "FolderBusyError", "folder_lock", "lock_holder"]

log = logging.getLogger(__name__)

LOCK_NAME = ".lock"


class FolderBusyError(HqcnbvError):
    """Another process holds the folder's lock (the CLI: one line, exit 2)."""


def lock_holder(folder: str | Path) -> dict[str, Any]:
    """What ``DIR/.lock`` says about its last holder (empty if nothing readable)."""
    try:
        data = json.loads((Path(folder) / LOCK_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _describe(holder: dict[str, Any]) -> str:
    if not holder:
        return "another process"
    return (f"pid {holder.get('pid', '?')} on {holder.get('host', '?')} "
            f"({holder.get('command', '?')})")


@contextlib.contextmanager
def folder_lock(folder: str | Path, *, wait: bool = False, what: str = "the folder",
                hint: str = "", on_wait: Callable[[str], None] | None = None,
                marker: bool = True) -> Iterator[Path]:
    """Hold the exclusive lock of ``folder`` (created if needed) for the block.

    Parameters
    ----------
    folder : str or Path
        The folder; the lock file is ``folder/.lock``.
    wait : bool
        Wait until the holder releases it (an interrupt stops the wait) instead of raising.
    what : str
        What the lock protects, for the error message (e.g. ``"the sweep folder"``).
    hint : str
        What to do about it, appended to the error message.
    on_wait : callable, optional
        Called with a description of the holder before waiting.
    marker : bool
        Lock ``folder/.lock`` and write the holder into it (default); ``False``: lock the
        folder itself, leaving nothing in it.

    Raises
    ------
    FolderBusyError
        ``wait=False`` and another process holds the lock: names the folder and the holder.

    Notes
    -----
    The lock is ``flock(2)`` on ``DIR/.lock``: the kernel releases it when the holder exits, even
    by ``SIGKILL``, so a stale lock never needs cleaning. The file itself stays (removing a lock
    file races with a process about to lock it) and names the holder (pid, host, command), which
    the error of a second process quotes. With ``marker=False`` the folder itself is locked and
    nothing is written into it (no holder is named then).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_NAME if marker else folder
    fd = (os.open(path, os.O_RDWR | os.O_CREAT, 0o666) if marker
          else os.open(path, os.O_RDONLY | os.O_DIRECTORY))
    try:
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _describe(lock_holder(folder) if marker else {})
                if not wait:
                    raise FolderBusyError(f"{what} is in use by {holder}"
                                          + (f"; {hint}" if hint else ""),
                                          source=str(folder)) from None
                if on_wait is not None:
                    on_wait(holder)
                log.info("waiting for the lock of %s held by %s", folder, holder)
                fcntl.flock(fd, fcntl.LOCK_EX)
        if marker:
            info = {"pid": os.getpid(), "host": socket.gethostname(),
                    "command": " ".join(["hqcnbv", *sys.argv[1:]])[:200]}
            os.ftruncate(fd, 0)
            os.pwrite(fd, (json.dumps(info) + "\n").encode("utf-8"), 0)
        yield path
    finally:
        os.close(fd)  # releases the lock
