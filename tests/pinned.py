"""The pinned episodes (``tests/data/pinned_episodes.json``) and the one check of an episode
against one of them."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.loop.episode import Episode

PINNED: dict[str, Any] = json.loads(
    (Path(__file__).parent / "data" / "pinned_episodes.json").read_text())


def assert_pinned(ep: Episode, case: dict[str, Any]) -> None:
    """``ep`` ends as ``case`` does, with its poses to 1e-9 and its coverage to 1e-12."""
    assert ep.terminated_by == case["terminated_by"]
    poses = np.array([[v.x, v.y, v.theta] for v in ep.views])
    np.testing.assert_allclose(poses, np.array(case["poses"]), rtol=0, atol=1e-9)
    np.testing.assert_allclose([v.coverage for v in ep.views], case["coverage"], rtol=0,
                               atol=1e-12)
    assert [v.fallback for v in ep.views] == case["fallback"]
