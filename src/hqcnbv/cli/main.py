"""Entry point of the ``hqcnbv`` command: the subcommands of :data:`COMMANDS`, each a module that
exports ``register(subparsers)`` and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import atexit
import importlib
import logging
import os
import signal
import sys
import threading
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from types import FrameType
from typing import Any, NoReturn

from hqcnbv.errors import HqcnbvError
from hqcnbv.foundation.version import __version__

__all__ = ["main", "build_parser", "COMMANDS", "SUBCOMMANDS", "EXIT_USAGE", "EXIT_INTERRUPTED",
           "interrupts"]

#: The subcommands, in the order of ``hqcnbv --help``: name -> module.
COMMANDS: Mapping[str, str] = {
    "run": "hqcnbv.cli.run",
    "scenes": "hqcnbv.cli.scenes",
    "circuit": "hqcnbv.cli.circuit",
    "bound": "hqcnbv.cli.bound",
    "reproduce": "hqcnbv.cli.reproduce",
    "report": "hqcnbv.cli.report",
    "view": "hqcnbv.cli.view",
    "tune": "hqcnbv.cli.tune",
    "ros": "hqcnbv.cli.ros",
    "ros-sim": "hqcnbv.cli.ros_sim",
}
SUBCOMMANDS: tuple[str, ...] = tuple(COMMANDS)
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


def build_parser() -> argparse.ArgumentParser:
    """The ``hqcnbv`` parser with every subcommand of :data:`COMMANDS`.

    The subcommand modules are imported here, not at the top of this module, so that
    :func:`main` sets the BLAS thread default before they import numpy.
    """
    parser = argparse.ArgumentParser(
        prog="hqcnbv",
        description="HQC-NBV: hybrid quantum-classical next-best-view planning "
                    "(Yu and Chen, ICCV 2025), with classical baselines.",
        epilog="Run 'hqcnbv <command> --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"hqcnbv {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log more: -v for INFO, -vv for DEBUG (to stderr)")
    sub = parser.add_subparsers(dest="command", title="commands", metavar="<command>")
    for module in COMMANDS.values():
        importlib.import_module(module).register(sub)
    return parser


def _configure_logging(verbosity: int) -> None:
    level = logging.WARNING if verbosity <= 0 else logging.INFO if verbosity == 1 else (
        logging.DEBUG)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s",
                        stream=sys.stderr)
    logging.getLogger("hqcnbv").setLevel(level)


def _single_threaded_blas() -> None:
    """Default BLAS to one thread (a user's own setting wins).

    The workloads are small matrices (1024-dim states, 1024 x 1024 Hamiltonians), often run by
    several worker processes: threaded BLAS only oversubscribes the cores (measured: a
    1024 x 1024 ``eigh`` took 19 s threaded and 0.28 s single-threaded on a loaded 2-core
    machine). It takes effect when numpy is first imported, i.e. by the subcommands.
    """
    if "numpy" in sys.modules:
        return
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


class _Interrupts:
    """Whether an interrupt arrived while :func:`interrupts` was active."""

    def __init__(self) -> None:
        self.received: int | None = None

    def handler(self, signum: int, frame: FrameType | None) -> None:
        self.received = signum
        raise KeyboardInterrupt

    def unraisable(self, default: Any) -> Any:
        def hook(info: Any) -> None:
            if isinstance(info.exc_value, KeyboardInterrupt):
                self.received = self.received or signal.SIGINT
                return  # lost in a destructor: remembered, not printed
            default(info)
        return hook


@contextmanager
def interrupts() -> Iterator[_Interrupts]:
    """SIGINT and SIGTERM raise :class:`KeyboardInterrupt` inside the block (main thread
    only); an interrupt swallowed by a destructor is recorded in ``.received``. The previous
    handlers are restored afterwards.

    Notes
    -----
    An interrupt, ``SIGINT`` (Ctrl-C) or ``SIGTERM`` (``kill``, a batch scheduler), raises
    :class:`KeyboardInterrupt` in the main thread, so every ``finally`` and every atomic write's
    clean-up runs; the command then prints one line, ``hqcnbv: interrupted``, and exits 130. An
    interrupt that lands in a destructor or a callback that cannot propagate it (Python reports it
    as "Exception ignored in ...", e.g. inside matplotlib's finalizers) is silenced and still
    makes the command exit 130, never 0.
    """
    state = _Interrupts()
    if threading.current_thread() is not threading.main_thread():
        yield state
        return
    previous = {sig: signal.signal(sig, state.handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    hook = sys.unraisablehook
    sys.unraisablehook = state.unraisable(hook)
    try:
        yield state
    finally:
        sys.unraisablehook = hook
        for sig, old in previous.items():
            signal.signal(sig, old)


def _interrupted() -> int:
    sys.stderr.write("hqcnbv: interrupted\n")
    return EXIT_INTERRUPTED


def _exit_on_interrupt(signum: int, frame: FrameType | None) -> None:
    """The handler once the command is over: the process is exiting, so no traceback from a
    finalizer, just the one line and exit 130."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # noqa: BLE001, S110 - a stream busy or closed: exiting anyway
            pass
    os.write(2, b"hqcnbv: interrupted\n")
    os._exit(EXIT_INTERRUPTED)


def _run(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version (0) and usage errors (2)
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else EXIT_USAGE)
    _configure_logging(args.verbose)
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        return int(func(args))
    except HqcnbvError as exc:
        sys.stderr.write(f"hqcnbv: {exc.one_line()}\n")
        return EXIT_USAGE
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        sys.stderr.write(f"hqcnbv: {where}{exc.strerror or exc}\n")
        return EXIT_USAGE


def main(argv: list[str] | None = None) -> int:
    """Run the command line with ``argv``; returns the exit code.

    ``argv=None`` (``sys.argv[1:]``) is the process entry point (the ``hqcnbv`` script): it
    does not return but ends the process (:func:`_finish_process`), so that an interrupt
    after the command has finished, while the process shuts down, still prints one line and
    exits 130. With an explicit ``argv`` (tests, notebooks) the signal
    handlers are restored on return.

    Notes
    -----
    Any :class:`hqcnbv.errors.HqcnbvError` becomes one line on stderr,
    ``hqcnbv: <source>: <field>: <message>``, and exit code 2 (no traceback); so does an
    ``OSError`` (a full disk, an I/O error: ``hqcnbv: <file>: <reason>``); argparse usage errors
    also exit with 2. An interrupt (see :func:`interrupts`) prints ``hqcnbv: interrupted`` and
    exits 130.
    """
    _single_threaded_blas()
    entry = argv is None and threading.current_thread() is threading.main_thread()
    try:
        with interrupts() as state:
            code = _run(argv)
            if entry:  # from here on an interrupt waits for _finish_process
                signal.pthread_sigmask(signal.SIG_BLOCK, _INTERRUPTS)
            if state.received is not None and code != EXIT_INTERRUPTED:
                code = _interrupted()
    except KeyboardInterrupt:
        code = _interrupted()
    if entry:
        for sig in _INTERRUPTS:  # other threads may still take one
            signal.signal(sig, _exit_on_interrupt)
        _finish_process(code)
    return code


_INTERRUPTS = (signal.SIGINT, signal.SIGTERM)


def _finish_process(code: int) -> NoReturn:
    """End the ``hqcnbv`` process with ``code``, interrupts blocked.

    The interpreter's own shutdown resets the signal handlers before it is done, so a
    SIGTERM landing then would end the process with 143 and no line. Instead the exit
    functions run here (``atexit``: flushing logs, stopping workers) with SIGINT and SIGTERM
    blocked; an interrupt that arrived meanwhile is pending, and gives the one line and 130;
    then the process exits without the interpreter's teardown (whose destructors have nothing
    left to write).
    """
    if code != EXIT_INTERRUPTED:
        signal.pthread_sigmask(signal.SIG_BLOCK, _INTERRUPTS)
    # the interpreter's own order: wait for the other threads, then the exit functions
    for step in (getattr(threading, "_shutdown", None), getattr(atexit, "_run_exitfuncs")):  # noqa: B009
        try:
            if step is not None:
                step()
        except BaseException:  # noqa: BLE001, S110 - exiting anyway; each reports itself
            pass
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # noqa: BLE001, S110 - a stream busy or closed: exiting anyway
            pass
    if code != EXIT_INTERRUPTED and set(signal.sigpending()) & set(_INTERRUPTS):
        os.write(2, b"hqcnbv: interrupted\n")
        code = EXIT_INTERRUPTED
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
