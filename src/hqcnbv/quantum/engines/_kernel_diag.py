"""Compiled (numba) kernels of the ``statevector`` engine for a diagonal cost: the circuit run of
:func:`hqcnbv.quantum.engines._kernel._run` (same program arrays, same two memory layouts),
with entry points that differ in what they take from the final state. The expectation ``<J>``
needs no kernel of its own: it is the fused circuit-and-energy run of
:func:`hqcnbv.quantum.engines._kernel.energies` with one all-Z group weighted by ``J``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hqcnbv.quantum.engines._kernel import _jit, _run

__all__ = ["probabilities", "cvar"]


@_jit()
def _final_state(theta: NDArray[np.float64], kinds: NDArray[np.int8],
                 index: NDArray[np.int64], steps: NDArray[np.int64], perms: NDArray[np.int64],
                 low: int, to_b: NDArray[np.int64], to_a: NDArray[np.int64],
                 mats: NDArray[np.complex128], buf: NDArray[np.float64]
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], int]:
    """The whole circuit for one parameter set: ``(re, im, layout)`` of the final state."""
    cur, layout = _run(theta, kinds, index, steps, steps.shape[0], perms, low, to_b, to_a,
                       mats, buf)
    return buf[cur, 0], buf[cur, 1], layout


@_jit()
def probabilities(thetas: NDArray[np.float64], kinds: NDArray[np.int8],
                  index: NDArray[np.int64], steps: NDArray[np.int64], perms: NDArray[np.int64],
                  low: int, to_b: NDArray[np.int64], to_a: NDArray[np.int64],
                  out: NDArray[np.float64]) -> None:
    """Outcome probabilities of a batch ``thetas (B, P)`` into ``out (B, 2^n)`` (natural
    order: index ``k`` has qubit ``i`` in bit ``i``)."""
    size = to_b.shape[0]
    n = index.shape[2]
    mats = np.empty((kinds.shape[0], n, 2, 2), dtype=np.complex128)
    buf = np.empty((2, 2, size))
    for b in range(thetas.shape[0]):
        re, im, layout = _final_state(thetas[b], kinds, index, steps, perms, low, to_b, to_a,
                                      mats, buf)
        row = out[b]
        if layout == 0:
            for k in range(size):
                row[k] = re[k] * re[k] + im[k] * im[k]
        else:  # natural index k sits at memory position to_a[k] of layout B
            for k in range(size):
                j = to_a[k]
                row[k] = re[j] * re[j] + im[j] * im[j]


@_jit()
def cvar(thetas: NDArray[np.float64], kinds: NDArray[np.int8], index: NDArray[np.int64],
         steps: NDArray[np.int64], perms: NDArray[np.int64], low: int,
         to_b: NDArray[np.int64], to_a: NDArray[np.int64], positions: NDArray[np.int64],
         sorted_values: NDArray[np.float64], alpha: float, out: NDArray[np.float64]) -> None:
    """CVaR_alpha of a batch ``thetas (B, P)`` into ``out (B,)``.

    ``positions[layout, j]`` is the memory position, in that layout, of the basis state of
    ``j``-th lowest cost; ``sorted_values[j]`` its cost.

    Notes
    -----
    Walks the basis states in increasing cost and stops once the tail mass ``alpha`` is reached
    (the boundary state counts with its fractional weight; see :mod:`hqcnbv.quantum.objectives`).
    """
    size = to_b.shape[0]
    n = index.shape[2]
    mats = np.empty((kinds.shape[0], n, 2, 2), dtype=np.complex128)
    buf = np.empty((2, 2, size))
    for b in range(thetas.shape[0]):
        re, im, layout = _final_state(thetas[b], kinds, index, steps, perms, low, to_b, to_a,
                                      mats, buf)
        pos = positions[layout]
        left = alpha
        acc = 0.0
        for j in range(size):
            m = pos[j]
            p = re[m] * re[m] + im[m] * im[m]
            if p >= left:
                acc += left * sorted_values[j]
                left = 0.0
                break
            acc += p * sorted_values[j]
            left -= p
        # rounding can leave a sliver of alpha once every state is taken (alpha ~ 1): the
        # mean is then over the mass actually present
        out[b] = acc / (alpha - left)
