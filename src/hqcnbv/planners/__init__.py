"""Planners: the protocol, the PLANNERS table, map geometry, view gain, paths, the planners."""

from __future__ import annotations

from hqcnbv.planners.base import (
    PLANNERS,
    Observation,
    Planner,
    PlanningContext,
    Proposal,
    make_planner,
    planner_class,
    planner_names,
)

__all__ = [
    "PLANNERS",
    "Observation",
    "Planner",
    "PlanningContext",
    "Proposal",
    "make_planner",
    "planner_class",
    "planner_names",
]
