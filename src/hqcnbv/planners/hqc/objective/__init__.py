"""The ``objective`` formulation of the ``hqc`` planner: the paper's eq. 1 as a diagonal cost
on every code of path-planned candidates from the map alone (its step is
:class:`~hqcnbv.planners.hqc.objective.step.ObjectiveStep`)."""

from __future__ import annotations

from hqcnbv.planners.hqc.objective.candidates import (
    KINDS,
    CandidateSet,
    Position,
    candidate_set,
    plan_paths,
)
from hqcnbv.planners.hqc.objective.cost import CostTable, CostWeights, build_cost, code_of
from hqcnbv.planners.hqc.objective.options import SOLVERS, ObjectiveOptions
from hqcnbv.planners.hqc.objective.solve import Solution, solve_exact, solve_random_shots

__all__ = [
    "ObjectiveOptions",
    "SOLVERS",
    "KINDS",
    "Position",
    "CandidateSet",
    "candidate_set",
    "plan_paths",
    "CostWeights",
    "CostTable",
    "build_cost",
    "code_of",
    "Solution",
    "solve_exact",
    "solve_random_shots",
]
