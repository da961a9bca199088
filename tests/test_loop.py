"""The exploration loop: determinism, monotone coverage, termination, the episode record."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
import pytest

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import strip_timing
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.loop import Episode, explore
from hqcnbv.planners import Observation, PlanningContext, Proposal, make_planner
from hqcnbv.world import Pose, load_scene


def _run(seed: int, scene: str = "S1", views: int = 15) -> Episode:
    return explore(load_scene(scene), make_planner("random"), max_views=views, seed=seed,
                   stall_views=None)


def test_same_seed_same_episode_and_different_seed_differs() -> None:
    a, b, c = _run(3), _run(3), _run(4)
    assert strip_timing(a.to_dict()) == strip_timing(b.to_dict())
    assert [v.x for v in a.views] != [v.x for v in c.views]


def test_coverage_is_monotone_and_path_length_adds_up() -> None:
    ep = _run(1, "S3", 30)
    cov = [v.coverage for v in ep.views]
    assert all(b >= a for a, b in zip(cov, cov[1:], strict=False))
    assert 0.0 < cov[0] <= cov[-1] <= 1.0
    steps = sum(v.step_length for v in ep.views)
    assert steps == pytest.approx(ep.total_path_length)
    assert ep.views[-1].path_length == pytest.approx(ep.total_path_length)


def test_episode_record_fields_and_round_trip(tmp_path) -> None:
    ep = _run(2, "S2", 8)
    d = ep.to_dict()
    for key in ("scene", "planner", "seed", "coverage_target", "views", "final_coverage",
                "total_path_length", "efficiency", "views_to", "terminated_by",
                "package_version"):
        assert key in d
    assert d["scene"]["name"] == "S2" and len(d["scene"]["hash"]) == 16
    assert d["planner"]["name"] == "random" and "max_step" in d["planner"]["options"]
    assert set(d["views_to"]) == {"0.5", "0.7", "0.9", "0.95"}
    assert d["efficiency"] == pytest.approx(100 * d["final_coverage"] / d["total_path_length"])
    for v in d["views"]:
        for key in ("x", "y", "theta", "coverage", "path_length", "step_length", "fallback",
                    "plan_time_s", "diagnostics"):
            assert key in v
    ep.save(tmp_path / "episode.json")
    back = Episode.load(tmp_path / "episode.json")
    assert back.to_dict() == json.loads((tmp_path / "episode.json").read_text())


def test_views_to_counts_views() -> None:
    ep = _run(5, "S2", 40)
    for level in (0.5, 0.7):
        n = ep.views_to(level)
        if n is not None:
            assert ep.views[n - 1].coverage >= level
            assert n == 1 or ep.views[n - 2].coverage < level


@dataclass(frozen=True)
class _StubOptions(OptionsMixin):
    done_after: int = 3
    moves: tuple[float, ...] = field(default=(1.0,))


class _Stub:
    """Stays in place; reports done after some views."""

    name = "stub"
    Options = _StubOptions

    def __init__(self, options: _StubOptions | None = None):
        self.options = options or _StubOptions()

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self.calls = 0

    def plan(self, obs: Observation) -> Proposal:
        self.calls += 1
        if obs.view >= self.options.done_after:
            return Proposal(obs.pose, done=True)
        return Proposal(obs.pose)


def test_termination_reasons() -> None:
    s1 = load_scene("S1")
    # done with reachable frontiers left is giving up, not done
    gave_up = explore(s1, _Stub(), max_views=10)
    assert gave_up.terminated_by == "gave_up" and gave_up.frontiers_left > 0
    assert explore(s1, _Stub(_StubOptions(done_after=99)), max_views=10,
                   stall_views=2).terminated_by == "stalled"
    assert explore(s1, _Stub(_StubOptions(done_after=99)), max_views=4,
                   stall_views=None).terminated_by == "max_views"
    ep = explore(s1, make_planner("random"), coverage_target=0.05, seed=0)
    assert ep.terminated_by == "coverage" and len(ep.views) == 1


def test_footprint_is_known_but_not_covered() -> None:
    ep = explore(load_scene("S2"), _Stub(), max_views=1)
    assert ep.views[0].coverage > 0
    # the start view is behind nothing; a stay-in-place stub gains nothing new
    ep2 = explore(load_scene("S2"), _Stub(_StubOptions(done_after=99)), max_views=3,
                  stall_views=None)
    assert ep2.views[1].new_cells == 0 and ep2.views[1].coverage == ep2.views[0].coverage


@pytest.mark.parametrize(("kw", "field"), [({"coverage_target": 0.0}, "coverage"),
                                           ({"coverage_target": 1.5}, "coverage"),
                                           ({"max_views": 0}, "max_views"),
                                           ({"max_views": True}, "max_views"),
                                           ({"seed": -1}, "seed"),
                                           ({"seed": 1.5}, "seed"),
                                           ({"stall_views": 0}, "stall_views")])
def test_bad_loop_options(kw: dict, field: str) -> None:
    with pytest.raises(ConfigError) as err:
        explore(load_scene("S1"), make_planner("random"), **kw)
    assert err.value.field == field


def test_start_pose_is_first_view() -> None:
    sc = load_scene("S3")
    ep = _run(0, "S3", 2)
    assert Pose(ep.views[0].x, ep.views[0].y, ep.views[0].theta) == sc.start
