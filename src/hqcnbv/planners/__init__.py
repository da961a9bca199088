"""Planners: the protocol, the registry by name, the conformance checker and the planners."""

from __future__ import annotations

from hqcnbv.planners.base import (
    Observation,
    OptionsMixin,
    Planner,
    PlanningContext,
    Proposal,
    make_planner,
    planner_class,
    planner_names,
    register_planner,
)

__all__ = [
    "Observation",
    "OptionsMixin",
    "Planner",
    "PlanningContext",
    "Proposal",
    "make_planner",
    "planner_class",
    "planner_names",
    "register_planner",
]
