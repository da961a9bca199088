"""Solvers of the weighted partial set cover: the fewest rows whose union weighs ``need``, exactly
as a MILP (HiGHS) or greedily as an upper bound. Every function here and in
:mod:`~hqcnbv.planners.oracle.bounds` takes the problem as ``mat`` (``csr_matrix`` of bool,
shape ``(n_rows, n_elements)``: the sets, one per row), ``weights`` (ints, shape
``(n_elements,)``: each element's weight [cells]) and ``need`` (the weight to cover [cells]).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy import optimize

from hqcnbv.foundation.options import OptionsMixin

__all__ = ["MilpResult", "greedy_cover", "solve_cover_milp"]

_STATUS = {0: "optimal", 1: "limit", 2: "infeasible", 3: "unbounded"}


def greedy_cover(mat: sp.csr_matrix, weights: NDArray[np.int64], need: int) -> list[int] | None:
    """Greedy partial set cover: repeatedly take the row covering the most uncovered weight.

    Parameters
    ----------
    mat, weights, need
        The problem (as the module names it).

    Returns
    -------
    list of int or None
        The chosen rows in order (first best on ties), or ``None`` if ``need`` is out of reach.
    """
    if need <= 0:
        return []
    a = mat.astype(np.float64).tocsr()
    u = weights.astype(np.float64).copy()
    chosen: list[int] = []
    got = 0.0
    while got < need - 1e-9:
        g = a @ u
        j = int(np.argmax(g))
        if g[j] <= 0.0:
            return None
        chosen.append(j)
        got += float(g[j])
        u[a.indices[a.indptr[j]:a.indptr[j + 1]]] = 0.0
    return chosen


@dataclass(frozen=True, kw_only=True)
class MilpResult(OptionsMixin):
    """What HiGHS returned for one partial set cover.

    Attributes
    ----------
    chosen : list of int or None
        Rows of the best cover found (``None``: no cover found or the MILP was skipped).
    dual_bound : float or None
        HiGHS's proven lower bound on the number of rows.
    status : str
        ``optimal``, ``limit`` (time or node limit hit), ``infeasible``, ``unbounded``,
        ``error`` or ``skipped`` (not solved).
    message : str
        HiGHS's message.
    gap : float or None
        HiGHS's relative MIP gap.
    nodes : int or None
        Branch-and-bound nodes HiGHS explored.
    """

    chosen: list[int] | None
    dual_bound: float | None
    status: str
    message: str
    gap: float | None = None
    nodes: int | None = None


def _optional_float(value: Any) -> float | None:
    return None if value is None else float(value)


def solve_cover_milp(mat: sp.csr_matrix, weights: NDArray[np.int64], need: int, *,
                     time_limit: float | None = 60.0, node_limit: int | None = None
                     ) -> MilpResult:
    """Exact partial set cover ``min sum x`` with HiGHS (:func:`scipy.optimize.milp`).

    Parameters
    ----------
    mat, weights, need
        The problem (as the module names it).
    time_limit : float, optional
        HiGHS's own wall-clock limit [s] (``None``: none).
    node_limit : int, optional
        HiGHS's branch-and-bound node limit (``None``: none).

    Returns
    -------
    MilpResult
        The best cover found, HiGHS's dual bound and status.

    Notes
    -----
    The MILP, solved with :func:`scipy.optimize.milp` (HiGHS)::

        min sum_j x_j   s.t.   y_e <= sum_{j covers e} x_j,   sum_e w_e y_e >= need,
                               x, y binary.
    """
    n, k = mat.shape
    if need <= 0:
        return MilpResult(chosen=[], dual_bound=0.0, status="optimal",
                          message="nothing to cover", gap=0.0, nodes=0)
    c = np.r_[np.ones(n), np.zeros(k)]
    link = sp.hstack([-mat.T.astype(np.float64), sp.identity(k, format="csr")], format="csr")
    total = sp.csr_matrix(np.r_[np.zeros(n), weights.astype(np.float64)][None, :])
    cons = [optimize.LinearConstraint(link, -np.inf, 0.0),
            optimize.LinearConstraint(total, float(need), np.inf)]
    opts: dict[str, Any] = {"disp": False, "presolve": True}
    if time_limit is not None:
        opts["time_limit"] = float(time_limit)
    if node_limit is not None:
        opts["node_limit"] = int(node_limit)
    res = optimize.milp(c, constraints=cons, integrality=np.ones(n + k),
                        bounds=optimize.Bounds(0.0, 1.0), options=opts)
    chosen = None
    if res.x is not None:
        chosen = [int(j) for j in np.flatnonzero(res.x[:n] > 0.5)]
    nodes = getattr(res, "mip_node_count", None)
    return MilpResult(chosen=chosen, dual_bound=_optional_float(getattr(res, "mip_dual_bound",
                                                                        None)),
                      status=_STATUS.get(res.status, "error"), message=str(res.message),
                      gap=_optional_float(getattr(res, "mip_gap", None)),
                      nodes=None if nodes is None else int(nodes))
