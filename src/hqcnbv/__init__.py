"""hqcnbv: hybrid quantum-classical next-best-view planning (HQC-NBV, Yu and Chen, ICCV 2025).
The public face: ``explore``, ``load_scene``, ``make_planner``, ``PLANNERS``, ``Episode`` and
``ExplorationEnv``, each resolved from its home module on first use, so that importing one
subpackage does not import the rest; the layers, bottom up, are in ``docs/architecture.md``.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from hqcnbv.foundation.version import __version__

if TYPE_CHECKING:
    from hqcnbv.loop import Episode, ExplorationEnv, explore, explore_team
    from hqcnbv.planners import PLANNERS, make_planner
    from hqcnbv.world.scene import load_scene

#: Public name -> the module that defines it.
EXPORTS: dict[str, str] = {
    "explore": "hqcnbv.loop",
    "explore_team": "hqcnbv.loop",
    "Episode": "hqcnbv.loop",
    "ExplorationEnv": "hqcnbv.loop",
    "load_scene": "hqcnbv.world.scene",
    "make_planner": "hqcnbv.planners",
    "PLANNERS": "hqcnbv.planners",
}

__all__ = ["__version__", "explore", "explore_team", "Episode", "ExplorationEnv", "load_scene",
           "make_planner", "PLANNERS"]


def __getattr__(name: str) -> Any:
    if name not in EXPORTS:
        raise AttributeError(f"module 'hqcnbv' has no attribute {name!r}")
    value = getattr(importlib.import_module(EXPORTS[name]), name)
    globals()[name] = value  # resolved once
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(EXPORTS))
