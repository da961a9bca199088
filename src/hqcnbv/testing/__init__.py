"""Public test helpers: the planner conformance checker (like Gymnasium's ``check_env``)."""

from __future__ import annotations

from hqcnbv.testing.conformance import PlannerCheckError, check_planner

__all__ = ["PlannerCheckError", "check_planner"]
