"""Shared test settings."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator

import matplotlib
import pytest
from hypothesis import HealthCheck, settings

matplotlib.use("Agg")

settings.register_profile(
    "ci", max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", max_examples=20, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def temp_planner() -> Iterator[Callable[[type], None]]:
    """Register planner classes (under their ``name``) for one test only."""
    from hqcnbv.planners import PLANNERS

    added: list[str] = []

    def add(cls: type) -> None:
        PLANNERS.register(cls.name, cls)  # type: ignore[attr-defined]
        added.append(cls.name)  # type: ignore[attr-defined]

    yield add
    for name in added:
        PLANNERS.unregister(name)
