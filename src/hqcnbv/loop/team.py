"""The team loop: ``K`` robots on one shared map in synchronous rounds
(:class:`TeamExplorationEnv`), under centralised planning and perfect communication, and the
team's start rules (:func:`team_starts`)."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import jsonable
from hqcnbv.foundation.limits import check_count
from hqcnbv.loop.env import (
    DEFAULT_MAX_VIEWS,
    DEFAULT_STALL_VIEWS,
    TERMINATING,
    TRUNCATING,
    ExplorationEnv,
    Seed,
    StepResult,
    seed_sequence,
)
from hqcnbv.loop.episode import Episode, View
from hqcnbv.loop.starts import random_starts, scene_starts
from hqcnbv.loop.teamrecord import Round, TeamRecord
from hqcnbv.loop.world import World
from hqcnbv.motion.model import Execution
from hqcnbv.planners.base import Planner, Proposal
from hqcnbv.planners.frontier_clusters import reachable_frontiers
from hqcnbv.planners.teamplan import TeamObservation, TeamPlan
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.grid import coverage
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene

__all__ = ["TeamExplorationEnv", "START_RULES", "team_starts"]

START_RULES: tuple[str, ...] = ("scene", "random")
"""Where a team's starts come from without an explicit list (:mod:`hqcnbv.loop.starts`)."""


def team_starts(scene: Scene, n_robots: int, starts: str | Sequence[Pose], *,
                clearance: float, seed: int | None = None) -> tuple[tuple[Pose, ...], str]:
    """The team's start poses and their rule (``"scene"``, ``"random"`` or ``"given"``).

    Parameters
    ----------
    scene : Scene
    n_robots : int
    starts : {"scene", "random"} or sequence of Pose
        ``"random"`` draws with :func:`~hqcnbv.loop.starts.random_starts` (master seed
        ``seed``, seed index 0); a sequence gives every robot's start.
    clearance : float
        Robot clearance radius [units]; given starts must lie two clearances apart.
    seed : int, optional
        The master seed of ``"random"``.

    Raises
    ------
    ConfigError
        A wrong number of starts, a start outside the area or in an obstacle, two starts
        closer than two clearances, or an unknown rule.
    """
    sep = 2.0 * clearance
    if isinstance(starts, str):
        if starts == "scene":
            return scene_starts(scene, n_robots, clearance=clearance), "scene"
        if starts == "random":
            return random_starts(scene, n_robots, master_seed=seed or 0, seed_index=0,
                                 clearance=clearance), "random"
        raise ConfigError(f"unknown start rule {starts!r} (known: {', '.join(START_RULES)} "
                          "or a list of poses)", field="starts")
    poses = tuple(Pose(float(p[0]), float(p[1]), float(p[2])) for p in starts)
    if len(poses) != n_robots:
        raise ConfigError(f"{len(poses)} starts for {n_robots} robots", field="starts")
    for i, p in enumerate(poses):
        scene.with_start(p)  # validates: inside the area, not in an obstacle
        for j in range(i):
            if math.hypot(p.x - poses[j].x, p.y - poses[j].y) < sep:
                raise ConfigError(f"starts {j} and {i} are closer than two clearances "
                                  f"({sep:g} units)", field="starts")
    return poses, "given"


