"""Deprecated alias of :mod:`hqcnbv.testing` (removed in 0.3): the conformance checker drives
the loop, which sits above the planners."""

from __future__ import annotations

import warnings
from typing import Any

__all__ = ["check_planner", "PlannerCheckError"]  # noqa: F822 - resolved by __getattr__


def __getattr__(name: str) -> Any:
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import hqcnbv.testing  # layer-exception: deprecated alias of hqcnbv.testing, removed in 0.3

    warnings.warn(f"hqcnbv.planners.checker.{name} is deprecated; use hqcnbv.testing.{name}",
                  DeprecationWarning, stacklevel=2)
    return getattr(hqcnbv.testing, name)
