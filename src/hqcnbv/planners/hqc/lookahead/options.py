"""Options of the ``lookahead`` formulation (``HQCOptions.lookahead``)."""

from __future__ import annotations

from dataclasses import dataclass

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int, check_positive
from hqcnbv.quantum.registers import ENTANGLERS

__all__ = ["LookaheadOptions", "HORIZONS", "MAX_QUBITS", "CODES"]

HORIZONS: tuple[int, ...] = (2,)
"""Views planned jointly (only 2: two registers)."""

MAX_QUBITS = 16
"""Largest total register size (``2 * (position_bits + heading_bits)``)."""

CODES: tuple[str, ...] = ("ranked", "grid")
"""What a register's local code names (see :class:`LookaheadOptions`)."""


@dataclass(frozen=True)
class LookaheadOptions(OptionsMixin):
    """What the ``lookahead`` formulation builds (candidates, weights ``lambda_m``,
    ``lambda_s``, normalisations and the solver come from ``HQCOptions.objective``).

    Parameters
    ----------
    horizon : int
        Views planned jointly; only 2.
    position_bits, heading_bits : int
        One register's code size (see ``codes``); both registers alike, at most
        :data:`MAX_QUBITS` qubits in all (default 4 + 2: 2 x 6 = 12 qubits, chosen by the
        step-time measurement of ``benchmarks/bench_lookahead.py``).
    gamma : float
        Weight of the second view's new cells ``E(x2 | x1)`` (default 0.25: tuned with the
        exact pair argmin on the tuning scenes, ``benchmarks/tuning/lookahead.yaml``; the
        issue's cost with ``gamma = 1`` is an option).
    entanglers : {"inter", "intra", "none"}
        CNOTs of the register ansatz (:mod:`hqcnbv.quantum.registers`).
    codes : {"ranked", "grid"}
        What a register's ``position_bits + heading_bits`` qubits name. ``"ranked"`` (default):
        the ``2**(position_bits + heading_bits)`` best views (position, heading) of the
        objective formulation's own candidates and headings, by its one-view cost ``J``
        (code 0 the best), so that the first view is chosen among the views the one-view
        planner ranks highest. ``"grid"``: the best ``2**position_bits`` positions times
        ``2**heading_bits`` evenly spaced headings.
    """

    horizon: int = 2
    position_bits: int = 4
    heading_bits: int = 2
    gamma: float = 0.25
    entanglers: str = "inter"
    codes: str = "ranked"

    def __post_init__(self) -> None:
        check_int(self.horizon, "horizon")
        if self.horizon not in HORIZONS:
            raise ConfigError(f"must be 2 (two views planned jointly), got {self.horizon!r}",
                              field="horizon")
        check_int(self.position_bits, "position_bits", minimum=3)
        check_int(self.heading_bits, "heading_bits", minimum=1)
        if self.horizon * (self.position_bits + self.heading_bits) > MAX_QUBITS:
            raise ConfigError(f"must give at most {MAX_QUBITS} qubits in all, got "
                              f"{self.horizon} x ({self.position_bits} + {self.heading_bits})",
                              field="position_bits")
        check_positive(self.gamma, "gamma", allow_zero=True)
        check_choice(self.entanglers, "entanglers", ENTANGLERS)
        check_choice(self.codes, "codes", CODES)

    @property
    def register_bits(self) -> int:
        return self.position_bits + self.heading_bits
