"""Pinned episodes: the same seeds must give the same poses, coverage and fallbacks from every
planner. Regenerated deliberately when the loop's motion rule gained the standing rule (every
square a move touches standable) and rhnbv its initialization motion; see
``docs/paper-mapping.md``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene

PINNED = json.loads((Path(__file__).parent / "data" / "pinned_episodes.json").read_text())


@pytest.mark.parametrize("case", PINNED["episodes"],
                         ids=lambda c: f"{c['planner']}-{c['scene']}-{c['seed']}")
def test_pinned_episode_is_unchanged(case: dict) -> None:
    ep = explore(load_scene(case["scene"]), make_planner(case["planner"], case["options"]),
                 max_views=case["max_views"], seed=case["seed"])
    assert ep.terminated_by == case["terminated_by"]
    poses = np.array([[v.x, v.y, v.theta] for v in ep.views])
    np.testing.assert_allclose(poses, np.array(case["poses"]), rtol=0, atol=1e-9)
    np.testing.assert_allclose([v.coverage for v in ep.views], case["coverage"], rtol=0,
                               atol=1e-12)
    assert [v.fallback for v in ep.views] == case["fallback"]
