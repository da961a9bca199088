"""Qubit layout of a viewpoint and the bit conventions (paper section 4.2.1).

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

What the group values mean as a move (the decode tables, DecodeParameters) belongs to the
``hqc`` planner: :mod:`hqcnbv.planners.hqc.tables` and :mod:`hqcnbv.planners.hqc.decoding`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin

__all__ = [
    "QubitLayout",
    "GROUP_NAMES",
    "bits_of",
    "group_value",
    "group_bits",
    "index_of_bits",
    "bits_of_index",
    "bitstring_of",
]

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
