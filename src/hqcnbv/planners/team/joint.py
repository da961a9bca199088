"""The classical team planners on the team cost: ``coordinated``
(Burgard et al. 2005), ``joint-exact`` (brute force, CP-SAT above its cap) and
``joint-anneal``, each a :class:`~hqcnbv.planners.team.planner.JointPlanner` whose round
(candidates, cost, reference, proposals, diagnostics) is the shared one; only the solver
differs."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hqcnbv.foundation.validation import check_int, check_positive
from hqcnbv.planners.team.anneal import AnnealOptions, solve_anneal
from hqcnbv.planners.team.burgard import solve_burgard
from hqcnbv.planners.team.cost import TeamCost
from hqcnbv.planners.team.cpsat import CpSatOptions, solve_cpsat
from hqcnbv.planners.team.exact import MAX_EXACT_QUBITS, solve_exact
from hqcnbv.planners.team.planner import JointOptions, JointPlanner
from hqcnbv.planners.team.result import TeamSolution

__all__ = ["CoordinatedPlanner", "JointExactPlanner", "JointExactOptions",
           "JointAnnealPlanner", "JointAnnealOptions"]


class CoordinatedPlanner(JointPlanner):
    """``coordinated``: Burgard et al.'s sequential assignment with the utility discount of
    the cells the others will see (:func:`~hqcnbv.planners.team.burgard.solve_burgard`)."""

    name: ClassVar[str] = "coordinated"
    Options: ClassVar[type[JointOptions]] = JointOptions

    def solve(self, cost: TeamCost, rng: np.random.Generator) -> TeamSolution:
        return solve_burgard(cost)


@dataclass(frozen=True)
class JointExactOptions(JointOptions):
    """Options of ``joint-exact``.

    Parameters
    ----------
    max_exact_qubits : int
        Brute force while ``K b`` is at most this; CP-SAT above.
    max_deterministic_time : float
        CP-SAT's deterministic work limit [CP-SAT deterministic units, not seconds].
    max_conflicts : int, optional
        CP-SAT's conflict limit.
    """

    max_exact_qubits: int = MAX_EXACT_QUBITS
    max_deterministic_time: float = 5.0
    max_conflicts: int | None = 200000

    def __post_init__(self) -> None:
        super().__post_init__()
        check_int(self.max_exact_qubits, "max_exact_qubits", minimum=1,
                  maximum=MAX_EXACT_QUBITS)
        check_positive(self.max_deterministic_time, "max_deterministic_time")
        check_int(self.max_conflicts, "max_conflicts", minimum=1, allow_none=True)


class JointExactPlanner(JointPlanner):
    """``joint-exact``: the round's optimum by brute force while ``K b <= max_exact_qubits``,
    else CP-SAT with count limits (its bound and gap are recorded; ``optimal`` only when
    CP-SAT proves it)."""

    name: ClassVar[str] = "joint-exact"
    Options: ClassVar[type[JointOptions]] = JointExactOptions

    def solve(self, cost: TeamCost, rng: np.random.Generator) -> TeamSolution:
        o = self.options
        assert isinstance(o, JointExactOptions)
        if cost.n_qubits <= o.max_exact_qubits:
            return solve_exact(cost, max_qubits=o.max_exact_qubits)
        return solve_cpsat(cost, options=CpSatOptions(
            max_deterministic_time=o.max_deterministic_time, max_conflicts=o.max_conflicts))


@dataclass(frozen=True)
class JointAnnealOptions(JointOptions):
    """Options of ``joint-anneal`` (:class:`~hqcnbv.planners.team.anneal.AnnealOptions`)."""

    steps: int = 20000
    restarts: int = 1
    t_start: float = 0.3
    t_end: float = 0.003

    def __post_init__(self) -> None:
        super().__post_init__()
        AnnealOptions(self.steps, self.restarts, self.t_start, self.t_end)


class JointAnnealPlanner(JointPlanner):
    """``joint-anneal``: simulated annealing over assignments, one robot's view changed at a
    time (:func:`~hqcnbv.planners.team.anneal.solve_anneal`, the package's own: see its
    notes for why no library's)."""

    name: ClassVar[str] = "joint-anneal"
    Options: ClassVar[type[JointOptions]] = JointAnnealOptions

    def solve(self, cost: TeamCost, rng: np.random.Generator) -> TeamSolution:
        o = self.options
        assert isinstance(o, JointAnnealOptions)
        return solve_anneal(cost, rng, options=AnnealOptions(o.steps, o.restarts, o.t_start,
                                                             o.t_end))