class TeamExplorationEnv(ExplorationEnv, team=True):
    """``K`` robots exploring one scene in synchronous rounds.

    Built by ``ExplorationEnv(scene, robots=K, ...)`` for ``K > 1`` (or directly).

    Parameters
    ----------
    scene : Scene
    robots : int
        ``K``, at least 1.
    starts : {"scene", "random"} or sequence of Pose
        See :func:`team_starts`; ``"random"`` draws from the seed given to :meth:`reset`.
    camera, clearance, coverage_target, max_views, stall_views
        As :class:`~hqcnbv.loop.env.ExplorationEnv`; ``max_views`` and ``stall_views``
        count rounds.

    Notes
    -----
    Assumptions: planning is centralised and communication perfect (one map, every robot's
    pose known to the one team planner); each robot has its own camera (all alike) and
    motion. A round is :meth:`step`.

    Limitation: the robots' paths are not checked against each other (two robots may cross
    or pass through each other's positions during a move); only the goals are kept apart.

    The episode ends as the single-robot loop's does (:mod:`hqcnbv.loop.env`), counted in
    rounds: ``max_views`` bounds the rounds, the start round included (each robot takes at
    most ``max_views`` views); ``stall_views`` consecutive rounds that observe nothing new
    stall it; the planner is done when every robot's proposal is ``done``, and
    ``planner_done`` / ``gave_up`` by the reachable frontiers left from the robots'
    positions (the most from any one robot).
    """

    def __init__(self, scene: Scene, *, robots: int = 2,
                 starts: str | Sequence[Pose] = "scene", camera: Camera | None = None,
                 clearance: float = 0.25, coverage_target: float = 0.95,
                 max_views: int = DEFAULT_MAX_VIEWS,
                 stall_views: int | None = DEFAULT_STALL_VIEWS):
        check_count(robots, "robots", minimum=1, limit="max_count")
        super().__init__(scene, camera=camera, clearance=clearance,
                         coverage_target=coverage_target, max_views=max_views,
                         stall_views=stall_views)
        self.n_robots = int(robots)
        self.separation = 2.0 * float(clearance)
        self._starts_rule = starts
        if not isinstance(starts, str):  # checked now, not at the first reset
            team_starts(scene, self.n_robots, starts, clearance=clearance)
        self._poses: list[Pose] = []
        self._seen: list[NDArray[np.bool_]] = []
        self._tracks: list[list[int]] = []
        self._rounds: list[Round] = []
        self._start_rule = "scene"
        self._makespan = 0.0

    # -- episode ----------------------------------------------------------------------------
    def reset(self, *, seed: Seed = None) -> tuple[TeamObservation, View]:  # type: ignore[override]
        """Start a team episode: every robot observes at its start (round 0).

        Returns
        -------
        observation : TeamObservation
        view : View
            The last start view (robot ``K-1``'s); all are in :attr:`views`.
        """
        ss, self._seed = seed_sequence(seed)
        self._t_start = time.perf_counter()
        self._rng = np.random.default_rng(ss)
        poses, self._start_rule = team_starts(self.scene, self.n_robots, self._starts_rule,
                                              clearance=self.clearance, seed=self._seed)
        self._world = world = World(self.scene, self.camera, self.motion)
        self._poses = list(poses)
        self._seen = [np.zeros(self.scene.shape, dtype=bool) for _ in poses]
        self._views, self._tracks, self._rounds = [], [[] for _ in poses], []
        for i, pose in enumerate(poses):
            new = world.view(pose, seen=self._seen[i])
            self._tracks[i].append(len(self._views))
            self._views.append(View(pose.x, pose.y, pose.theta, world.coverage, 0.0, 0.0,
                                    False, 0.0, new, ((pose.x, pose.y),)))
        self._path_length = self._makespan = 0.0
        self._rounds.append(Round(tuple(range(len(poses))), 0.0, 0.0, world.coverage,
                                  self._robot_coverage()))
        self._stalled = 0
        self._frontiers_left = None
        self._terminated_by = self._end_reason()
        if self._terminated_by is not None:
            self._count_frontiers()
        return self.team_observation(), self._views[-1]

    def step(self, plan: TeamPlan | Sequence[Proposal] | Proposal, *,  # type: ignore[override]
             plan_time_s: float = 0.0) -> StepResult:
        """Execute one round.

        Parameters
        ----------
        plan : TeamPlan or sequence of Proposal
            One proposal per robot (a single :class:`Proposal` only for a team of one).
        plan_time_s : float
            Wall time the planner took for the round [s] (recorded on the round and on its
            first view).

        Returns
        -------
        StepResult
            ``observation`` is a :class:`TeamObservation`; ``view`` the round's last view,
            ``new_cells``, ``step_length`` and ``coverage_gain`` the round's.

        Notes
        -----
        The team planner proposes one view per robot; each robot's polyline is validated on the
        round's map with the fallback (:meth:`~hqcnbv.motion.model.MotionModel.execute`); then,
        in robot order, a goal closer than ``separation`` (two clearances) to another robot's
        current position or to an earlier robot's executed goal of the round is *blocked*: that
        robot stays and turns in place. Then every robot observes from its goal, robot 0 first
        (a cell seen by two robots of a round is new to the first). The round's time is its
        longest executed move at unit speed; the makespan is the sum of the round times. A robot
        whose proposal is ``done`` stays and takes no view.
        """
        world = self._running_world()
        if isinstance(plan, Proposal):
            plan = (plan,)
        team = plan if isinstance(plan, TeamPlan) else TeamPlan(tuple(plan))
        if len(team.proposals) != self.n_robots:
            raise ConfigError(f"{len(team.proposals)} proposals for {self.n_robots} robots",
                              field="plan")
        if team.done:
            left = self._count_frontiers()
            label = self._terminated_by = "planner_done" if left == 0 else "gave_up"
            return StepResult(self.team_observation(), None,  # type: ignore[arg-type]
                              terminated=label in TERMINATING, truncated=label in TRUNCATING,
                              terminated_by=label)
        before = world.coverage
        executions, blocked = self._moves(world, team.proposals)
        views = self._observe(world, team.proposals, executions, blocked, plan_time_s)
        new = sum(self._views[i].new_cells for i in views if i >= 0)
        time_ = max((self._views[i].step_length for i in views if i >= 0), default=0.0)
        self._makespan += time_
        self._rounds.append(Round(tuple(views), time_, self._makespan, world.coverage,
                                  self._robot_coverage(), plan_time_s, tuple(blocked),
                                  jsonable(dict(team.diagnostics))))
        self._stalled = self._stalled + 1 if new == 0 else 0
        reason = self._terminated_by = self._end_reason()
        if reason is not None:
            self._count_frontiers()
        last = self._views[-1]
        return StepResult(self.team_observation(), last,  # type: ignore[arg-type]
                          terminated=reason in TERMINATING,
                          truncated=reason in TRUNCATING, terminated_by=reason,
                          new_cells=new, step_length=time_,
                          coverage_gain=world.coverage - before)

    def episode(self, planner: Planner) -> Episode:
        """The record of the ended episode, with its :class:`TeamRecord`."""
        ep = super().episode(planner)
        starts = tuple((self._views[t[0]].x, self._views[t[0]].y, self._views[t[0]].theta)
                       for t in self._tracks)
        record = TeamRecord(self.n_robots, starts, self._start_rule,
                            tuple(tuple(t) for t in self._tracks), tuple(self._rounds))
        return replace(ep, team=record,
                       settings={**ep.settings, "robots": self.n_robots,
                                 "separation": self.separation})

    # -- what planners and drivers see ------------------------------------------------------
    def team_observation(self) -> TeamObservation:
        """What the team planner sees now."""
        return TeamObservation(self.map, tuple(self._poses), len(self._views),
                               max(len(self._rounds) - 1, 0), self.context)

    def observation(self) -> TeamObservation:  # type: ignore[override]
        return self.team_observation()

    @property
    def poses(self) -> tuple[Pose, ...]:
        """Every robot's current pose."""
        return tuple(self._poses)

    @property
    def pose(self) -> Pose:
        """Robot 0's current pose."""
        return self._poses[0] if self._poses else self.scene.start

    @property
    def n_rounds(self) -> int:
        """Rounds done after the start round."""
        return max(len(self._rounds) - 1, 0)

    @property
    def makespan(self) -> float:
        """The sum of the round times so far [units of path at unit speed]."""
        return self._makespan

    @property
    def rounds(self) -> tuple[Round, ...]:
        return tuple(self._rounds)

    @property
    def tracks(self) -> tuple[tuple[int, ...], ...]:
        return tuple(tuple(t) for t in self._tracks)

    def robot_coverage(self) -> tuple[float, ...]:
        """Each robot's own coverage now."""
        return self._robot_coverage()

    # -- the round's steps ------------------------------------------------------------------
    def _moves(self, world: World, proposals: Sequence[Proposal]
               ) -> tuple[list[Execution | None], list[int]]:
        """Every robot's executed move on the round's map, blocked goals turned in place."""
        out: list[Execution | None] = []
        blocked: list[int] = []
        goals: list[tuple[float, float]] = []
        for i, (pose, prop) in enumerate(zip(self._poses, proposals, strict=True)):
            if prop.done:
                out.append(None)
                goals.append((pose.x, pose.y))
                continue
            target = Pose(float(prop.pose[0]), float(prop.pose[1]), float(prop.pose[2]))
            ex = self.motion.execute(world.map, pose, target, tuple(prop.via))
            end = (ex.pose.x, ex.pose.y)
            others = [(p.x, p.y) for j, p in enumerate(self._poses) if j != i] + goals
            if any(math.hypot(end[0] - a, end[1] - b) < self.separation for a, b in others):
                blocked.append(i)
                theta = target.theta if math.isfinite(target.theta) else pose.theta
                ex = Execution(Pose(pose.x, pose.y, theta), ((pose.x, pose.y),) * 2,
                               ex.fallback)
                end = (pose.x, pose.y)
            out.append(ex)
            goals.append(end)
        return out, blocked

    def _observe(self, world: World, proposals: Sequence[Proposal],
                 executions: Sequence[Execution | None], blocked: Sequence[int],
                 plan_time_s: float) -> list[int]:
        """Every moving robot observes, robot 0 first; the view indices (-1: no view)."""
        views: list[int] = []
        first = True
        for i, (prop, ex) in enumerate(zip(proposals, executions, strict=True)):
            if ex is None:
                views.append(-1)
                continue
            self._poses[i] = pose = ex.pose
            step = ex.length
            self._path_length += step
            new = world.view(pose, seen=self._seen[i])
            planned = (float(prop.pose[0]), float(prop.pose[1]), float(prop.pose[2]))
            diag = {**jsonable(dict(prop.diagnostics)), "robot": i,
                    "blocked": i in blocked}
            views.append(len(self._views))
            self._tracks[i].append(len(self._views))
            self._views.append(View(pose.x, pose.y, pose.theta, world.coverage,
                                    self._path_length, step, ex.fallback,
                                    plan_time_s if first else 0.0, new, ex.path,
                                    planned if all(math.isfinite(v) for v in planned)
                                    else None, diag))
            first = False
        return views

    def _robot_coverage(self) -> tuple[float, ...]:
        occ = self.scene.occupancy
        return tuple(coverage(s, occ) for s in self._seen)

    def _count_frontiers(self) -> int:
        """The most reachable frontiers left from any one robot's position."""
        left = max(reachable_frontiers(self.world.map, (p.x, p.y), self.motion, self.camera)
                   for p in self._poses)
        self._frontiers_left = left
        return left

    def _budget_spent(self) -> int:
        return len(self._rounds)
