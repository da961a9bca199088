"""The exploration loop (Algorithm 1) and the episode record."""

from __future__ import annotations

from hqcnbv.loop.episode import COVERAGE_MILESTONES, Episode, View, jsonable, write_json_atomic
from hqcnbv.loop.explore import DEFAULT_MAX_VIEWS, DEFAULT_STALL_VIEWS, explore, replay
from hqcnbv.loop.world import World

__all__ = [
    "COVERAGE_MILESTONES",
    "DEFAULT_MAX_VIEWS",
    "DEFAULT_STALL_VIEWS",
    "Episode",
    "View",
    "World",
    "explore",
    "jsonable",
    "replay",
    "write_json_atomic",
]
