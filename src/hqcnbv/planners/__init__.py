"""Planners: the protocol, the PLANNERS table, map geometry, view gain, paths, the planners."""

from __future__ import annotations

from hqcnbv.planners.base import (
    PLANNERS,
    Observation,
    OptionsMixin,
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
    "OptionsMixin",
    "Planner",
    "PlanningContext",
    "Proposal",
    "make_planner",
    "planner_class",
    "planner_names",
]
