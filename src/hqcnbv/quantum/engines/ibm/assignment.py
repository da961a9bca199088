"""Readout: the per-qubit assignment matrices (calibrated or measured), the confusion they cause
(:func:`apply_assignment`) and its inverse (:func:`mitigate`, :func:`nearest_probability`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError

__all__ = ["calibrated_matrices", "measured_matrices", "apply_assignment", "mitigate",
           "nearest_probability", "histogram", "round_counts", "total_variation"]


def calibrated_matrices(target: Any, qubits: Sequence[int]) -> NDArray[np.float64]:
    """``(n, 2, 2)`` assignment matrices ``A_i[m, t]`` of physical ``qubits[i]`` from the
    target's calibrated readout errors (``qiskit_aer``'s own reading of them)."""
    from qiskit_aer.noise.device.models import basic_device_readout_errors

    errors = {tuple(q): np.asarray(e.probabilities, dtype=np.float64).T
              for q, e in basic_device_readout_errors(target=target)}
    out = np.empty((len(qubits), 2, 2))
    for i, q in enumerate(qubits):
        out[i] = errors.get((int(q),), np.eye(2))
    return out


def measured_matrices(zeros: NDArray[np.float64], ones: NDArray[np.float64]
                      ) -> NDArray[np.float64]:
    """Assignment matrices from the measured distributions of all-0 and all-1 (``(2^n,)``
    each): ``A_i[1, 0]`` is the frequency of bit ``i`` set after preparing 0, ``A_i[0, 1]``
    the frequency of bit ``i`` clear after preparing 1."""
    z = np.asarray(zeros, dtype=np.float64)
    o = np.asarray(ones, dtype=np.float64)
    n = z.shape[0].bit_length() - 1
    ks = np.arange(z.shape[0])
    out = np.empty((n, 2, 2))
    for i in range(n):
        bit = (ks >> i) & 1
        p10 = float(z[bit == 1].sum())
        p01 = float(o[bit == 0].sum())
        out[i] = [[1.0 - p10, p01], [p10, 1.0 - p01]]
    return out


def apply_assignment(p: NDArray[np.float64], mats: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(A_{n-1} x ... x A_0) p`` for distributions ``(..., 2^n)``.

    Notes
    -----
    Readout errors are modelled per measured qubit (no cross-talk), as Aer's device noise model
    does: qubit ``i`` prepared in ``t`` reads ``m`` with probability ``A_i[m, t]``. A distribution
    over ``n`` bits (index ``k``: qubit ``i`` in bit ``i``) is confused by the tensor product
    ``A_{n-1} x ... x A_0`` (one ``2 x 2`` product per qubit axis). The matrices come from the
    backend's calibration (:func:`calibrated_matrices`: the readout errors of its target, exactly
    what Aer's noise model applies) or are measured (:func:`measured_matrices`: shots of all-0 and
    all-1 on the measured qubits).
    """
    p = np.asarray(p, dtype=np.float64)
    n = mats.shape[0]
    if p.shape[-1] != 1 << n:
        raise ConfigError(f"need distributions over {1 << n} outcomes, got shape {p.shape}",
                          field="probabilities")
    lead = p.shape[:-1]
    x = p.reshape(*lead, *([2] * n))
    nb = len(lead)
    for i in range(n):
        axis = nb + n - 1 - i  # C order: the last axis is qubit 0
        x = np.moveaxis(np.tensordot(mats[i], x, axes=([1], [axis])), 0, axis)
    return x.reshape(p.shape)


def mitigate(p: NDArray[np.float64], mats: NDArray[np.float64]) -> NDArray[np.float64]:
    """The quasi-probabilities ``(A_{n-1}^{-1} x ... x A_0^{-1}) p`` (local readout-error
    mitigation); ConfigError if an assignment matrix is singular.

    Notes
    -----
    Local readout-error mitigation applies the inverse tensor product to a measured distribution.
    The result is a *quasi-probability* vector (it sums to 1 but may have negative entries): the
    energies use it as it is (linear, unbiased), while samples and diagonal objectives use its
    closest probability vector in the 2-norm (:func:`nearest_probability`; Smolin, Gambetta and
    Smith, PRL 108, 070502 (2012)).
    """
    dets = mats[:, 0, 0] * mats[:, 1, 1] - mats[:, 0, 1] * mats[:, 1, 0]
    if np.any(np.abs(dets) < 1e-9):
        bad = int(np.argmin(np.abs(dets)))
        raise ConfigError(f"the assignment matrix of measured qubit {bad} is singular (readout "
                          "error 0.5): readout errors cannot be mitigated", field="mitigation")
    return apply_assignment(p, np.asarray(np.linalg.inv(mats), dtype=np.float64))


def nearest_probability(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """The probability vectors closest in the 2-norm to quasi-probabilities ``(..., K)``
    (the Euclidean projection onto the simplex, which is Smolin et al.'s algorithm)."""
    q = np.asarray(q, dtype=np.float64)
    flat = q.reshape(-1, q.shape[-1])
    u = -np.sort(-flat, axis=1)
    css = np.cumsum(u, axis=1) - 1.0
    j = np.arange(1, flat.shape[1] + 1)
    rho = np.count_nonzero(u - css / j > 0, axis=1)
    tau = css[np.arange(flat.shape[0]), rho - 1] / rho
    return np.clip(flat - tau[:, None], 0.0, None).reshape(q.shape)


def histogram(counts: dict[str, int], n_qubits: int) -> NDArray[np.float64]:
    """Qiskit counts (bitstring, qubit 0 rightmost) as frequencies ``(2^n,)``."""
    out = np.zeros(1 << n_qubits)
    for bits, c in counts.items():
        out[int(bits.replace(" ", ""), 2)] += c
    total = out.sum()
    if total <= 0:
        raise ConfigError("no shots", field="counts")
    return out / total


def round_counts(p: NDArray[np.float64], shots: int) -> dict[str, int]:
    """A probability vector as ``shots`` integer counts (largest remainder; ties to the lower
    index), as Qiskit bitstring counts in increasing index order."""
    p = np.clip(np.asarray(p, dtype=np.float64), 0.0, None)
    p = p / p.sum()
    n = p.shape[0].bit_length() - 1
    raw = p * shots
    base = np.floor(raw).astype(np.int64)
    left = int(shots - base.sum())
    if left > 0:
        order = np.lexsort((np.arange(p.shape[0]), -(raw - base)))
        base[order[:left]] += 1
    return {format(int(k), f"0{n}b"): int(base[k]) for k in np.flatnonzero(base)}


def total_variation(p: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """``0.5 sum_k |p_k - q_k|`` along the last axis."""
    return np.asarray(0.5 * np.abs(np.asarray(p) - np.asarray(q)).sum(axis=-1))
