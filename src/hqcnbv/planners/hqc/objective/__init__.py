"""The ``objective`` formulation of the ``hqc`` planner: the paper's eq. 1 as a diagonal cost.

``J(x) = -E(x) + lambda_m M(x) + lambda_s S(x)`` on every code ``x`` of the 10 qubits (6
position bits, 4 heading bits), over candidates built from the map alone and reached by
shortest paths through known free space; the circuit (or a control) picks the code.

==================  ==========================================================================
module              what it holds
==================  ==========================================================================
``options``         :class:`ObjectiveOptions` (candidates, weights, solver, CVaR, warm start)
``candidates``      candidate positions (current, frontier approaches, ring, lattice), paths
``visibility``      their visible unknown cells (exact cache across steps), gains, shadows
``cost``            ``J`` per code, its normalisations and penalties (:class:`CostTable`)
``solve``           the controls (``exact``, ``random-shots``) and the shots' readout
``vqe``             the circuit solver: ``H_J`` on the planner's engine, ansatz or QAOA
``step``            one planning step (:class:`ObjectiveStep`) with its diagnostics
==================  ==========================================================================
"""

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
from hqcnbv.planners.hqc.objective.step import TIMING_KEYS, ObjectiveStep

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
    "ObjectiveStep",
    "TIMING_KEYS",
]
