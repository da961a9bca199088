"""Team exploration's decision core: the joint cost of ``K`` robots' next
views (:mod:`.cost`; ``u`` and ``w`` from :mod:`.terms`, :mod:`.build` or :mod:`.synthetic`)
and its solvers, classical (:mod:`.exact`, :mod:`.cpsat`, :mod:`.anneal`, :mod:`.burgard`,
:mod:`.sampling`) and circuit (:mod:`.circuit`), each returning a :class:`TeamSolution`."""

from __future__ import annotations

from hqcnbv.planners.team.anneal import AnnealOptions, solve_anneal
from hqcnbv.planners.team.build import TeamProblem, build_team_cost
from hqcnbv.planners.team.burgard import solve_burgard
from hqcnbv.planners.team.circuit import CircuitOptions, solve_circuit
from hqcnbv.planners.team.cost import TeamCost, assignment_index, index_assignment
from hqcnbv.planners.team.cpsat import CpSatOptions, solve_cpsat
from hqcnbv.planners.team.exact import solve_exact
from hqcnbv.planners.team.result import TeamSolution, relative_gap
from hqcnbv.planners.team.sampling import solve_random
from hqcnbv.planners.team.synthetic import SyntheticSpec, overlap_fraction, synthetic_instance

__all__ = ["TeamCost", "assignment_index", "index_assignment", "TeamProblem",
           "build_team_cost", "SyntheticSpec", "synthetic_instance", "overlap_fraction",
           "TeamSolution", "relative_gap", "solve_exact", "solve_cpsat", "CpSatOptions",
           "solve_anneal", "AnnealOptions", "solve_burgard", "solve_random", "solve_circuit",
           "CircuitOptions"]
