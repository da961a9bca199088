"""Random sampling control: ``n`` assignments drawn uniformly over every robot's used codes,
the lowest ``J`` kept (what sampling alone finds without a solver or a circuit)."""

from __future__ import annotations

import numpy as np

from hqcnbv.foundation.validation import check_int
from hqcnbv.planners.team.cost import TeamCost, assignment_index
from hqcnbv.planners.team.result import TeamSolution

__all__ = ["solve_random", "draw_assignments"]


def draw_assignments(cost: TeamCost, n: int, rng: np.random.Generator) -> np.ndarray:
    """``(n, K)`` assignments, each robot's code uniform over its used codes (one
    ``rng.integers`` draw)."""
    k = cost.n_robots
    sizes = np.array([cost.used_codes(i).size for i in range(k)])
    pick = rng.integers(0, sizes, size=(int(n), k))
    return np.stack([cost.used_codes(i)[pick[:, i]] for i in range(k)], axis=1)


def solve_random(cost: TeamCost, samples: int, rng: np.random.Generator, *,
                 chunk: int = 1 << 16) -> TeamSolution:
    """The lowest ``J`` among ``samples`` uniform draws (ties: the first drawn).

    ``n_evaluations = samples``. Draws are made ``chunk`` at a time (bounded memory); the
    result depends on ``rng`` and ``chunk``."""
    check_int(samples, "samples", minimum=1)
    best_a: np.ndarray | None = None
    best = np.inf
    left = int(samples)
    while left:
        m = min(left, chunk)
        a = draw_assignments(cost, m, rng)
        j = np.asarray(cost.evaluate(a))
        i = int(np.argmin(j))
        if j[i] < best:
            best, best_a = float(j[i]), a[i]
        left -= m
    assert best_a is not None
    x = tuple(int(c) for c in best_a)
    return TeamSolution("random", x, best, int(samples),
                        diagnostics={"index": int(assignment_index(x, cost.bits))})
