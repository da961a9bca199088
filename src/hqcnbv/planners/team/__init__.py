"""Team exploration's decision core: the joint cost of ``K`` robots' next views and its
solvers (classical and circuit), on synthetic instances or built from a shared map.

- :mod:`.cost`: :class:`TeamCost`, ``J(x) = sum_i u_i(x_i) + sum_{i<j} w_ij(x_i, x_j)``;
- :mod:`.terms`, :mod:`.build`, :mod:`.synthetic`: where ``u`` and ``w`` come from;
- :mod:`.exact`, :mod:`.cpsat`, :mod:`.anneal`, :mod:`.burgard`, :mod:`.sampling`: classical
  solvers; :mod:`.circuit`: CVaR-VQE and QAOA; all return a :class:`TeamSolution`.
"""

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
