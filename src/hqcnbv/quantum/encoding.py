"""The qubit layout of a viewpoint code (paper section 4.2.1) and its bit conventions (in
:class:`QubitLayout`'s Notes); the decode tables belong to
:mod:`hqcnbv.planners.hqc.decode_tables`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int

__all__ = [
    "QubitLayout",
    "grouped_layout",
    "GROUP_NAMES",
    "bits_of",
    "group_value",
    "group_bits",
    "index_of_bits",
    "bits_of_index",
    "bitstring_of",
]

GROUP_NAMES: tuple[str, str, str, str] = ("dir", "dist", "adj", "orient")


@dataclass(frozen=True, kw_only=True)
class QubitLayout(OptionsMixin):
    """Four consecutive qubit groups ``dir``, ``dist``, ``adj``, ``orient`` (each at least 1).

    Parameters
    ----------
    dir_size, dist_size, adj_size, orient_size : int
        Qubits of each group, ``dir`` first; the default is the paper's 10-qubit layout,
        :meth:`paper` ``(4)``.

    Notes
    -----
    The paper's layout for ``q_p`` qubits per parameter has ``n = 2 + 2 (q_p - 2) + q_p``
    qubits: ``dir`` 2 (main direction E / N / W / S), ``dist`` and ``adj`` ``q_p - 2`` each
    (step length and angular offset index), ``orient`` ``q_p`` (camera heading index).

    A layout is four consecutive groups ``dir``, ``dist``, ``adj``, ``orient`` of any sizes;
    :meth:`QubitLayout.paper` is the paper's (2, ``q_p - 2``, ``q_p - 2``, ``q_p``). A
    *bitstring* is Qiskit's (qubit 0 rightmost), an *index* ``k`` has qubit ``i`` in bit ``i``,
    and inside a group the first qubit is the most significant bit (the paper's ``2^-(i+1)``
    weights).
    """

    dir_size: int = 2
    dist_size: int = 2
    adj_size: int = 2
    orient_size: int = 4

    def __post_init__(self) -> None:
        for name in ("dir_size", "dist_size", "adj_size", "orient_size"):
            check_int(getattr(self, name), name, minimum=1)

    @classmethod
    def paper(cls, q_p: int = 4) -> QubitLayout:
        """The paper's layout for ``q_p >= 3`` qubits per parameter (10 qubits for 4)."""
        check_int(q_p, "q_p", minimum=3)
        return cls(dir_size=2, dist_size=q_p - 2, adj_size=q_p - 2, orient_size=q_p)

    @property
    def q_p(self) -> int | None:
        """The paper's ``q_p`` of a :meth:`paper` layout, else ``None``."""
        o = self.orient_size
        paper = self.dir_size == 2 and self.dist_size == self.adj_size == o - 2
        return o if paper else None

    @property
    def n_qubits(self) -> int:
        """The sum of the group sizes."""
        return self.dir_size + self.dist_size + self.adj_size + self.orient_size

    @property
    def groups(self) -> dict[str, tuple[int, ...]]:
        """``{"dir": ..., "dist": ..., "adj": ..., "orient": ...}`` in qubit order."""
        out: dict[str, tuple[int, ...]] = {}
        q = 0
        for name, size in zip(GROUP_NAMES, (self.dir_size, self.dist_size, self.adj_size,
                                            self.orient_size), strict=True):
            out[name] = tuple(range(q, q + size))
            q += size
        return out

    @property
    def dir(self) -> tuple[int, ...]:
        """Qubits of the main direction."""
        return self.groups["dir"]

    @property
    def dist(self) -> tuple[int, ...]:
        """Qubits of the step length."""
        return self.groups["dist"]

    @property
    def adj(self) -> tuple[int, ...]:
        """Qubits of the angular offset."""
        return self.groups["adj"]

    @property
    def orient(self) -> tuple[int, ...]:
        """Qubits of the camera heading."""
        return self.groups["orient"]

    @property
    def starts(self) -> dict[str, int]:
        """The paper's ``l_g``: first qubit of each group."""
        return {name: qs[0] for name, qs in self.groups.items()}

    @property
    def sizes(self) -> dict[str, int]:
        """The paper's ``n_g``: number of qubits of each group."""
        return {name: len(qs) for name, qs in self.groups.items()}


def grouped_layout(n_qubits: int) -> QubitLayout:
    """A layout on ``n_qubits >= 4`` qubits shaped like the paper's 10-qubit one: ``dir`` 2
    qubits, ``orient`` about ``(n + 2) / 3``, the rest split between ``dist`` and ``adj``
    (``n = 10`` gives the paper's 2/2/2/4)."""
    check_int(n_qubits, "n_qubits", minimum=4)
    orient = max(1, min(n_qubits - 3, (n_qubits + 2) // 3))
    rest = n_qubits - 2 - orient
    if rest < 2:
        raise ConfigError(f"cannot split {n_qubits} qubits into four groups",
                          field="n_qubits")
    return QubitLayout(dir_size=2, dist_size=(rest + 1) // 2, adj_size=rest // 2,
                       orient_size=orient)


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
