"""Readout of the optimised state: shots, the paper's MajorityVote, and a sign readout.

Algorithm 1 samples ``x ~ P(x) = |<x|U(theta*)|psi_0>|^2`` and takes the majority vote of the
samples. :func:`majority_vote` returns the most frequent bitstring; ties are broken
deterministically by the **lowest integer value** of the bitstring (qubit ``i`` = bit ``i``),
so a readout never depends on dictionary order. :func:`sign_readout` is the alternative
per-qubit readout: qubit ``i`` is 1 iff ``<Z_i> < 0`` (ties to 0). For a diagonal cost,
:func:`lowest_cost` returns the sampled bitstring of lowest ``J`` (ties to the lowest index):
the natural readout of CVaR, which is flat once the best state holds the tail mass, so the most
frequent bitstring need not be the best one sampled. :func:`read_out` dispatches by name
(:data:`READOUTS`). :func:`sample_counts` (the engines' multinomial sampler, re-exported) draws
shots from an exact probability vector.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.validation import check_choice
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines.base import sample_counts

__all__ = [
    "READOUTS",
    "majority_vote",
    "lowest_cost",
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


def lowest_cost(counts: Mapping[str, int], cost: DiagonalCost) -> tuple[str, int]:
    """The sampled bitstring of lowest ``J`` and its count; ties go to the lowest index.

    Examples
    --------
    >>> lowest_cost({"00": 9, "10": 1}, DiagonalCost([2.0, 3.0, 1.0, 0.0]))
    ('10', 1)
    """
    if not counts:
        raise ConfigError("no shots to read out", field="counts")
    if any(len(bs) != cost.n_qubits for bs in counts):
        raise ConfigError(f"bitstrings must have {cost.n_qubits} bits", field="counts")
    best = min((bs for bs, c in counts.items() if c > 0),
               key=lambda bs: (float(cost.values[int(bs, 2)]), int(bs, 2)), default=None)
    if best is None:
        raise ConfigError("no shots to read out", field="counts")
    return best, int(counts[best])


READOUTS: tuple[str, ...] = ("majority", "lowest")
"""Readouts of :func:`read_out`: the paper's majority vote and the lowest-``J`` sample."""


def read_out(counts: Mapping[str, int], mode: str = "majority",
             cost: DiagonalCost | None = None) -> tuple[str, int]:
    """:func:`majority_vote` (``"majority"``) or :func:`lowest_cost` (``"lowest"``, needs
    ``cost``) of ``counts``."""
    check_choice(mode, "readout", READOUTS)
    if mode == "majority":
        return majority_vote(counts)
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
