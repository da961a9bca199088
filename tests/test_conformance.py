"""Every registered planner passes the public conformance checker; broken ones do not."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from hqcnbv.planners import Observation, OptionsMixin, PlanningContext, Proposal, planner_names
from hqcnbv.planners.checker import PlannerCheckError, check_planner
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


@pytest.mark.parametrize(("cls", "msg"), [(_GlobalRandom, "not deterministic"),
                                          (_OutOfArea, "outside the area"),
                                          (_BadDiagnostics, "JSON")])
def test_checker_catches_broken_planners(cls: type, msg: str) -> None:
    with pytest.raises(PlannerCheckError, match=msg):
        check_planner(cls, scenes=("S2",), max_views=3)
