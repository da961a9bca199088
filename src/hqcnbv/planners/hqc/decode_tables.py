"""The decode tables of the ``hqc`` planner: what each qubit group's value means as a move
(read by :func:`hqcnbv.planners.hqc.decoding.decode`); the group values follow the bit
conventions of :mod:`hqcnbv.quantum.encoding`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_positive
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.world.pose import wrap_angle

__all__ = [
    "DIRECTIONS",
    "DIRECTION_ANGLES",
    "DecodeTables",
    "heading_index",
    "heading_bits",
]

DIRECTIONS: tuple[str, str, str, str] = ("E", "N", "W", "S")
"""Main directions by value ``2*q0 + q1`` of the direction group."""

DIRECTION_ANGLES: tuple[float, float, float, float] = (0.0, math.pi / 2, math.pi, -math.pi / 2)
"""Angles of :data:`DIRECTIONS` [rad] from +x, counter-clockwise."""


@dataclass(frozen=True)
class DecodeTables(OptionsMixin):
    """Lookup tables from group values to physical quantities.

    ``None`` entries derive from the layout's ``q_p`` (see the ``*_table`` methods).

    Parameters
    ----------
    steps : tuple of float, optional
        Step length per distance value [units], ``2^(q_p-2)`` entries, value 0 first. Default:
        ``max_step * (k + 1) / 2^(q_p-2)``, i.e. ``(1, 2, 3, 4)`` for ``q_p = 4``. Larger values
        mean longer steps, so the paper's positive ``alpha_Z_dist`` (which favours bits set)
        pushes to long steps when obstacles are far.
    offsets : tuple of float, optional
        Angular offset per adjustment value [rad], ``2^(q_p-2)`` entries. Default: evenly
        spaced by ``(pi/2) / 2^(q_p-2)`` and centred on the main direction,
        ``(-3pi/16, -pi/16, pi/16, 3pi/16)`` for ``q_p = 4``. With 4 main directions this
        gives ``4 * 2^(q_p-2)`` evenly spaced move directions (16 for ``q_p = 4``, every
        ``pi/8``), and each main direction covers exactly its own quadrant
        ``[-pi/4, pi/4]`` around the cardinal axis, symmetric, so no direction is favoured.
    headings : tuple of float, optional
        Absolute camera heading per orientation value [rad], ``2^q_p`` entries. Default:
        ``wrap(2*pi*k / 2^q_p)``, i.e. 16 headings every ``pi/8`` starting at +x.
    max_step : float
        Longest derived step [units]; default 4, half the paper's sensor range of 8.
    """

    steps: tuple[float, ...] | None = None
    offsets: tuple[float, ...] | None = None
    headings: tuple[float, ...] | None = None
    max_step: float = 4.0

    def __post_init__(self) -> None:
        check_positive(self.max_step, "max_step")
        for name in ("steps", "offsets", "headings"):
            v = getattr(self, name)
            if v is None:
                continue
            if isinstance(v, list):  # from_dict / YAML give lists
                v = tuple(v)
                object.__setattr__(self, name, v)
            if not isinstance(v, tuple) or not v or not all(
                    isinstance(x, int | float) and math.isfinite(x) for x in v):
                raise ConfigError(f"must be a non-empty tuple of finite numbers, got {v!r}",
                                  field=name)
        for step in self.steps or ():
            check_positive(step, "steps", allow_zero=True)

    @classmethod
    def for_camera(cls, camera_range: float, *, fraction: float = 0.5) -> DecodeTables:
        """Tables whose longest step is ``fraction * camera_range`` [units]."""
        return cls(max_step=fraction * camera_range)

    @staticmethod
    def _sized(values: tuple[float, ...], n: int, name: str) -> tuple[float, ...]:
        if len(values) != n:
            raise ConfigError(f"needs {n} entries for this layout, got {len(values)}",
                              field=name)
        return tuple(float(v) for v in values)

    def step_table(self, layout: QubitLayout) -> tuple[float, ...]:
        """Step length per distance value [units]."""
        n = 1 << len(layout.dist)
        if self.steps is not None:
            return self._sized(self.steps, n, "steps")
        return tuple(self.max_step * (k + 1) / n for k in range(n))

    def offset_table(self, layout: QubitLayout) -> tuple[float, ...]:
        """Angular offset per adjustment value [rad]."""
        n = 1 << len(layout.adj)
        if self.offsets is not None:
            return self._sized(self.offsets, n, "offsets")
        spacing = (math.pi / 2) / n
        return tuple((k + 0.5 - n / 2) * spacing for k in range(n))

    def heading_table(self, layout: QubitLayout) -> tuple[float, ...]:
        """Absolute camera heading per orientation value [rad], wrapped into ``[-pi, pi)``."""
        n = 1 << len(layout.orient)
        if self.headings is not None:
            return tuple(wrap_angle(h) for h in self._sized(self.headings, n, "headings"))
        return tuple(wrap_angle(2 * math.pi * k / n) for k in range(n))


def heading_index(angle: float, *, layout: QubitLayout | None = None,
                  tables: DecodeTables | None = None) -> int:
    """Orientation value whose table heading is nearest ``angle`` [rad] (circular distance)."""
    layout = layout or QubitLayout()
    tables = tables or DecodeTables()
    table = np.asarray(tables.heading_table(layout))
    diff = np.abs((table - float(angle) + math.pi) % (2 * math.pi) - math.pi)
    return int(np.argmin(diff))


def heading_bits(angle: float, *, layout: QubitLayout | None = None,
                 tables: DecodeTables | None = None) -> tuple[int, ...]:
    """Orientation-group bits of the table heading nearest ``angle``.

    Returns the bits in group order: element ``i`` is the bit of qubit
    ``layout.orient[i]``, so element 0 is the most significant bit. This is the target for the
    paper's ``b_i`` in ``alpha_Z_orient,i``: since ``Z`` has eigenvalue ``+1`` on bit 0, the
    term ``alpha * Z_i`` with ``alpha = lambda * ... * b_i`` is minimised at the target bit
    when ``b_i = 2*bit_i - 1``.

    Parameters
    ----------
    angle : float
        Desired heading [rad].
    """
    layout = layout or QubitLayout()
    k = heading_index(angle, layout=layout, tables=tables)
    n = len(layout.orient)
    return tuple((k >> (n - 1 - i)) & 1 for i in range(n))
