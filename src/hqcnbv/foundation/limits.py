"""Resource limits: the largest inputs the package accepts before it allocates anything, each
checked up front, a breach being one error naming the file or option, the size asked for and
the limit.
"""

from __future__ import annotations

import contextvars
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int, check_positive

__all__ = ["Limits", "DEFAULT_LIMITS", "COUNT_LIMITS", "active_limits", "use_limits",
           "check_count", "check_circuit", "show_number"]


COUNT_LIMITS: tuple[str, ...] = ("max_qubits", "max_circuit_size", "max_shots",
                                 "max_iterations", "max_views", "max_candidates", "max_tasks",
                                 "max_workers", "max_count")
"""The limits :func:`check_count` checks option counts against."""


@dataclass(frozen=True)
class Limits(OptionsMixin):
    """Resource limits, with defaults for a machine of about 24 GB.

    Parameters
    ----------
    max_cells : int
        Grid cells (``rows x cols``) of a scene or a resampled ROS map. A run's peak memory
        grows by about 60 bytes per cell (measured with the frontier and greedy planners on
        1,000 x 1,000 cells; random, rhnbv and hqc need less per cell), so the default of
        25 M cells (e.g. 5,000 x 5,000) is about 1.5 GB per process.
    max_image_pixels : int
        Pixels (``width x height``) of a ROS map image, checked from the image header before
        any pixel is decoded. Decoding holds about 30 (PGM) to 60 (colour through Pillow)
        bytes per pixel, so the default of 64 M pixels (8,000 x 8,000) is 2 to 4 GB. Pillow
        itself refuses images above twice ``PIL.Image.MAX_IMAGE_PIXELS`` (179 M pixels by
        default); raise that too to go beyond it.
    max_file_bytes : int
        Size of a YAML file (scene, map or options) or YAML text [bytes], checked before
        parsing. The pure-Python parser takes about 5 s and 150 MB per MB (measured on a
        scene of one 60,000-point polygon); a scene file is a few KB. Default 1 MB.
    max_yaml_aliases : int
        YAML aliases (``*name``) allowed in one document. Default 0: scene, map and option
        files need none, and aliases are how a small file expands into gigabytes ("billion
        laughs"). When raised, a document whose alias-expanded node count exceeds
        ``max_file_bytes`` (the most an alias-free file of that size can hold) is refused
        too.
    max_yaml_depth : int
        Nesting depth of YAML nodes. Default 64 (a scene needs 6, its numbers counted);
        beyond about 300 the parser would exhaust Python's recursion limit.
    max_json_depth : int
        Nesting depth of a JSON document (an episode record, ``claims.json``, a results
        table's metadata). Default 64 (an episode record needs 6); Python's JSON parser
        exhausts the recursion limit at about 1,000.
    max_string_chars : int
        Characters of one string read from a record or a results table, checked before the
        table's values are converted (one string repeated per row is held once per row).
        Default 100,000 (the longest a report writes is an error message of a few hundred).
    max_record_bytes : int
        Bytes of a JSON record (an episode, ``claims.json``) and of a compressed input once
        inflated (a results table's metadata), checked before reading, and while inflating,
        never after. Default 100 MB (an episode of 10,000 ``hqc`` views is about 50 MB; the
        full suite's metadata about 2 MB).
    max_generated_cells : int
        Grid cells of a generated scene (``scenes --generate``, ``gen:`` references).
        Generation repairs the draft by flood fills until it is connected, so its time and
        memory grow faster than the cells (measured at 160,000 cells: rooms 0.4 s and 120 MB,
        maze 5 s and 310 MB, clutter 6 s and 110 MB; a 640,000-cell maze ran past 200 s). Default
        250,000 (e.g. 125 x 125 units at the default 0.25).
    max_range : float
        Camera range [units]. Default 1e6: no scene needs more, and a range near the
        largest float overflows the sensor's cell arithmetic.
    max_clearance_cells : float
        Robot clearance radius in cells (``clearance / resolution``). Every motion check
        allocates the clearance disk's bounding square, so the default of 1,000 cells is a
        2,001 x 2,001 square (about 200 MB of work arrays per check).
    max_qubits : int
        Qubits of a variational circuit (the ``hqc`` planner: ``3 q_p - 2``; the paper's
        ``q_p = 4`` gives 10). A statevector of ``n`` qubits is ``16 * 2**n`` bytes and the
        statevector engine holds up to ``max_batch`` (256) of them, so the default of 20
        qubits is 16 MB per state and at most 4 GB per batch.
    max_circuit_size : int
        Qubits x layers of a variational circuit (the paper: 10 x 5 = 50). Building and
        compiling the circuit takes about 4 KB per qubit-layer (measured: 4.2 MB for 10
        qubits x 1,000 layers) and every optimizer iteration evaluates every layer; the
        default of 10,000 is e.g. 1,000 layers at 10 qubits.
    max_shots : int
        Measurement shots per view. Aer draws every shot (measured: 2.4 s and about 235 MB
        for 10**6 shots of 10 qubits); the default is 10**6 (the paper: 1024).
    max_iterations : int
        Optimizer iterations per view (and other iteration budgets). SPSA draws its
        perturbations up front (8 bytes x iterations x parameters), so the default of 100,000
        is 80 MB for the paper's 100 parameters (the paper: 150 iterations).
    max_views : int
        View budget of an episode (and other view counts). A view's record holds the
        planner's diagnostics (about 5 KB for ``hqc`` at 10 iterations) and ``--gif`` renders
        one frame per view (about 0.5 MB each, all held until the GIF is written), so the
        default of 10,000 views is up to about 5 GB with ``--gif``.
    max_candidates : int
        Viewpoint candidates of the oracle bound (lattice positions x headings). Each holds
        the cells it sees (up to about 1,000 with the paper's camera on 0.25-unit cells, 4 KB
        as int32), so the default of 10**6 is up to about 4 GB (S1 at the default spacing of
        0.5 and 16 headings: 25,600).
    max_tasks : int
        Runs of a reproduction sweep (seeds x arms x scenes, before deduplication). Each
        writes a record of about 60 KB (the quick suite's episodes), so the default of
        100,000 is about 6 GB on disk (the full suite at 10 seeds: 1,010 runs).
    max_workers : int
        Local worker processes of a sweep. Each is an interpreter of about 200 MB (measured:
        190 MB peak for one ``hqcnbv run``), so the default of 64 is about 13 GB.
    max_count : int
        Every other count option (headings, candidates, tries, windows, resamplings, batch
        sizes, ...). Default 100,000 (measured: the greedy planner with 100,000 headings
        takes 4 s and 235 MB for 3 views of S1).

    Notes
    -----
    A breach is one :class:`~hqcnbv.errors.ConfigError` (or :class:`~hqcnbv.errors.SceneError` /
    :class:`~hqcnbv.errors.MapError`) naming the file or option, the size asked for and the limit.
    A user with a big map raises the one limit that stops it, knowingly:

    >>> from hqcnbv.foundation.limits import Limits
    >>> Limits(max_cells=100_000_000).max_cells
    100000000

    Functions that check a limit take ``limits=None``, meaning :func:`active_limits`.
    """

    max_cells: int = 25_000_000
    max_image_pixels: int = 64_000_000
    max_file_bytes: int = 1_000_000
    max_yaml_aliases: int = 0
    max_yaml_depth: int = 64
    max_json_depth: int = 64
    max_string_chars: int = 100_000
    max_record_bytes: int = 100_000_000
    max_generated_cells: int = 250_000
    max_range: float = 1e6
    max_clearance_cells: float = 1000.0
    max_qubits: int = 20
    max_circuit_size: int = 10_000
    max_shots: int = 1_000_000
    max_iterations: int = 100_000
    max_views: int = 10_000
    max_candidates: int = 1_000_000
    max_tasks: int = 100_000
    max_workers: int = 64
    max_count: int = 100_000

    def __post_init__(self) -> None:
        check_int(self.max_cells, "max_cells", minimum=1)
        check_int(self.max_image_pixels, "max_image_pixels", minimum=1)
        check_int(self.max_file_bytes, "max_file_bytes", minimum=1)
        check_int(self.max_yaml_aliases, "max_yaml_aliases", minimum=0)
        check_int(self.max_yaml_depth, "max_yaml_depth", minimum=1)
        for name in ("max_json_depth", "max_string_chars", "max_record_bytes",
                     "max_generated_cells"):
            check_int(getattr(self, name), name, minimum=1)
        check_positive(self.max_range, "max_range")
        check_positive(self.max_clearance_cells, "max_clearance_cells")
        for name in COUNT_LIMITS:
            check_int(getattr(self, name), name, minimum=1)


