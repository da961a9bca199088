"""``coordinated-greedy``: Burgard et al.'s coordinated exploration (IEEE T-RO 21(3), 2005)
over the viewpoints of ``greedy``, the planner every robot of ``independent`` runs, so that
the two differ by the coordination alone (:class:`CoordinatedGreedyPlanner`)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hqcnbv.planners.gain import visible_unknown
from hqcnbv.planners.greedy import GreedyOptions, GreedyPlanner, GreedyViews
from hqcnbv.planners.team.independent import RobotPlanners, union_report
from hqcnbv.planners.teamplan import TeamObservation, TeamPlan
from hqcnbv.world.pose import Pose

__all__ = ["CoordinatedGreedyOptions", "CoordinatedGreedyPlanner"]


@dataclass(frozen=True)
class CoordinatedGreedyOptions(GreedyOptions):
    """Options of ``coordinated-greedy``: every robot's ``greedy`` options
    (:class:`~hqcnbv.planners.greedy.GreedyOptions`)."""


class CoordinatedGreedyPlanner(RobotPlanners):
    """``coordinated-greedy``: sequential assignment over the robots' greedy viewpoints, each
    assignment discounting the others' gains by the cells its view will see.

    Notes
    -----
    Every round each robot draws its candidate viewpoints as ``greedy`` does (its own
    generator: the ``i``-th child spawned from the episode's, as in ``independent``) and
    scores them on the shared map. Then, ``K`` times, the unassigned robot whose best
    viewpoint has the highest greedy utility (gain area minus ``distance_weight`` times the
    path; ties: the lowest robot) is assigned it, and the unknown cells that view would see
    are claimed: every unassigned robot's gains count only unclaimed unknown cells from then
    on. This is Burgard et al.'s rule (pick the best robot-target pair, discount the utility
    of what the chosen target will observe) with the exact visible set as the discount. Only
    positions within two camera ranges of the claimed view are rescored (no other can see a
    claimed cell). A robot left with no positive discounted gain takes its undiscounted best
    viewpoint (the round's ``fallbacks``), as ``independent`` would: a robot never waits
    while its own map shows a gain. For a team of one this is ``greedy``.
    """

    name: ClassVar[str] = "coordinated-greedy"
    Options: ClassVar[type[CoordinatedGreedyOptions]] = CoordinatedGreedyOptions

    def __init__(self, options: CoordinatedGreedyOptions | None = None):
        self.options = options or CoordinatedGreedyOptions()
        self._robots: list[GreedyPlanner] = []

    def _make(self) -> GreedyPlanner:
        return GreedyPlanner(self.options)

    def plan_team(self, obs: TeamObservation) -> TeamPlan:
        t0 = time.perf_counter()
        views = [p.candidates(obs.robot(i)) for i, p in enumerate(self._robots)]
        for p, v in zip(self._robots, views, strict=True):
            p.score(v)
        alone = [p.best(v) for p, v in zip(self._robots, views, strict=True)]
        chosen, order, fallbacks = self._assign(obs, views, alone)
        proposals = tuple(p.propose(v, b)
                          for p, v, b in zip(self._robots, views, chosen, strict=True))
        t1 = time.perf_counter()
        return TeamPlan(proposals, {"solver": "coordinated-greedy",
                                    **union_report(obs, proposals),
                                    "order": order, "fallbacks": fallbacks,
                                    "cost": None, "reference_cost": None, "gap": None,
                                    "timings": {"solve_time_s": t1 - t0}})

    def _assign(self, obs: TeamObservation, views: list[GreedyViews],
                alone: list[tuple[float, int, int, int] | None]
                ) -> tuple[list[tuple[float, int, int, int] | None], list[int], int]:
        """Burgard's sequential assignment: the chosen viewpoint per robot, the order of
        assignment and the number of fallbacks to the undiscounted best."""
        k = len(self._robots)
        unclaimed = views[0].unknown.copy()
        current: list[tuple[float, int, int, int] | None] = list(alone)
        chosen: list[tuple[float, int, int, int] | None] = [None] * k
        free, order, fallbacks = set(range(k)), [], 0
        cam, res = obs.context.camera, obs.context.resolution
        m = np.asarray(obs.map)
        while free:
            scored = [i for i in sorted(free) if current[i] is not None]
            if not scored:
                for i in sorted(free):
                    chosen[i] = alone[i]
                    fallbacks += alone[i] is not None
                break
            i = max(scored, key=lambda j: (current[j][0], -j))  # type: ignore[index]
            best = current[i]
            assert best is not None
            chosen[i] = best
            free.discard(i)
            order.append(i)
            x, y = views[i].positions[best[1]][:2]
            rows, cols = visible_unknown(m, Pose(x, y, float(views[i].headings[best[2]])),
                                         cam, res, blocking=views[i].blocking,
                                         unknown=unclaimed)
            if rows.size == 0:
                continue
            unclaimed[rows, cols] = False
            reach = 2.0 * cam.range + 2.0 * res
            for j in free:
                near = [n for n, c in enumerate(views[j].positions)
                        if math.hypot(c[0] - x, c[1] - y) <= reach]
                if near:
                    self._robots[j].score(views[j], unknown=unclaimed, positions=near)
                    current[j] = self._robots[j].best(views[j])
        return chosen, order, fallbacks
