"""Coordinated sequential assignment (Burgard, Moors, Stachniss and
Schneider, IEEE T-RO 21(3), 2005) on the team cost (:func:`solve_burgard`)."""

from __future__ import annotations

import numpy as np

from hqcnbv.planners.team.cost import TeamCost
from hqcnbv.planners.team.result import TeamSolution

__all__ = ["solve_burgard"]


def solve_burgard(cost: TeamCost) -> TeamSolution:
    """Burgard et al.'s sequential assignment on ``cost``.

    Notes
    -----
    Burgard et al. repeatedly pick, over every unassigned robot and target, the pair of
    highest utility minus travel cost, then discount the utility of the targets near the
    chosen one by the probability that they are seen from it. On the team cost, a robot's
    utility minus cost is ``-u_i(c)`` and the discount of view ``c`` by the views already
    assigned is ``sum_{j assigned} w_ij(c, x_j)`` (the cells the others will see, and the
    clearance conflicts). So each of the ``K`` steps assigns ``argmin_{i unassigned, c used}
    u_i(c) + sum_{j assigned} w_ij(c, x_j)`` (ties: lowest robot, then lowest code).
    Counting: one evaluation per (robot, code) scored: at each step, the used codes of every
    unassigned robot.
    """
    k = cost.n_robots
    marginal = np.array(cost.u, dtype=np.float64)
    marginal[~np.asarray(cost.used)] = np.inf
    x = [-1] * k
    order: list[int] = []
    n_eval = 0
    for _ in range(k):
        free = [i for i in range(k) if x[i] < 0]
        n_eval += sum(cost.used_codes(i).size for i in free)
        sub = marginal[free]
        flat = int(np.argmin(sub))
        r, c = divmod(flat, cost.n_codes)
        i = free[r]
        x[i] = c
        order.append(i)
        for (a, b), w in zip(cost.pairs, cost.w, strict=True):
            if a == i and x[b] < 0:
                marginal[b] += w[c, :]
            elif b == i and x[a] < 0:
                marginal[a] += w[:, c]
    chosen = tuple(x)
    return TeamSolution("burgard", chosen, float(cost.evaluate(chosen)), n_eval,
                        diagnostics={"order": order})
