"""Exact minimisation of the team cost by brute force, chunked and
vectorised (:func:`solve_exact`)."""

from __future__ import annotations

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.planners.team.cost import TeamCost, index_assignment
from hqcnbv.planners.team.result import TeamSolution

__all__ = ["MAX_EXACT_QUBITS", "solve_exact"]

MAX_EXACT_QUBITS = 24
"""Largest ``K b`` :func:`solve_exact` enumerates."""


def solve_exact(cost: TeamCost, *, max_qubits: int = MAX_EXACT_QUBITS) -> TeamSolution:
    """``argmin_x J(x)`` over all ``2^(K b)`` assignments.

    Parameters
    ----------
    cost : TeamCost
    max_qubits : int
        ConfigError when ``K b`` exceeds it (use CP-SAT, :mod:`.cpsat`).

    Returns
    -------
    TeamSolution
        ``n_evaluations = 2^(K b)``; ``bound`` = ``cost``, ``gap`` 0, ``optimal``.

    Notes
    -----
    Chunks fix the last robot's code: for each code ``c`` of robot ``K-1`` the other robots'
    table (``2^((K-1) b)`` values, robot ``K-1``'s pair terms folded into their ``u``) is
    built by broadcasting and its argmin taken, so memory stays at ``2^((K-1) b)`` values
    while every one of the ``2^(K b)`` assignments is evaluated. Ties go to the lowest
    basis-state index (:func:`~hqcnbv.planners.team.cost.assignment_index`), as
    :meth:`DiagonalCost.argmin` does.
    """
    if cost.n_qubits > max_qubits:
        raise ConfigError(f"{cost.n_qubits} qubits exceed the brute-force cap of {max_qubits}",
                          field="max_qubits")
    k, b = cost.n_robots, cost.bits
    if k == 1:
        t = cost.table()
        idx, best = int(np.argmin(t)), float(t.min())
    else:
        idx, best = _chunked_argmin(cost)
    a = tuple(int(c) for c in index_assignment(idx, k, b))
    value = float(cost.evaluate(a))
    return TeamSolution("exact", a, value, cost.n_assignments, bound=value, gap=0.0,
                        optimal=True, diagnostics={"table_minimum": best})


def _chunked_argmin(cost: TeamCost) -> tuple[int, float]:
    k, b = cost.n_robots, cost.bits
    last = k - 1
    head = [(p, w) for p, w in zip(cost.pairs, cost.w, strict=True) if p[1] != last]
    tail = {p[0]: w for p, w in zip(cost.pairs, cost.w, strict=True) if p[1] == last}
    best_idx, best = -1, np.inf
    for c in range(cost.n_codes):
        u = cost.u[:last].copy()
        for i, w in tail.items():
            u[i] += w[:, c]
        sub = TeamCost(u, tuple(w for _, w in head), pairs=tuple(p for p, _ in head))
        t = sub.table()
        j = int(np.argmin(t))
        v = float(t[j]) + float(cost.u[last, c])
        if v < best:
            best, best_idx = v, j + (c << (last * b))
    return best_idx, best
