"""The exploration loop (Algorithm 1) as a step API and a rollout, and the episode record."""

from __future__ import annotations

from hqcnbv.loop.env import (
    DEFAULT_MAX_VIEWS,
    DEFAULT_STALL_VIEWS,
    TERMINATING,
    TRUNCATING,
    ExplorationEnv,
    StepResult,
)
from hqcnbv.loop.episode import COVERAGE_MILESTONES, Episode, View
from hqcnbv.loop.explore import explore, replay, rollout
from hqcnbv.loop.world import World

__all__ = [
    "COVERAGE_MILESTONES",
    "DEFAULT_MAX_VIEWS",
    "DEFAULT_STALL_VIEWS",
    "TERMINATING",
    "TRUNCATING",
    "Episode",
    "ExplorationEnv",
    "StepResult",
    "View",
    "World",
    "explore",
    "replay",
    "rollout",
]
