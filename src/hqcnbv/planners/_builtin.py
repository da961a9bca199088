"""Imports every shipped planner module so that each registers itself."""

from __future__ import annotations

import importlib
import importlib.util

__all__: list[str] = []

for _mod in ("random", "frontier", "rhnbv", "greedy", "hqc"):
    if importlib.util.find_spec(f"hqcnbv.planners.{_mod}") is not None:
        importlib.import_module(f"hqcnbv.planners.{_mod}")
