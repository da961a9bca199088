"""``independent``: every robot runs its own single-robot planner on the
shared map and ignores the others (:class:`IndependentPlanner`, the explore_lite-style
baseline: m-explore does not coordinate robots)."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.planners.base import Observation, Planner, PlanningContext, Proposal, make_planner
from hqcnbv.planners.gain import visible_unknown
from hqcnbv.planners.teamplan import TeamObservation, TeamPlan, is_team_planner
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["IndependentOptions", "IndependentPlanner", "RobotPlanners", "union_report"]


@dataclass(frozen=True)
class IndependentOptions(OptionsMixin):
    """Options of ``independent``.

    Parameters
    ----------
    planner : str
        Every robot's single-robot planner (not a team planner).
    options : Mapping
        Its options.
    """

    planner: str = "greedy"
    options: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        probe = make_planner(self.planner, dict(self.options))
        if is_team_planner(probe):
            raise ConfigError(f"{self.planner!r} is a team planner; independent runs a "
                              "single-robot planner per robot", field="planner")

    def to_dict(self) -> dict[str, Any]:
        return {"planner": self.planner, "options": dict(self.options)}


class RobotPlanners:
    """One single-robot planner per robot (:meth:`_make` builds one): a team of one is that
    planner reset with the episode's generator itself, so its episodes are that planner's;
    for ``K > 1`` robot ``i``'s generator is the ``i``-th child spawned from the episode's."""

    _robots: list[Any]

    def _make(self) -> Planner:
        raise NotImplementedError

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        """A team of one: the single planner, reset with ``rng`` itself."""
        self._robots = [self._make()]
        self._robots[0].reset(context, rng)

    def plan(self, obs: Observation) -> Proposal:
        return self._robots[0].plan(obs)  # type: ignore[no-any-return]

    def reset_team(self, context: PlanningContext, rng: np.random.Generator,
                   n_robots: int) -> None:
        if n_robots == 1:
            self.reset(context, rng)
            return
        self._robots = [self._make() for _ in range(n_robots)]
        for planner, child in zip(self._robots, rng.spawn(n_robots), strict=True):
            planner.reset(context, child)


class IndependentPlanner(RobotPlanners):
    """``independent``: one single-robot planner per robot.

    Notes
    -----
    Robot ``i``'s planner (option ``planner``, ``greedy`` by default, with ``options``) sees
    the shared map and its own pose only. For a team of one it is that planner, reset with
    the episode's generator itself, so its episodes are that planner's; for ``K > 1`` robot
    ``i``'s generator is the ``i``-th child spawned from the episode's. Goals that clash are
    left to the loop, which blocks them (:class:`~hqcnbv.loop.team.TeamExplorationEnv`).
    Each round records the chosen views' true union gain beside the pairwise estimate (sum
    of gains minus pairwise overlaps), from the unknown cells each view would see
    (:func:`~hqcnbv.planners.gain.visible_unknown`); there is no joint cost, as the robots'
    choices are not codes of a team cost.
    """

    name: ClassVar[str] = "independent"
    Options: ClassVar[type[IndependentOptions]] = IndependentOptions

    def __init__(self, options: IndependentOptions | None = None):
        self.options = options or IndependentOptions()
        self._robots: list[Planner] = []

    def _make(self) -> Planner:
        return make_planner(self.options.planner, dict(self.options.options))  # type: ignore[no-any-return]

    def plan_team(self, obs: TeamObservation) -> TeamPlan:
        t0 = time.perf_counter()
        proposals = tuple(p.plan(obs.robot(i)) for i, p in enumerate(self._robots))
        t1 = time.perf_counter()
        return TeamPlan(proposals, {"solver": f"independent-{self.options.planner}",
                                    **union_report(obs, proposals),
                                    "cost": None, "reference_cost": None, "gap": None,
                                    "timings": {"solve_time_s": t1 - t0}})


def union_report(obs: TeamObservation, proposals: Sequence[Proposal]) -> dict[str, int]:
    """The round's true union gain of the proposed views beside the pairwise estimate.

    Returns
    -------
    dict
        ``union_gain``: the unknown cells any proposed view would see; ``pairwise_gain``:
        the sum of the views' gains minus their pairwise overlaps [cells]. Robots that are
        done take no view.
    """
    m = np.asarray(obs.map)
    blocking, unknown = m == OCCUPIED, m == UNKNOWN
    cam, res = obs.context.camera, obs.context.resolution
    views = []
    for p in proposals:
        if p.done or not all(math.isfinite(float(v)) for v in p.pose):
            continue
        rows, cols = visible_unknown(m, Pose(*(float(v) for v in p.pose)), cam, res,
                                     blocking=blocking, unknown=unknown)
        views.append(rows * m.shape[1] + cols)
    gains = sum(v.size for v in views)
    overlap = sum(np.intersect1d(views[a], views[b]).size
                  for a in range(len(views)) for b in range(a + 1, len(views)))
    union = int(np.unique(np.concatenate(views)).size) if views else 0
    return {"union_gain": union, "pairwise_gain": int(gains - overlap)}
