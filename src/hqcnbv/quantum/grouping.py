"""Qubit groups of any size for the parameter-centric ansatz.

:class:`~hqcnbv.quantum.encoding.QubitLayout` derives the paper's four groups from ``q_p``
(``n = 3 q_p - 2``: 7, 10, 13, 16 qubits). :class:`GroupedLayout` gives the same four named
groups (``dir``, ``dist``, ``adj``, ``orient``, consecutive, in that order) with any sizes, so
the ansatz (its intra-group chains and the paper's inter-group CNOTs between the groups' first
qubits) can be built on any ``n >= 4``: e.g. 12 or 14 qubits for a code over more candidates.
"""

from __future__ import annotations

from dataclasses import dataclass

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int
from hqcnbv.quantum.encoding import GROUP_NAMES

__all__ = ["GroupedLayout", "grouped_layout"]


@dataclass(frozen=True)
class GroupedLayout(OptionsMixin):
    """The four groups of the parameter-centric ansatz with free sizes (each at least 1).

    Parameters
    ----------
    dir_size, dist_size, adj_size, orient_size : int
        Qubits of each group; the groups are consecutive, ``dir`` first.
    """

    dir_size: int = 2
    dist_size: int = 2
    adj_size: int = 2
    orient_size: int = 4

    def __post_init__(self) -> None:
        for name in ("dir_size", "dist_size", "adj_size", "orient_size"):
            check_int(getattr(self, name), name, minimum=1)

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
    def starts(self) -> dict[str, int]:
        """First qubit of each group (the paper's ``l_g``)."""
        return {name: qs[0] for name, qs in self.groups.items()}

    @property
    def sizes(self) -> dict[str, int]:
        """Qubits of each group (the paper's ``n_g``)."""
        return {name: len(qs) for name, qs in self.groups.items()}


def grouped_layout(n_qubits: int) -> GroupedLayout:
    """A layout on ``n_qubits >= 4`` qubits shaped like the paper's 10-qubit one: ``dir`` 2
    qubits, ``orient`` about ``(n + 2) / 3``, the rest split between ``dist`` and ``adj``
    (``n = 10`` gives the paper's 2/2/2/4)."""
    check_int(n_qubits, "n_qubits", minimum=4)
    orient = max(1, min(n_qubits - 3, (n_qubits + 2) // 3))
    rest = n_qubits - 2 - orient
    if rest < 2:
        raise ConfigError(f"cannot split {n_qubits} qubits into four groups",
                          field="n_qubits")
    return GroupedLayout(2, (rest + 1) // 2, rest // 2, orient)
