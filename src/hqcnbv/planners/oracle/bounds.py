"""Lower bounds on the fewest rows of a weighted partial set cover (``mat``, ``weights``,
``need`` as in :mod:`~hqcnbv.planners.oracle.solvers`), without solving it; both hold for every
instance, so they bound the optimum even when the MILP stops at its limit before its own dual
bound is useful.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from hqcnbv.planners.oracle._kernels import BinaryCSR
from hqcnbv.planners.oracle.solvers import greedy_cover

__all__ = ["counting_bound", "lagrangian_bound"]


def counting_bound(mat: sp.csr_matrix, weights: NDArray[np.int64], need: int) -> int:
    """Fewest rows whose weights (largest first) add up to ``need``: a valid lower bound.

    Parameters
    ----------
    mat, weights, need
        The problem (as in :mod:`~hqcnbv.planners.oracle.solvers`).

    Returns
    -------
    int
        The bound [rows].
    """
    if need <= 0:
        return 0
    sizes = np.sort(np.asarray(mat.astype(np.float64) @ weights.astype(np.float64)).ravel())
    cum = np.cumsum(sizes[::-1])
    return int(np.searchsorted(cum, need - 1e-9)) + 1


def lagrangian_bound(mat: sp.csr_matrix, weights: NDArray[np.int64], need: int, *,
                     iterations: int = 300, upper: int | None = None) -> float:
    """A valid lower bound on the fewest rows covering ``need`` weight (subgradient method).

    Relaxing ``y_e <= sum_j x_j`` with multipliers ``u >= 0`` gives
    ``L(u) = sum_j min(0, 1 - sum_{e in j} u_e) + min {u.y : w.y >= need, 0 <= y <= 1}``, a
    lower bound for every ``u`` (the second term is a fractional knapsack, solved exactly by
    sorting). The Polyak steps aim at the greedy cover's size.

    Parameters
    ----------
    mat, weights, need
        The problem (as in :mod:`~hqcnbv.planners.oracle.solvers`).
    iterations : int
        Polyak subgradient steps at most.
    upper : int, optional
        The size the Polyak steps aim at [rows] (default: :func:`greedy_cover`'s, computed
        here, or the row count if ``need`` is out of its reach).

    Returns
    -------
    float
        The best ``L(u)`` found [rows] (fractional; round up for an integer bound).
    """
    if need <= 0:
        return 0.0
    a = BinaryCSR(mat)  # its products equal SciPy's bit for bit, compiled
    w = weights.astype(np.float64)
    n, k = a.shape
    sizes = a.row_sums(w)
    u = np.full(k, 1.0 / max(float(sizes.max()), 1.0))
    best = 0.0
    if upper is None:
        g = greedy_cover(mat, weights, need)
        upper = n if g is None else len(g)
    target_ub = float(upper)
    step_scale = 2.0
    since = 0
    for _ in range(iterations):
        # red = 1 - a @ u; taken[e]: rows with red < 0 holding e (SciPy's figures bit for bit)
        red, taken = a.reduced_costs(u)
        x = red < 0.0
        ratio = np.argsort(u / w, kind="stable")
        cum = np.cumsum(w[ratio])
        m = int(np.searchsorted(cum, need - 1e-9))
        y = np.zeros(k)
        y[ratio[:m]] = 1.0
        if m < k:
            y[ratio[m]] = (need - (cum[m - 1] if m > 0 else 0.0)) / w[ratio[m]]
        val = float(red[x].sum() + u @ y)
        if val > best + 1e-9:
            best, since = val, 0
        else:
            since += 1
            if since >= 20:
                step_scale, since = step_scale / 2.0, 0
        sub = y - taken
        nrm = float(sub @ sub)
        if nrm <= 1e-18 or step_scale < 1e-6:
            break
        u = np.maximum(0.0, u + step_scale * (target_ub - val) / nrm * sub)
    return best
