"""The exploration loop (Algorithm 1) as a step API and a rollout, the team loop of ``K`` robots
on one map, and the episode record."""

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
from hqcnbv.loop.team import TeamExplorationEnv
from hqcnbv.loop.teamrun import explore_team, rollout_team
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
    "TeamExplorationEnv",
    "View",
    "World",
    "explore",
    "explore_team",
    "replay",
    "rollout",
    "rollout_team",
]
