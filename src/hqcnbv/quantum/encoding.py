"""Qubit encoding of a viewpoint and its decoding (paper section 4.2.1-4.2.2).

The ``n = 2 + 2*(q_p - 2) + q_p`` qubits are split into four consecutive groups:

==========  ===========================  ==========================================
group       qubits (``q_p = 4``)         meaning
==========  ===========================  ==========================================
``dir``     0, 1                         main direction E / N / W / S
``dist``    2 .. 2+q_p-3   (2, 3)        step length index
``adj``     next q_p-2     (4, 5)        angular offset index (direction tuning)
``orient``  last q_p       (6, 7, 8, 9)  absolute camera heading index
==========  ===========================  ==========================================

Bit conventions (pinned by tests):

- A *bitstring* is Qiskit's: little-endian, qubit 0 is the **rightmost** character. An
  *index* ``k`` of a probability vector has qubit ``i`` in bit ``i`` of ``k``.
- Inside a group the **first** qubit of the group is the **most significant** bit of the
  group's value. This matches the paper's significance weights ``2^-(i+1)`` (``i = 0`` is the
  heaviest bit) in ``H_dist``, ``H_adj`` and ``H_orient``.
- The main direction is read from ``(q0, q1)`` as the value ``2*q0 + q1``:
  ``(0,0) = E``, ``(0,1) = N``, ``(1,0) = W``, ``(1,1) = S``. Qubit 0 set means W or S and
  qubit 1 set means N or S. This follows the signs of the paper's ``H_dir``: with
  ``alpha_Z1 = lambda_dir * tanh(e_W + e_S - e_E - e_N)`` a positive coefficient (W/S more
  unexplored) lowers the energy of ``Z_0 = -1``, i.e. of qubit 0 = 1; likewise
  ``alpha_Z2`` and qubit 1 for N/S.

The move is ``target = pose + step * (cos, sin)(direction_angle + offset)`` and the new camera
heading is the absolute table heading selected by the orientation bits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.world.pose import Pose, wrap_angle

__all__ = [
    "QubitLayout",
    "DIRECTIONS",
    "DIRECTION_ANGLES",
    "GROUP_NAMES",
    "DecodeTables",
    "Decoded",
    "bits_of",
    "group_value",
    "group_bits",
    "index_of_bits",
    "bits_of_index",
    "bitstring_of",
    "decode",
    "heading_bits",
    "heading_index",
]

DIRECTIONS: tuple[str, str, str, str] = ("E", "N", "W", "S")
"""Main directions by value ``2*q0 + q1`` of the direction group."""

DIRECTION_ANGLES: tuple[float, float, float, float] = (0.0, math.pi / 2, math.pi, -math.pi / 2)
"""Angles of :data:`DIRECTIONS` [rad] from +x, counter-clockwise."""

GROUP_NAMES: tuple[str, str, str, str] = ("dir", "dist", "adj", "orient")


@dataclass(frozen=True)
class QubitLayout(OptionsMixin):
    """Which qubit encodes what; everything derives from ``q_p``.

    Parameters
    ----------
    q_p : int
        Qubits per parameter (the paper's ``q_p``; 4 in the paper, giving 10 qubits). The
        direction group always has 2 qubits, distance and adjustment ``q_p - 2`` each and the
        orientation ``q_p``. Must be at least 3.
    """

    q_p: int = 4

    def __post_init__(self) -> None:
        if not isinstance(self.q_p, int) or isinstance(self.q_p, bool) or self.q_p < 3:
            raise ConfigError(f"must be an integer >= 3, got {self.q_p!r}", field="q_p")

    @property
    def n_qubits(self) -> int:
        """``n = 2 + 2*(q_p - 2) + q_p``."""
        return 2 + 2 * (self.q_p - 2) + self.q_p

    @property
    def dir(self) -> tuple[int, ...]:
        """Qubits of the main direction, ``(0, 1)``."""
        return (0, 1)

    @property
    def dist(self) -> tuple[int, ...]:
        """Qubits of the step length, ``2 .. 2 + q_p - 3``."""
        return tuple(range(2, 2 + self.q_p - 2))

    @property
    def adj(self) -> tuple[int, ...]:
        """Qubits of the angular offset (the ``q_p - 2`` after the distance group)."""
        s = 2 + self.q_p - 2
        return tuple(range(s, s + self.q_p - 2))

    @property
    def orient(self) -> tuple[int, ...]:
        """Qubits of the camera heading (the last ``q_p``)."""
        s = 2 + 2 * (self.q_p - 2)
        return tuple(range(s, s + self.q_p))

    @property
    def groups(self) -> dict[str, tuple[int, ...]]:
        """``{"dir": ..., "dist": ..., "adj": ..., "orient": ...}`` in qubit order."""
        return {"dir": self.dir, "dist": self.dist, "adj": self.adj, "orient": self.orient}

    @property
    def starts(self) -> dict[str, int]:
        """The paper's ``l_g``: first qubit of each group."""
        return {name: qs[0] for name, qs in self.groups.items()}

    @property
    def sizes(self) -> dict[str, int]:
        """The paper's ``n_g``: number of qubits of each group."""
        return {name: len(qs) for name, qs in self.groups.items()}


def _check_bits(bits: Sequence[int], n: int | None = None) -> tuple[int, ...]:
    out = tuple(int(b) for b in bits)
    if any(b not in (0, 1) for b in out):
        raise ConfigError(f"bits must be 0 or 1, got {tuple(bits)!r}", field="bits")
    if n is not None and len(out) != n:
        raise ConfigError(f"expected {n} bits, got {len(out)}", field="bits")
    return out


def bits_of(bitstring: str, layout: QubitLayout | None = None) -> tuple[int, ...]:
    """Bits of a Qiskit bitstring by qubit index (``bits[i]`` is qubit ``i``).

    Parameters
    ----------
    bitstring : str
        Qiskit little-endian bitstring: qubit 0 is the rightmost character.
    layout : QubitLayout, optional
        When given, the length must be ``layout.n_qubits``.

    Examples
    --------
    >>> bits_of("0000000001")
    (1, 0, 0, 0, 0, 0, 0, 0, 0, 0)
    """
    if not isinstance(bitstring, str) or not bitstring or set(bitstring) - {"0", "1"}:
        raise ConfigError(f"not a bitstring of 0/1 characters: {bitstring!r}", field="bitstring")
    if layout is not None and len(bitstring) != layout.n_qubits:
        raise ConfigError(f"expected {layout.n_qubits} bits, got {len(bitstring)} in "
                          f"{bitstring!r}", field="bitstring")
    return tuple(int(c) for c in reversed(bitstring))


def bitstring_of(bits: Sequence[int]) -> str:
    """Qiskit bitstring of bits given by qubit index (inverse of :func:`bits_of`)."""
    return "".join(str(b) for b in reversed(_check_bits(bits)))


def index_of_bits(bits: Sequence[int]) -> int:
    """Basis-state index ``k`` with qubit ``i`` in bit ``i`` (bits by qubit index)."""
    return sum(b << i for i, b in enumerate(_check_bits(bits)))


def bits_of_index(index: int, n_qubits: int) -> tuple[int, ...]:
    """Bits by qubit index of basis-state index ``index`` on ``n_qubits`` qubits."""
    if not 0 <= int(index) < (1 << n_qubits):
        raise ConfigError(f"index {index} out of range for {n_qubits} qubits", field="index")
    return tuple((int(index) >> i) & 1 for i in range(n_qubits))


def group_bits(bits: Sequence[int], group: Sequence[int]) -> tuple[int, ...]:
    """The bits of ``group``'s qubits, most significant (first qubit of the group) first."""
    return tuple(int(bits[q]) for q in group)


def group_value(bits: Sequence[int], group: Sequence[int]) -> int:
    """Integer value of a group: its first qubit is the most significant bit.

    Examples
    --------
    >>> group_value((0, 0, 1, 0), (2, 3))  # qubit 2 set, qubit 3 clear -> binary 10
    2
    """
    v = 0
    for q in group:
        v = (v << 1) | int(bits[q])
    return v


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
        if not (isinstance(self.max_step, int | float) and math.isfinite(self.max_step)
                and self.max_step > 0):
            raise ConfigError(f"must be a positive number, got {self.max_step!r}",
                              field="max_step")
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
        if self.steps is not None and any(s < 0 for s in self.steps):
            raise ConfigError(f"steps must be non-negative, got {self.steps!r}", field="steps")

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


@dataclass(frozen=True)
class Decoded:
    """A decoded measurement outcome.

    Attributes
    ----------
    bitstring : str
        The Qiskit bitstring decoded.
    direction : int
        Main direction value (index into :data:`DIRECTIONS`).
    direction_name : str
        ``"E"``, ``"N"``, ``"W"`` or ``"S"``.
    distance_index, adjust_index, orient_index : int
        Group values.
    step : float
        Step length [units].
    offset : float
        Angular offset added to the main direction [rad].
    move_angle : float
        ``direction angle + offset``, wrapped [rad].
    heading : float
        New absolute camera heading [rad].
    target : Pose
        ``(x + step*cos(move_angle), y + step*sin(move_angle), heading)``.
    """

    bitstring: str
    direction: int
    direction_name: str
    distance_index: int
    adjust_index: int
    orient_index: int
    step: float
    offset: float
    move_angle: float
    heading: float
    target: Pose

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "bitstring": self.bitstring, "direction": self.direction,
            "direction_name": self.direction_name, "distance_index": self.distance_index,
            "adjust_index": self.adjust_index, "orient_index": self.orient_index,
            "step": self.step, "offset": self.offset, "move_angle": self.move_angle,
            "heading": self.heading, "target": list(self.target),
        }


