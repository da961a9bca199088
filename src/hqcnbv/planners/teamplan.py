"""The team planner interface: what a team of ``K`` robots' planner sees
(:class:`TeamObservation`) and returns (:class:`TeamPlan`), and the protocol
(:class:`TeamPlanner`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.base import Observation, Planner, PlanningContext, Proposal
from hqcnbv.world.pose import Pose

__all__ = ["TeamObservation", "TeamPlan", "TeamPlanner", "is_team_planner"]


@dataclass(frozen=True)
class TeamObservation:
    """What a team planner sees at a round.

    Attributes
    ----------
    map : ndarray of int8, shape (n_rows, n_cols)
        The shared map ``M`` (-1 unknown, 0 free, 100 occupied), read-only.
    poses : tuple of Pose
        Every robot's current pose, robot 0 first.
    view : int
        Views taken so far by the whole team.
    round : int
        Rounds done so far (0 after the start views).
    context : PlanningContext
    """

    map: NDArray[np.int8]
    poses: tuple[Pose, ...]
    view: int
    round: int
    context: PlanningContext

    @property
    def n_robots(self) -> int:
        return len(self.poses)

    def robot(self, i: int) -> Observation:
        """Robot ``i``'s single-robot observation of the shared map."""
        return Observation(self.map, self.poses[i], self.view, self.context)


@dataclass(frozen=True)
class TeamPlan:
    """A team planner's answer for one round.

    Attributes
    ----------
    proposals : tuple of Proposal
        One per robot; a robot whose proposal is ``done`` stays and takes no view.
    diagnostics : Mapping
        JSON-serialisable facts of the round's decision (recorded with the round).
    """

    proposals: tuple[Proposal, ...]
    diagnostics: Mapping[str, Any] = field(default_factory=dict)

    @property
    def done(self) -> bool:
        """Every robot is done."""
        return all(p.done for p in self.proposals)


@runtime_checkable
class TeamPlanner(Planner, Protocol):
    """A planner of ``K`` robots' next views on one shared map.

    Notes
    -----
    Centralised planning with perfect communication is assumed: one planner sees the one
    shared map and every robot's pose, and answers with one proposal per robot for the
    round. A team planner is also a :class:`~hqcnbv.planners.base.Planner` (a team of one),
    so it sits in the one planner table and passes the single-robot conformance checker.
    """

    def reset_team(self, context: PlanningContext, rng: np.random.Generator,
                   n_robots: int) -> None:
        """Start a team episode of ``n_robots``; all randomness from ``rng``."""
        ...

    def plan_team(self, obs: TeamObservation) -> TeamPlan:
        """Propose every robot's next view."""
        ...


def is_team_planner(planner: object) -> bool:
    """``planner`` plans teams (has ``reset_team`` and ``plan_team``)."""
    return callable(getattr(planner, "plan_team", None)) and callable(
        getattr(planner, "reset_team", None))


def single_proposal(plan: TeamPlan) -> Proposal:
    """The one robot's proposal of a team-of-one plan, the round's diagnostics merged in."""
    (p,) = plan.proposals
    return Proposal(p.pose, p.via, p.done, {**dict(plan.diagnostics), **dict(p.diagnostics)})


__all__ += ["single_proposal"]
