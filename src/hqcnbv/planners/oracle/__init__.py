"""The ``oracle`` bound: the fewest views that reach a coverage level, from the ground truth.
**This package reads the ground truth** (``scene.occupancy``); it is not an online planner and
is not registered as one, but a reference against which planners are judged.
"""

from __future__ import annotations

from hqcnbv.planners.oracle.bounds import counting_bound, lagrangian_bound
from hqcnbv.planners.oracle.candidates import CandidateViews, candidate_views
from hqcnbv.planners.oracle.options import OracleOptions
from hqcnbv.planners.oracle.orchestrator import oracle_bound
from hqcnbv.planners.oracle.records import GROUND_TRUTH_NOTE, LevelBound, OracleBound
from hqcnbv.planners.oracle.reduction import ReducedCover, dominated_rows, reduce_cover
from hqcnbv.planners.oracle.solvers import MilpResult, greedy_cover, solve_cover_milp

__all__ = [
    "OracleBound",
    "LevelBound",
    "CandidateViews",
    "OracleOptions",
    "ReducedCover",
    "MilpResult",
    "oracle_bound",
    "candidate_views",
    "reduce_cover",
    "dominated_rows",
    "greedy_cover",
    "solve_cover_milp",
    "lagrangian_bound",
    "counting_bound",
    "GROUND_TRUTH_NOTE",
]
