"""Readout of the optimised state: a decision from its shots, by each mode of :data:`READOUTS`."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.validation import check_choice
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines.base import sample_counts

__all__ = [
    "READOUTS",
    "majority_vote",
    "lowest_cost",
    "lowest_index",
    "read_out",
    "sign_readout",
    "sample_counts",
    "z_expectations",
    "bitstring_of_index",
]


def bitstring_of_index(index: int, n_qubits: int) -> str:
    """Qiskit bitstring (qubit 0 rightmost) of basis-state index ``index``."""
    return format(int(index), f"0{n_qubits}b")


def majority_vote(counts: Mapping[str, int]) -> tuple[str, int]:
    """The most frequent bitstring and its count; ties go to the lowest integer value.

    Examples
    --------
    >>> majority_vote({"10": 5, "01": 5, "11": 2})
    ('01', 5)
    """
    if not counts:
        raise ConfigError("no shots to vote on", field="counts")
    best = min(counts.items(), key=lambda kv: (-int(kv[1]), int(kv[0], 2)))
    return best[0], int(best[1])


def lowest_index(codes: ArrayLike, cost: DiagonalCost) -> int:
    """The basis-state index of lowest ``J`` among ``codes`` (ties: the lowest index)."""
    c = np.unique(np.asarray(codes, dtype=np.intp))
    return int(c[int(np.argmin(cost.values[c]))])


def lowest_cost(counts: Mapping[str, int], cost: DiagonalCost) -> tuple[str, int]:
    """The sampled bitstring of lowest ``J`` and its count; ties go to the lowest index.

    Notes
    -----
    The natural readout of CVaR, which is flat once the best state holds the tail mass, so
    the most frequent bitstring need not be the best one sampled.

    Examples
    --------
    >>> lowest_cost({"00": 9, "10": 1}, DiagonalCost([2.0, 3.0, 1.0, 0.0]))
    ('10', 1)
    """
    if any(len(bs) != cost.n_qubits for bs in counts):
        raise ConfigError(f"bitstrings must have {cost.n_qubits} bits", field="counts")
    codes = [int(bs, 2) for bs, c in counts.items() if c > 0]
    if not codes:
        raise ConfigError("no shots to read out", field="counts")
    best = cost.bitstring(lowest_index(codes, cost))
    return best, int(counts[best])


READOUTS: tuple[str, ...] = ("majority", "lowest", "sign")
"""Readouts of :func:`read_out`: the paper's majority vote, the lowest-``J`` sample and the
signs of ``<Z_i>``."""


def read_out(counts: Mapping[str, int], mode: str = "majority",
             cost: DiagonalCost | None = None) -> tuple[str, int]:
    """The decided bitstring of shot counts and how many shots gave it.

    Parameters
    ----------
    counts : mapping
        Qiskit bitstring -> count.
    mode : {"majority", "lowest", "sign"}
        :func:`majority_vote`, :func:`lowest_cost` (needs ``cost``) or :func:`sign_readout`
        (its bitstring's count may be 0).
    cost : DiagonalCost, optional
    """
    check_choice(mode, "readout", READOUTS)
    if not counts:
        raise ConfigError("no shots to read out", field="counts")
    if mode == "majority":
        return majority_vote(counts)
    if mode == "sign":
        bs = sign_readout(counts, None if cost is None else cost.n_qubits)
        return bs, int(counts.get(bs, 0))
    if cost is None:
        raise ConfigError("the lowest-cost readout needs the diagonal cost", field="readout")
    return lowest_cost(counts, cost)


def z_expectations(data: NDArray[np.float64] | Mapping[str, int],
                   n_qubits: int | None = None) -> NDArray[np.float64]:
    """``<Z_i>`` per qubit from a probability vector or shot counts."""
    if isinstance(data, Mapping):
        if not data:
            raise ConfigError("no shots", field="counts")
        n = n_qubits or len(next(iter(data)))
        z = np.zeros(n)
        total = 0
        for bs, c in data.items():
            bits = np.array([int(ch) for ch in reversed(bs)], dtype=np.float64)
            z += c * (1.0 - 2.0 * bits)
            total += c
        return z / total
    p = np.asarray(data, dtype=np.float64)
    n = n_qubits or int(round(np.log2(p.size)))
    idx = np.arange(p.size)
    return np.array([float(np.sum(p * (1.0 - 2.0 * ((idx >> i) & 1)))) for i in range(n)])


def sign_readout(data: NDArray[np.float64] | Mapping[str, int],
                 n_qubits: int | None = None) -> str:
    """Bitstring whose qubit ``i`` is 1 iff ``<Z_i> < 0`` (from probabilities or counts)."""
    z = z_expectations(data, n_qubits)
    return "".join("1" if z[i] < 0 else "0" for i in reversed(range(z.size)))
