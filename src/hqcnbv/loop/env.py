"""The exploration loop as an environment: ``reset`` observes the start pose, ``step`` executes
one proposal; :func:`hqcnbv.loop.explore` and the Gymnasium layer are thin drivers over it.
Longer than 400 lines: the end reasons, the step result and the state between planner calls
are one contract that every driver (the rollout, the Gymnasium layer) relies on.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import jsonable
from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.validation import check_int, check_real
from hqcnbv.foundation.version import __version__
from hqcnbv.loop.episode import Episode, View
from hqcnbv.loop.world import World
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.base import Observation, Planner, PlanningContext, Proposal
from hqcnbv.planners.frontier_clusters import reachable_frontiers
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene

__all__ = [
    "ExplorationEnv",
    "StepResult",
    "Seed",
    "seed_sequence",
    "TERMINATING",
    "TRUNCATING",
    "DEFAULT_MAX_VIEWS",
    "DEFAULT_STALL_VIEWS",
]

DEFAULT_MAX_VIEWS = 100
DEFAULT_STALL_VIEWS = 10

TERMINATING: tuple[str, ...] = ("coverage", "planner_done")
"""End reasons that terminate an episode: nothing is left to explore."""
TRUNCATING: tuple[str, ...] = ("max_views", "stalled", "gave_up")
"""End reasons that truncate an episode: a limit of the loop or the planner, not of the
scene."""

Seed = int | np.random.SeedSequence | None


def seed_sequence(seed: Seed) -> tuple[np.random.SeedSequence, int | None]:
    """The seed sequence of ``seed`` and the integer to record in the episode.

    Parameters
    ----------
    seed : int or SeedSequence, optional
        A non-negative integer, a seed sequence (recorded if its entropy is an integer), or
        ``None`` for fresh entropy (recorded as ``None``).

    Raises
    ------
    ConfigError
        ``seed`` is not a non-negative integer, a seed sequence or ``None``.
    """
    if isinstance(seed, np.random.SeedSequence):
        ent = seed.entropy
        return seed, ent if isinstance(ent, int) else None
    if seed is None:
        return np.random.SeedSequence(None), None
    check_int(seed, "seed", minimum=0)
    return np.random.SeedSequence(int(seed)), int(seed)


@dataclass(frozen=True)
class StepResult:
    """What one :meth:`ExplorationEnv.step` did.

    Attributes
    ----------
    observation : Observation
        What the planner sees next (the last observation if the episode ended).
    view : View or None
        The recorded view; ``None`` when the planner proposed ``done``.
    terminated : bool
        The episode ended because nothing is left to explore (:data:`TERMINATING`).
    truncated : bool
        The episode ended at a limit of the loop (:data:`TRUNCATING`).
    terminated_by : str or None
        Why the episode ended (``"coverage"``, ``"max_views"``, ``"planner_done"``,
        ``"stalled"``), ``None`` while it runs.
    new_cells : int
        Cells first observed by this view.
    step_length : float
        Executed path length of this step [units].
    coverage_gain : float
        Coverage after this step minus coverage before it.
    """

    observation: Observation
    view: View | None
    terminated: bool
    truncated: bool
    terminated_by: str | None
    new_cells: int = 0
    step_length: float = 0.0
    coverage_gain: float = 0.0

    @property
    def done(self) -> bool:
        """The episode has ended (terminated or truncated)."""
        return self.terminated or self.truncated


class ExplorationEnv:
    """One scene explored view by view: the state of Algorithm 1 between planner calls.

    Parameters
    ----------
    scene : Scene
        Where to explore.
    camera : Camera, optional
        Sensor model (default: FOV 2*pi/3, range 8 units).
    clearance : float
        Robot clearance radius [units].
    coverage_target : float
        End once coverage reaches it, in ``(0, 1]``.
    max_views : int
        End after this many views (the start view counts).
    stall_views : int, optional
        End after this many consecutive views that observe nothing new (``None``: never).
    robots : int
        ``K > 1`` builds the team loop, :class:`hqcnbv.loop.team.TeamExplorationEnv` (its
        further parameter ``starts``; centralised planning, perfect communication).

    Attributes
    ----------
    scene : Scene
        The scene (its ground truth never reaches a planner).
    camera : Camera
        The robot's camera.
    motion : MotionModel
        The motion rules proposals are executed with.
    context : PlanningContext
        The static facts a planner is reset with.
    coverage_target, max_views, stall_views, clearance
        The loop's settings, as given.

    Notes
    -----
    The environment holds the ground truth and the robot's map; it draws no random numbers
    itself. The generator the planner must be reset with comes from the seed given to
    :meth:`reset`, so the same seed gives the same episode.

    An episode ends after the start view or a step for one of five reasons, checked in this
    order: ``"coverage"`` (the target is reached), ``"max_views"`` (the view budget is spent),
    ``"stalled"`` (``stall_views`` views in a row observed nothing new), and, when the planner
    proposed ``done``, ``"planner_done"`` if no reachable frontier is left
    (:func:`hqcnbv.planners.frontier_clusters.reachable_frontiers`) or ``"gave_up"`` if one is.
    Coverage and ``planner_done`` *terminate* the episode (nothing is left to gain); the view
    budget, a stall and giving up *truncate* it (a limit of the loop or of the planner, not of
    the scene). The number of reachable frontiers when the episode ended is recorded
    (``Episode.frontiers_left``).

    Examples
    --------
    >>> from hqcnbv.world import load_scene
    >>> from hqcnbv.planners import make_planner
    >>> env = ExplorationEnv(load_scene("S2"), max_views=3)
    >>> planner = make_planner("random")
    >>> obs, start = env.reset(seed=0)
    >>> planner.reset(env.context, env.planner_rng)
    >>> while not env.done:
    ...     obs = env.step(planner.plan(obs)).observation
    >>> len(env.episode(planner).views)
    3
    """

    _team_loop: type[ExplorationEnv] | None = None

    def __init_subclass__(cls, *, team: bool = False, **kwargs: Any) -> None:
        # The team loop names itself here, so that this layer-mate needs no import of it.
        super().__init_subclass__(**kwargs)
        if team:
            ExplorationEnv._team_loop = cls

    def __new__(cls, *args: Any, robots: int = 1, **kwargs: Any) -> ExplorationEnv:
        if cls is ExplorationEnv and robots != 1:
            if ExplorationEnv._team_loop is None:
                raise ConfigError("the team loop (hqcnbv.loop.team) is not loaded",
                                  field="robots")
            return object.__new__(ExplorationEnv._team_loop)
        return object.__new__(cls)

    def __init__(
        self,
        scene: Scene,
        *,
        camera: Camera | None = None,
        clearance: float = 0.25,
        coverage_target: float = 0.95,
        max_views: int = DEFAULT_MAX_VIEWS,
        stall_views: int | None = DEFAULT_STALL_VIEWS,
        robots: int = 1,
    ):
        if robots != 1:  # a subclass other than the team loop
            raise ConfigError("a team of robots needs the team loop (ExplorationEnv(..., "
                              "robots=K))", field="robots")
        check_real(coverage_target, "coverage", low=0.0, high=1.0, low_open=True)
        check_count(max_views, "max_views", minimum=1, limit="max_views")
        if stall_views is not None:
            check_count(stall_views, "stall_views", minimum=1, limit="max_views")
        self.scene = scene
        self.camera = camera or Camera()
        self.clearance = clearance
        self.coverage_target = float(coverage_target)
        self.max_views = int(max_views)
        self.stall_views = None if stall_views is None else int(stall_views)
        self.motion = MotionModel(scene.width, scene.height, scene.resolution, clearance)
        self.context = PlanningContext(scene.width, scene.height, scene.resolution, self.camera,
                                       self.motion)
        self._world: World | None = None
        self._rng: np.random.Generator | None = None
        self._seed: int | None = None
        self._pose = scene.start
        self._views: list[View] = []
        self._path_length = 0.0
        self._stalled = 0
        self._terminated_by: str | None = None
        self._frontiers_left: int | None = None
        self._t_start = 0.0

    def reset(self, *, seed: Seed = None) -> tuple[Observation, View]:
        """Start an episode: observe at the scene's start pose.

        Parameters
        ----------
        seed : int or SeedSequence, optional
            Seeds :attr:`planner_rng`; the same seed gives the same episode.

        Returns
        -------
        observation : Observation
            What the planner sees first.
        view : View
            The recorded start view (view 1). The episode may already have ended (see
            :attr:`done`), e.g. with a budget of one view.
        """
        ss, self._seed = seed_sequence(seed)
        self._t_start = time.perf_counter()
        self._rng = np.random.default_rng(ss)
        self._world = world = World(self.scene, self.camera, self.motion)
        self._pose = pose = self.scene.start
        new = world.view(pose)
        start = View(pose.x, pose.y, pose.theta, world.coverage, 0.0, 0.0, False, 0.0, new,
                     ((pose.x, pose.y),))
        self._views = [start]
        self._path_length = 0.0
        self._stalled = 0
        self._frontiers_left = None
        self._terminated_by = self._end_reason()
        if self._terminated_by is not None:
            self._count_frontiers()
        return self.observation(), start

    def step(self, proposal: Proposal, *, plan_time_s: float = 0.0) -> StepResult:
        """Execute a proposal: validate the motion (with the fallback), move, observe, record.

        Parameters
        ----------
        proposal : Proposal
            The planner's next viewpoint and path; ``done`` ends the episode.
        plan_time_s : float
            Wall time the planner took for it [s], recorded in the view.

        Raises
        ------
        ConfigError
            The environment was not reset, or its episode has ended.
        """
        world = self._running_world()
        if proposal.done:
            left = self._count_frontiers()
            label = self._terminated_by = "planner_done" if left == 0 else "gave_up"
            return StepResult(self.observation(), None, terminated=label in TERMINATING,
                              truncated=label in TRUNCATING, terminated_by=label)
        previous = self._views[-1].coverage
        view = self._execute(world, proposal, plan_time_s)
        self._views.append(view)
        reason = self._terminated_by = self._end_reason()
        if reason is not None:
            self._count_frontiers()
        return StepResult(self.observation(), view, terminated=reason in TERMINATING,
                          truncated=reason in TRUNCATING, terminated_by=reason,
                          new_cells=view.new_cells, step_length=view.step_length,
                          coverage_gain=view.coverage - previous)

    def episode(self, planner: Planner) -> Episode:
        """The record of the ended episode, naming ``planner`` and its options.

        Raises
        ------
        ConfigError
            The episode has not ended.
        """
        if self._terminated_by is None:
            raise ConfigError("the episode has not ended; step until done first",
                              field="episode")
        return Episode(
            scene={"name": self.scene.name, "hash": self.scene.geometry_hash},
            planner={"name": planner.name, "options": jsonable(planner.options)},
            seed=self._seed,
            coverage_target=self.coverage_target,
            max_views=self.max_views,
            views=tuple(self._views),
            terminated_by=self._terminated_by,
            frontiers_left=self._frontiers_left,
            settings=self.settings,
            package_version=__version__,
            wall_time_s=time.perf_counter() - self._t_start,
        )

    def observation(self) -> Observation:
        """What the planner sees now: a read-only view of the map, the pose, the view count."""
        return Observation(self.map, self._pose, len(self._views), self.context)

    @property
    def planner_rng(self) -> np.random.Generator:
        """The generator to reset the planner with, seeded by :meth:`reset`."""
        if self._rng is None:
            raise ConfigError("call reset() first", field="planner_rng")
        return self._rng

    @property
    def world(self) -> World:
        """Ground truth, the robot's map and the observed cells (not for planners)."""
        if self._world is None:
            raise ConfigError("call reset() first", field="world")
        return self._world

    @property
    def map(self) -> NDArray[np.int8]:
        """The robot's map ``M``, read-only."""
        ro_map = self.world.map.view()
        ro_map.setflags(write=False)
        return ro_map

    @property
    def pose(self) -> Pose:
        """The robot's current pose."""
        return self._pose

    @property
    def coverage(self) -> float:
        """Coverage after the last view (observed free / all free ground-truth cells)."""
        return self._views[-1].coverage if self._views else 0.0

    @property
    def path_length(self) -> float:
        """Executed path length so far [units]."""
        return self._path_length

    @property
    def views(self) -> tuple[View, ...]:
        """The views recorded so far, the start view first."""
        return tuple(self._views)

    @property
    def n_views(self) -> int:
        """Number of views recorded so far."""
        return len(self._views)

    @property
    def terminated_by(self) -> str | None:
        """Why the episode ended, ``None`` while it runs (or before :meth:`reset`)."""
        return self._terminated_by

    @property
    def done(self) -> bool:
        """The episode has ended."""
        return self._terminated_by is not None

    @property
    def settings(self) -> dict[str, Any]:
        """Camera, motion and loop settings as recorded in the episode."""
        return {
            "camera": self.camera.to_dict(),
            "clearance": self.clearance,
            "stall_views": self.stall_views,
            "resolution": self.scene.resolution,
        }

    def _running_world(self) -> World:
        if self._world is None:
            raise ConfigError("call reset() before step()", field="step")
        if self._terminated_by is not None:
            raise ConfigError(f"the episode has ended ({self._terminated_by}); call reset() "
                              "to start another", field="step")
        return self._world

    def _execute(self, world: World, proposal: Proposal, plan_time_s: float) -> View:
        """Move along the validated proposal, observe at the new viewpoint, record the view."""
        target = Pose(float(proposal.pose[0]), float(proposal.pose[1]), float(proposal.pose[2]))
        execution = self.motion.execute(world.map, self._pose, target, tuple(proposal.via))
        self._pose = pose = execution.pose
        step = execution.length
        self._path_length += step
        new = world.view(pose)
        self._stalled = self._stalled + 1 if new == 0 else 0
        planned = (target.x, target.y, target.theta)
        return View(pose.x, pose.y, pose.theta, world.coverage, self._path_length, step,
                    execution.fallback, plan_time_s, new, execution.path,
                    planned if all(math.isfinite(v) for v in planned) else None,
                    jsonable(dict(proposal.diagnostics)))

    def _count_frontiers(self) -> int:
        """Record and return the reachable frontiers left on the robot's map."""
        left = reachable_frontiers(self.world.map, (self._pose.x, self._pose.y), self.motion,
                                   self.camera)
        self._frontiers_left = left
        return left

    @property
    def frontiers_left(self) -> int | None:
        """Reachable frontiers when the episode ended (``None`` while it runs)."""
        return self._frontiers_left

    def _budget_spent(self) -> int:
        """What counts against ``max_views``: the views recorded (a team loop: its rounds)."""
        return len(self._views)

    def _end_reason(self) -> str | None:
        """Why the episode ends after the last view, ``None`` if it goes on."""
        if self._views[-1].coverage >= self.coverage_target - 1e-12:
            return "coverage"
        if self._budget_spent() >= self.max_views:
            return "max_views"
        if self.stall_views is not None and self._stalled >= self.stall_views:
            return "stalled"
        return None
