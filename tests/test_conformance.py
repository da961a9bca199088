"""Every registered planner passes the public conformance checker; broken ones do not."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.planners import Observation, PlanningContext, Proposal, planner_names
from hqcnbv.testing import PlannerCheckError, check_planner
from hqcnbv.world import Pose

FAST_OPTIONS = {"hqc": {"iterations": 10, "shots": 64}}


@pytest.mark.parametrize("name", planner_names())
def test_registered_planner_conforms(name: str) -> None:
    from hqcnbv.planners import make_planner

    check_planner(lambda: make_planner(name, FAST_OPTIONS.get(name)), max_views=4)


@dataclass(frozen=True)
class _Opts(OptionsMixin):
    step: float = 1.0


class _GlobalRandom:
    """Breaks the contract: draws from a generator it was not given."""

    name = "bad"
    Options = _Opts

    def __init__(self) -> None:
        self.options = _Opts()
        self._own = np.random.default_rng()  # unseeded: not the loop's generator

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        pass

    def plan(self, obs: Observation) -> Proposal:
        return Proposal(Pose(obs.pose.x, obs.pose.y, float(self._own.uniform(-3, 3))))


class _OutOfArea(_GlobalRandom):
    def plan(self, obs: Observation) -> Proposal:
        return Proposal(Pose(-5.0, obs.pose.y, 0.0))


class _BadDiagnostics(_GlobalRandom):
    def plan(self, obs: Observation) -> Proposal:
        return Proposal(obs.pose, diagnostics={"obj": object()})


class _WritesMap(_GlobalRandom):
    """Re-enables writing on the read-only view and marks a cell free."""

    def plan(self, obs: Observation) -> Proposal:
        obs.map.setflags(write=True)
        obs.map[0, 0] = 0 if obs.map[0, 0] != 0 else 100
        return Proposal(obs.pose)


class _NotAProposal(_GlobalRandom):
    def plan(self, obs: Observation) -> Proposal:
        return tuple(obs.pose)  # type: ignore[return-value]


class _NanPose(_GlobalRandom):
    def plan(self, obs: Observation) -> Proposal:
        return Proposal(Pose(math.nan, obs.pose.y, 0.0))


class _NanWaypoint(_GlobalRandom):
    def plan(self, obs: Observation) -> Proposal:
        return Proposal(obs.pose, via=((math.inf, 1.0),))


class _DoneAtOnce(_GlobalRandom):
    """Keeps the contract: a done proposal's pose is ignored, even a non-finite one."""

    def plan(self, obs: Observation) -> Proposal:
        return Proposal(Pose(math.nan, math.nan, math.nan), done=True)


@pytest.mark.parametrize(("cls", "msg"), [(_GlobalRandom, "not deterministic"),
                                          (_OutOfArea, "outside the area"),
                                          (_BadDiagnostics, "JSON"),
                                          (_WritesMap, "changed the map"),
                                          (_NotAProposal, "not Proposal"),
                                          (_NanPose, "non-finite pose"),
                                          (_NanWaypoint, "non-finite waypoint")])
def test_checker_catches_broken_planners(cls: type, msg: str) -> None:
    with pytest.raises(PlannerCheckError, match=msg):
        check_planner(cls, scenes=("S2",), max_views=3)


def test_done_proposal_needs_no_pose() -> None:
    check_planner(_DoneAtOnce, scenes=("S2",), max_views=3)


class _NoName(_GlobalRandom):
    name = ""


class _MutableOptions(_GlobalRandom):
    def __init__(self) -> None:
        super().__init__()
        self.options = _Mutable()


@dataclass
class _Mutable(OptionsMixin):
    step: float = 1.0


@pytest.mark.parametrize(("cls", "msg"), [(_NoName, "no string `name`"),
                                          (_MutableOptions, "frozen")])
def test_checker_checks_name_and_options(cls: type, msg: str) -> None:
    with pytest.raises(PlannerCheckError, match=msg):
        check_planner(cls, scenes=("S2",), max_views=2)
