"""Pinned episodes: the same seeds must give the same poses, coverage and fallbacks from every
planner. Regenerated deliberately when the loop's motion rule gained the standing rule (every
square a move touches standable) and rhnbv its initialization motion; see
``docs/paper-mapping.md``."""

from __future__ import annotations

import pytest

from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene
from tests.pinned import PINNED, assert_pinned


@pytest.mark.parametrize("case", PINNED["episodes"],
                         ids=lambda c: f"{c['planner']}-{c['scene']}-{c['seed']}")
def test_pinned_episode_is_unchanged(case: dict) -> None:
    ep = explore(load_scene(case["scene"]), make_planner(case["planner"], case["options"]),
                 max_views=case["max_views"], seed=case["seed"])
    assert_pinned(ep, case)
