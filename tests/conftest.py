"""Shared test settings."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from pathlib import Path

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


@pytest.fixture(scope="session")
def quick_sweep(tmp_path_factory: pytest.TempPathFactory, worker_id: str) -> Path:
    """The folder of one real ``hqcnbv reproduce --quick`` sweep (2 processes), run once per
    test session: the first xdist worker to ask runs it under a folder lock, the others wait
    and read it. Tests that change it work on a copy."""
    from hqcnbv.cli.main import main
    from hqcnbv.foundation.locks import folder_lock

    root = tmp_path_factory.getbasetemp()
    if worker_id != "master":
        root = root.parent  # shared by the session's workers
    out = root / "quick_sweep"
    with folder_lock(root / "quick_sweep.lock", wait=True):
        if not (root / "quick_sweep.done").exists():
            assert main(["reproduce", "--quick", "--out", str(out), "--workers", "2",
                         "--no-progress"]) == 0
            (root / "quick_sweep.done").touch()
    return out

