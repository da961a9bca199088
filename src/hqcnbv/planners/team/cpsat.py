r"""The team cost as a CP-SAT model (OR-Tools), for instances too large
to enumerate (:func:`solve_cpsat`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int, check_positive
from hqcnbv.planners.team.cost import TeamCost
from hqcnbv.planners.team.result import TeamSolution, relative_gap

__all__ = ["CpSatOptions", "solve_cpsat"]


@dataclass(frozen=True)
class CpSatOptions(OptionsMixin):
    """Budget and model of :func:`solve_cpsat`.

    Parameters
    ----------
    max_deterministic_time : float
        CP-SAT's deterministic work limit [deterministic units, not seconds].
    max_conflicts : int, optional
        Conflict limit of the search (``None``: none).
    scale : float
        Integer scale of the costs [1 / cost units].
    seed : int
        CP-SAT's random seed.
    hint : bool
        Start from the sequential (Burgard) assignment.
    """

    max_deterministic_time: float = 20.0
    max_conflicts: int | None = None
    scale: float = 10000.0
    seed: int = 0
    hint: bool = True

    def __post_init__(self) -> None:
        check_positive(self.max_deterministic_time, "max_deterministic_time")
        check_int(self.max_conflicts, "max_conflicts", minimum=1, allow_none=True)
        check_positive(self.scale, "scale")
        check_int(self.seed, "seed", minimum=0)


def solve_cpsat(cost: TeamCost, *, options: CpSatOptions | None = None) -> TeamSolution:
    """Minimise ``J`` with CP-SAT; ``n_evaluations`` is 1 (the final
    assignment's exact ``J``), the search's effort is in ``diagnostics``.

    Notes
    -----
    One Boolean ``z_ic`` per robot ``i`` and used code ``c`` with ``sum_c z_ic = 1``; one
    Boolean ``y_iajb >= z_ia + z_jb - 1`` per pair and code pair with ``w_ij(a, b) > 0``
    (every ``w`` is non-negative, so minimisation holds ``y`` at the product). The objective
    is ``sum round(s u) z + sum round(s w) y`` with ``s = scale``; the returned cost is ``J``
    of the solution evaluated exactly, and the bound is CP-SAT's objective bound over ``s``
    minus the largest rounding error, ``(K + sum_pairs 1) / (2 s)``, so it is a lower bound
    on the true ``min J``. Budgets are deterministic counts: one worker,
    ``max_deterministic_time`` (CP-SAT's deterministic work units, not seconds) and an
    optional conflict limit; the random seed is fixed, so a run is reproducible.
    """
    from ortools.sat.python import cp_model

    o = options or CpSatOptions()
    if any(float(w.min()) < 0 for w in cost.w):
        raise ConfigError("CP-SAT's product linearisation needs w >= 0", field="w")
    model = cp_model.CpModel()
    k = cost.n_robots
    z: list[dict[int, Any]] = []
    terms: list[tuple[Any, int]] = []
    for i in range(k):
        codes = cost.used_codes(i)
        zi = {int(c): model.new_bool_var(f"z{i}_{c}") for c in codes}
        model.add_exactly_one(zi.values())
        z.append(zi)
        terms += [(v, int(round(o.scale * cost.u[i, c]))) for c, v in zi.items()]
    n_products = 0
    for (i, j), w in zip(cost.pairs, cost.w, strict=True):
        for a, za in z[i].items():
            row = w[a]
            for b, zb in z[j].items():
                coef = int(round(o.scale * row[b]))
                if coef <= 0:
                    continue
                y = model.new_bool_var("")
                model.add_bool_or([~za, ~zb, y])
                terms.append((y, coef))
                n_products += 1
    model.minimize(sum(c * v for v, c in terms))
    if o.hint:
        from hqcnbv.planners.team.burgard import solve_burgard

        start = solve_burgard(cost).assignment
        for i, c in enumerate(start):
            for cc, v in z[i].items():
                model.add_hint(v, cc == c)
    solver = cp_model.CpSolver()
    p = solver.parameters
    p.num_workers = 1
    p.random_seed = o.seed
    p.max_deterministic_time = o.max_deterministic_time
    if o.max_conflicts is not None:
        p.max_number_of_conflicts = o.max_conflicts
    status = solver.solve(model)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        raise ConfigError(f"CP-SAT found no assignment ({solver.status_name(status)})",
                          field="max_deterministic_time")
    x = tuple(next(c for c, v in z[i].items() if solver.value(v)) for i in range(k))
    value = float(cost.evaluate(x))
    slack = (k + len(cost.pairs)) / (2.0 * o.scale)
    bound = min(float(solver.best_objective_bound) / o.scale - slack, value)
    optimal = status == cp_model.OPTIMAL
    return TeamSolution("cpsat", x, value, 1, bound=bound,
                        gap=max(0.0, relative_gap(value, bound)), optimal=optimal,
                        diagnostics={"status": solver.status_name(status),
                                     "conflicts": int(solver.num_conflicts),
                                     "branches": int(solver.num_branches),
                                     "deterministic_time": float(solver.deterministic_time),
                                     "n_products": n_products, **o.to_dict()})