DEFAULT_LIMITS = Limits()
"""The limits used when a function is given ``limits=None``."""

_ACTIVE: contextvars.ContextVar[Limits] = contextvars.ContextVar("hqcnbv_limits",
                                                                  default=DEFAULT_LIMITS)


def active_limits() -> Limits:
    """The limits of the innermost :func:`use_limits` block, else :data:`DEFAULT_LIMITS`."""
    return _ACTIVE.get()


@contextmanager
def use_limits(limits: Limits) -> Iterator[Limits]:
    """Make ``limits`` the :func:`active_limits` inside the block (this thread or task only;
    worker processes start with :data:`DEFAULT_LIMITS`)."""
    if not isinstance(limits, Limits):
        raise ConfigError(f"expected a Limits, got {type(limits).__name__}", field="limits")
    token = _ACTIVE.set(limits)
    try:
        yield limits
    finally:
        _ACTIVE.reset(token)


def show_number(value: Any) -> str:
    """``value`` for an error message, short: an integer of more than 12 digits as
    ``~1.2e+300`` (never its 300 digits), anything else by its ``repr``, cut at 60 characters."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**12:
        digits = math.log10(abs(value))  # exact enough for any int, unlike float(value)
        exp = int(digits)
        mantissa = 10 ** (digits - exp)
        if mantissa >= 9.95:
            mantissa, exp = 1.0, exp + 1
        return f"{'-' if value < 0 else ''}~{mantissa:.1f}e+{exp:02d}"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_count(value: Any, name: str, *, minimum: int = 0, limit: str = "max_count",
                limits: Limits | None = None) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value`` is an integer in
    ``[minimum, limits.<limit>]``.

    Parameters
    ----------
    value : Any
        The count.
    name : str
        The option, as the error names it (the error's ``field``).
    minimum : int
        Smallest allowed value.
    limit : str
        The :class:`Limits` field bounding it (one of :data:`COUNT_LIMITS`).
    limits : Limits, optional
        Default :func:`active_limits`.

    Notes
    -----
    Option records (planner, engine and optimizer options), which are built from plain mappings,
    check their counts against :func:`active_limits` through this function:

    >>> from hqcnbv.foundation.limits import Limits, check_count, use_limits
    >>> check_count(200_000, "tries", minimum=1)
    Traceback (most recent call last):
    ...
    hqcnbv.errors.ConfigError: tries: 200000 is above the limit of 100000 (Limits.max_count)
    >>> with use_limits(Limits(max_count=10**6)):
    ...     check_count(200_000, "tries", minimum=1)
    """
    if limit not in COUNT_LIMITS:
        raise ValueError(f"unknown count limit {limit!r} (known: {', '.join(COUNT_LIMITS)})")
    high = getattr(active_limits() if limits is None else limits, limit)
    if isinstance(value, int) and not isinstance(value, bool) and value > high:
        raise ConfigError(f"{show_number(value)} is above the limit of {high} "
                          f"(Limits.{limit})", field=name)
    if isinstance(value, int) and not isinstance(value, bool) and value < minimum:
        raise ConfigError(f"must be an integer >= {minimum}, got {show_number(value)}",
                          field=name)
    check_int(value, name, minimum=minimum)


def check_circuit(n_qubits: int, layers: int, *, qubits_name: str = "qubits",
                  layers_name: str = "layers", limits: Limits | None = None) -> None:
    """Raise :class:`ConfigError` if a circuit of ``n_qubits`` x ``layers`` breaks
    ``Limits.max_qubits`` (naming ``qubits_name``) or ``Limits.max_circuit_size`` (naming
    ``layers_name``)."""
    lim = active_limits() if limits is None else limits
    if n_qubits > lim.max_qubits:
        raise ConfigError(f"{show_number(n_qubits)} qubits, above the limit of "
                          f"{lim.max_qubits} (Limits.max_qubits)", field=qubits_name)
    size = n_qubits * layers
    if size > lim.max_circuit_size:
        raise ConfigError(f"{n_qubits} qubits x {show_number(layers)} layers = "
                          f"{show_number(size)} qubit-layers, above the limit of "
                          f"{lim.max_circuit_size} (Limits.max_circuit_size)", field=layers_name)
