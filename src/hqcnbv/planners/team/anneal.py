r"""Simulated annealing over assignments, one robot's view changed at a
time (:func:`solve_anneal`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int, check_positive
from hqcnbv.planners.team.cost import TeamCost
from hqcnbv.planners.team.result import TeamSolution
from hqcnbv.planners.team.sampling import draw_assignments

__all__ = ["AnnealOptions", "solve_anneal"]


@dataclass(frozen=True)
class AnnealOptions(OptionsMixin):
    """Budget and schedule of :func:`solve_anneal`.

    Parameters
    ----------
    steps : int
        Proposed moves per restart.
    restarts : int
        Independent runs; the best is kept.
    t_start, t_end : float
        First and last temperature, in units of the spread of the used ``u``.
    """

    steps: int = 20000
    restarts: int = 1
    t_start: float = 0.3
    t_end: float = 0.003

    def __post_init__(self) -> None:
        check_int(self.steps, "steps", minimum=1)
        check_int(self.restarts, "restarts", minimum=1)
        check_positive(self.t_start, "t_start")
        check_positive(self.t_end, "t_end")


def solve_anneal(cost: TeamCost, rng: np.random.Generator, *,
                 options: AnnealOptions | None = None) -> TeamSolution:
    """The best assignment annealing finds.

    Notes
    -----
    A move picks a robot ``i`` uniformly and a new code uniformly among its other used codes;
    its change of ``J`` is local, ``Delta = u_i(a') - u_i(a) + sum_{j != i} (w_ij(a', x_j) -
    w_ij(a, x_j))``, and it is accepted with probability ``min(1, exp(-Delta / T))``. ``T``
    falls geometrically from ``t_start`` to ``t_end`` times the spread of the used ``u``
    over ``steps`` moves. Each restart begins at an assignment drawn uniformly over the used
    codes. Counting: one evaluation per restart's start and one per proposed move, so
    ``n_evaluations = restarts (steps + 1)``.

    Hand-written: scipy's annealers are for continuous variables, and the packaged discrete
    ones either flip bits of a binary (QUBO/Ising) model, where a one-hot encoding of the
    views needs penalty terms (bit-flip annealing on such a QUBO did worse than random
    sampling on these instances), or draw from Python's global ``random`` with wall-clock
    schedules (``simanneal``), against the package's rule of explicit generators and count
    budgets.
    """
    o = options or AnnealOptions()
    k = cost.n_robots
    # w_ij as seen from robot i: table[i][j][a_i, a_j]
    table: list[list[np.ndarray | None]] = [[None] * k for _ in range(k)]
    for (i, j), w in zip(cost.pairs, cost.w, strict=True):
        table[i][j] = w
        table[j][i] = w.T
    used = [cost.used_codes(i) for i in range(k)]
    assert cost.used is not None
    span = float(np.ptp(cost.u[cost.used])) or 1.0
    best_x: tuple[int, ...] = ()
    best = math.inf
    accepted = 0
    for _ in range(o.restarts):
        x = [int(c) for c in draw_assignments(cost, 1, rng)[0]]
        energy = float(cost.evaluate(x))
        cur_best = energy
        cur_x = tuple(x)
        robots = rng.integers(0, k, size=o.steps)
        picks = rng.random(o.steps)
        coins = rng.random(o.steps)
        temps = span * o.t_start * (o.t_end / o.t_start) ** (np.arange(o.steps) / max(
            o.steps - 1, 1))
        for s in range(o.steps):
            i = int(robots[s])
            codes = used[i]
            if codes.size < 2:
                continue
            a = x[i]
            # uniform among the other used codes
            r = int(picks[s] * (codes.size - 1))
            new = int(codes[r])
            if new == a:
                new = int(codes[codes.size - 1])
            d = float(cost.u[i, new] - cost.u[i, a])
            row = table[i]
            for q in range(k):
                t = row[q]
                if t is not None:
                    d += float(t[new, x[q]] - t[a, x[q]])
            if d <= 0.0 or coins[s] < math.exp(-d / float(temps[s])):
                x[i] = new
                energy += d
                accepted += 1
                if energy < cur_best - 1e-12:
                    cur_best, cur_x = energy, tuple(x)
        if cur_best < best:
            best, best_x = cur_best, cur_x
    value = float(cost.evaluate(best_x))
    return TeamSolution("anneal", best_x, value, o.restarts * (o.steps + 1),
                        diagnostics={"accepted": accepted, **o.to_dict()})
