"""``hqcnbv/Explore-v0``: camera next-best-view exploration as a Gymnasium environment, a thin
layer over :class:`hqcnbv.loop.env.ExplorationEnv` whose motion rules, classical fallback,
exact line of sight, coverage and end rules are the ones of ``hqcnbv run``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from hqcnbv.envs.codes import N_CODES, action_to_pose, encode_map, observed_pose
from hqcnbv.envs.options import RENDER_MODES, ExploreOptions
from hqcnbv.envs.render import FrameRenderer, HumanWindow
from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import jsonable
from hqcnbv.foundation.validation import check_choice, check_vector
from hqcnbv.foundation.version import __version__
from hqcnbv.loop.env import TERMINATING, TRUNCATING, ExplorationEnv
from hqcnbv.loop.episode import Episode, View
from hqcnbv.planners.base import Planner, PlanningContext, Proposal
from hqcnbv.planners.geometry import has_frontier, traversable_mask
from hqcnbv.world.grid import FREE, OCCUPIED
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene, load_scene

__all__ = ["ExplorationGymEnv", "END_TERMINATING", "END_TRUNCATING"]

END_TERMINATING: tuple[str, ...] = (*TERMINATING, "no_frontier")
"""End reasons that terminate an episode of the environment."""
END_TRUNCATING: tuple[str, ...] = TRUNCATING
"""End reasons that truncate it."""

ObsType = dict[str, NDArray[Any]]
ActType = NDArray[np.floating[Any]] | Proposal


class ExplorationGymEnv(gym.Env[ObsType, ActType]):
    """Explore a scene view by view (the spaces and the rules are in Notes).

    Parameters
    ----------
    scene : str, Path or Scene
        A built-in scene name (``"S1"``..``"S4"``), a scene YAML, a ROS ``map_server`` YAML,
        a ROS 2 bag (``.mcap``, ``.db3`` or a rosbag2 folder), or a :class:`Scene`.
    render_mode : str, optional
        ``"rgb_array"`` or ``"human"``.
    resolution : float, optional
        Grid cell size [units/cell] for a loaded scene (as ``hqcnbv run --resolution``).
    start : tuple of float, optional
        Start pose ``(x, y, theta)``; for a ROS map or bag in the map frame (as ``--start``).
    topic : str, optional
        The ``nav_msgs/OccupancyGrid`` topic of a bag (default ``/map``).
    time : float, optional
        Bag time [s] from the bag's start: the last map message at or before it (default:
        the last message).
    **options
        :class:`~hqcnbv.envs.options.ExploreOptions` fields: ``fov``, ``range``,
        ``clearance``, ``coverage_target``, ``max_views``, ``stall_views``, ``path_cost``,
        ``random_start``.

    Attributes
    ----------
    scene : Scene
    options : ExploreOptions
    loop : ExplorationEnv
        The loop the environment drives (the ground truth is in it; a policy sees only the
        observation).

    Notes
    -----
    - Observation: ``{"map": uint8 (n_rows, n_cols), "pose": float64 (3,)}``. The map codes are
      0 unknown, 1 free, 2 occupied (:mod:`hqcnbv.envs.codes`), row 0 at the bottom. The pose is
      ``(x [units], y [units], theta [rad])`` in ``[0, W] x [0, H] x [-pi, pi]``.
    - Action: ``Box(-1, 1, (3,), float32)``, the normalised target pose (:mod:`hqcnbv.envs.codes`);
      the robot moves along the straight segment to it, with the loop's fallback. A
      :class:`~hqcnbv.planners.base.Proposal` is accepted as an action too (a pose, waypoints,
      or ``done``), passed to the loop unchanged: that is how a planner acts
      (:class:`hqcnbv.envs.policy.PlannerPolicy`).
    - Reward: ``coverage_gain - path_cost * step_length`` (:class:`ExploreOptions`).
    - ``terminated``: the coverage target is reached, the map has no frontier cell left
      (:func:`hqcnbv.planners.geometry.has_frontier`: no known free cell borders an unknown
      one), or a proposal said ``done``. ``truncated``: the view budget is spent, or
      ``stall_views`` views in a row observed nothing new. ``info["terminated_by"]`` names the
      reason.
    - An episode that ends with the start view (a budget of one view, the target reached or no
      frontier at once) reports it at the first :meth:`ExplorationGymEnv.step`, which then does not
      move. Stepping after the end is an error until :meth:`ExplorationGymEnv.reset`.
    - Seeding: ``reset(seed=s)`` seeds the planner generator exactly as ``explore(seed=s)``
      does (``np.random.SeedSequence(s)``), so a planner acting through the environment gives
      the episode of ``hqcnbv run --seed s``. The environment's own draws (``random_start``, and
      the seeds of later ``reset()`` calls without a seed) come from a generator seeded from
      :attr:`np_random`, so they are independent of the planner's.

    Importing :mod:`hqcnbv.envs` registers it: ``gym.make("hqcnbv/Explore-v0", scene="S1",
    render_mode="rgb_array")``.

    Examples
    --------
    >>> env = ExplorationGymEnv("S2", max_views=3)
    >>> obs, info = env.reset(seed=0)
    >>> obs["map"].shape, info["views"]
    ((80, 80), 1)
    >>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    >>> info["views"]
    2
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4}

    def __init__(self, scene: str | Path | Scene = "S1", *, render_mode: str | None = None,
                 resolution: float | None = None, start: Sequence[float] | None = None,
                 topic: str | None = None, time: float | None = None, **options: Any):
        if render_mode is not None:
            check_choice(render_mode, "render_mode", RENDER_MODES)
        self.render_mode = render_mode
        self.options = ExploreOptions.from_dict(options, source="ExplorationGymEnv")
        self.scene = _scene(scene, resolution=resolution, start=start, topic=topic, time=time)
        self.loop = self._make_loop(self.scene)
        n_rows, n_cols = self.scene.shape
        w, h = self.scene.width, self.scene.height
        self.observation_space = spaces.Dict({  # type: ignore[assignment]
            "map": spaces.Box(0, N_CODES - 1, shape=(n_rows, n_cols), dtype=np.uint8),
            "pose": spaces.Box(np.array([0.0, 0.0, -math.pi]), np.array([w, h, math.pi]),
                               dtype=np.float64),
        })
        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        self._reason: str | None = None
        self._seed: int | None = None
        self._signalled = True
        self._standable: NDArray[np.bool_] | None = None
        self._frames: FrameRenderer | None = None
        self._window: HumanWindow | None = None

    # ------------------------------------------------------------------ Gymnasium API

    def reset(self, *, seed: int | None = None,
              options: Mapping[str, Any] | None = None) -> tuple[ObsType, dict[str, Any]]:
        """Start an episode: observe at the start pose.

        Parameters
        ----------
        seed : int, optional
            Seeds :attr:`np_random` and the planner generator (:attr:`planner_rng`).
        options : mapping, optional
            ``{"start": (x, y, theta)}``: this episode's start pose in scene coordinates
            [units, units, rad] (it overrides ``random_start``).
        """
        super().reset(seed=seed)
        env_rng = np.random.default_rng(int(self.np_random.integers(0, 2**63)))
        loop_seed = seed if seed is not None else int(env_rng.integers(0, 2**63))
        start = self._episode_start(options, env_rng)
        if start != self.loop.scene.start:
            self.loop = self._make_loop(
                self.scene if start == self.scene.start else self.scene.with_start(start))
        _, view = self.loop.reset(seed=loop_seed)
        self._seed = loop_seed
        self._reason = self._end_reason(self.loop.terminated_by)
        self._signalled = False
        if self.render_mode == "human":
            self._show()
        return self._observation(), self._info(view, 0.0)

    def step(self, action: ActType) -> tuple[ObsType, float, bool, bool, dict[str, Any]]:
        """Move to the action's target (the loop's motion rules and fallback), observe there.

        Parameters
        ----------
        action : ndarray of shape (3,) or Proposal
            A normalised target pose in ``[-1, 1]^3`` (clipped into it), or a planner's
            proposal (pose, waypoints, ``done``), executed as ``explore()`` executes it.

        Raises
        ------
        ConfigError
            Before :meth:`reset`, after the end of the episode, or for an action that is not
            three finite numbers.
        """
        if self._signalled:
            raise ConfigError("the episode has ended or not started; call reset()",
                              field="step")
        if self._reason is None:
            proposal = action if isinstance(action, Proposal) else Proposal(
                action_to_pose(action, self.scene.width, self.scene.height))
            result = self.loop.step(proposal)
            self._reason = self._end_reason(result.terminated_by)
            view, reward = result.view, result.coverage_gain - (
                self.options.path_cost * result.step_length)
        else:  # the episode ended with the start view: report it without moving
            view, reward = None, 0.0
        terminated = self._reason in END_TERMINATING
        truncated = self._reason in END_TRUNCATING
        self._signalled = terminated or truncated
        if self.render_mode == "human":
            self._show()
        return self._observation(), float(reward), terminated, truncated, self._info(view,
                                                                                   reward)

    def render(self) -> NDArray[np.uint8] | None:
        """``"rgb_array"``: the state as an RGB ``uint8`` image ``(h, w, 3)``; ``"human"``:
        draw it in the window (also done by every reset and step); no mode: ``None``."""
        if self.render_mode == "rgb_array":
            if self._frames is None:
                self._frames = FrameRenderer(self.scene)
            return self._frames.frame(self.episode(), self.loop.world)
        if self.render_mode == "human":
            self._show()
        return None

    def close(self) -> None:
        """Close the window of ``"human"`` rendering and drop the frame renderer."""
        if self._window is not None:
            self._window.close()
            self._window = None
        self._frames = None

    # ------------------------------------------------------------------ planner access

    @property
    def context(self) -> PlanningContext:
        """The static facts a planner is reset with."""
        return self.loop.context

    @property
    def planner_rng(self) -> np.random.Generator:
        """The planner generator of this episode (seeded by :meth:`reset`)."""
        return self.loop.planner_rng

    @property
    def terminated_by(self) -> str | None:
        """Why the episode ended (``"coverage"``, ``"no_frontier"``, ``"planner_done"``,
        ``"max_views"``, ``"stalled"``), ``None`` while it runs."""
        return self._reason

    def episode(self, planner: Planner | str = "agent") -> Episode:
        """The record of the episode so far, in the form of ``hqcnbv run``'s ``episode.json``.

        Parameters
        ----------
        planner : Planner or str
            Who acted: a planner (its name and options are recorded) or a name.

        Notes
        -----
        ``terminated_by`` is the environment's reason (``"running"`` while it runs);
        ``plan_time_s`` is 0, the environment does not time its caller.
        """
        name, opts = ((planner, {}) if isinstance(planner, str)
                      else (planner.name, jsonable(planner.options)))
        loop = self.loop
        return Episode(scene={"name": loop.scene.name, "hash": loop.scene.geometry_hash},
                       planner={"name": name, "options": opts}, seed=self._seed,
                       coverage_target=loop.coverage_target, max_views=loop.max_views,
                       views=loop.views, terminated_by=self._reason or "running",
                       settings=loop.settings, package_version=__version__)

    # ------------------------------------------------------------------ steps

    def _make_loop(self, scene: Scene) -> ExplorationEnv:
        o = self.options
        return ExplorationEnv(scene, camera=o.camera, clearance=o.clearance,
                              coverage_target=o.coverage_target, max_views=o.max_views,
                              stall_views=o.stall_views)

    def _episode_start(self, options: Mapping[str, Any] | None,
                       rng: np.random.Generator) -> Pose:
        """This episode's start: ``options["start"]``, a random one, or the scene's."""
        opts = dict(options or {})
        unknown = sorted(set(opts) - {"start"})
        if unknown:
            raise ConfigError(f"unknown reset option(s) {', '.join(unknown)} (known: start)",
                              source="reset", field=unknown[0])
        if "start" in opts:
            pose = Pose(*check_vector(opts["start"], "start", 3, source="reset"))
            self.scene.with_start(pose)  # validates: inside the area, not in an obstacle
            return pose
        if self.options.random_start:
            return self._random_start(rng)
        return self.scene.start

    def _random_start(self, rng: np.random.Generator) -> Pose:
        """A uniform cell where the robot may stand in the ground truth, a uniform heading."""
        if self._standable is None:
            truth = np.where(self.scene.occupancy, OCCUPIED, FREE).astype(np.int8)
            self._standable = traversable_mask(truth, self.loop.motion)
        rows, cols = np.nonzero(self._standable)
        if rows.size == 0:
            raise ConfigError("no cell of the scene has room for the robot's clearance",
                              source=self.scene.name, field="random_start")
        i = int(rng.integers(rows.size))
        res = self.scene.resolution
        return Pose(float((cols[i] + 0.5) * res), float((rows[i] + 0.5) * res),
                    float(rng.uniform(-math.pi, math.pi)))

    def _end_reason(self, loop_reason: str | None) -> str | None:
        """The loop's end reason, or ``"no_frontier"`` if nothing is left to observe."""
        if loop_reason in TERMINATING:
            return loop_reason
        if not has_frontier(self.loop.map):
            return "no_frontier"
        return loop_reason

    def _observation(self) -> ObsType:
        return {"map": encode_map(self.loop.map), "pose": observed_pose(self.loop.pose)}

    def _info(self, view: View | None, reward: float) -> dict[str, Any]:
        loop = self.loop
        return {
            "coverage": loop.coverage,
            "path_length": loop.path_length,
            "step_length": 0.0 if view is None else view.step_length,
            "fallback": False if view is None else view.fallback,
            "new_cells": 0 if view is None else view.new_cells,
            "views": loop.n_views,
            "view": None if view is None else jsonable(view),
            "terminated_by": self._reason,
            "is_success": loop.coverage >= loop.coverage_target - 1e-12,
        }

    def _show(self) -> None:
        if self._window is None:
            self._window = HumanWindow(self.scene, fps=float(self.metadata["render_fps"]))
        self._window.show(self.episode(), self.loop.world)


def _scene(scene: str | Path | Scene, *, resolution: float | None,
           start: Sequence[float] | None, topic: str | None, time: float | None) -> Scene:
    """The scene object, loaded like ``hqcnbv run --scene`` unless one is given."""
    pose = None
    if start is not None:
        pose = Pose(*check_vector(start, "start", 3))
    if isinstance(scene, Scene):
        if resolution is not None or topic is not None or time is not None:
            raise ConfigError("resolution, topic and time apply to a scene loaded by name "
                              "or file, not to a Scene object", field="scene")
        return scene if pose is None else scene.with_start(pose)
    return load_scene(scene, resolution=resolution, start=pose, topic=topic, time=time)