def decode(bitstring: str, pose: Pose, *, layout: QubitLayout | None = None,
           tables: DecodeTables | None = None) -> Decoded:
    """Decode a measured bitstring into the next viewpoint.

    Parameters
    ----------
    bitstring : str
        Qiskit bitstring (qubit 0 rightmost) of ``layout.n_qubits`` characters.
    pose : Pose
        The current pose ``(x [units], y [units], theta [rad])``.
    layout : QubitLayout, optional
        Default ``QubitLayout()`` (10 qubits).
    tables : DecodeTables, optional
        Default ``DecodeTables()``.

    Returns
    -------
    Decoded
        The decoded move; ``target`` may be invalid (the caller validates it).
    """
    layout = layout or QubitLayout()
    tables = tables or DecodeTables()
    bits = bits_of(bitstring, layout)
    d = group_value(bits, layout.dir)
    k_dist = group_value(bits, layout.dist)
    k_adj = group_value(bits, layout.adj)
    k_or = group_value(bits, layout.orient)
    step = tables.step_table(layout)[k_dist]
    offset = tables.offset_table(layout)[k_adj]
    heading = tables.heading_table(layout)[k_or]
    move = wrap_angle(DIRECTION_ANGLES[d] + offset)
    x, y, _ = pose
    target = Pose(float(x + step * math.cos(move)), float(y + step * math.sin(move)), heading)
    return Decoded(bitstring=bitstring, direction=d, direction_name=DIRECTIONS[d],
                   distance_index=k_dist, adjust_index=k_adj, orient_index=k_or, step=step,
                   offset=offset, move_angle=move, heading=heading, target=target)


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
