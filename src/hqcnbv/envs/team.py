"""A team of ``K`` robots as a PettingZoo ``ParallelEnv`` over the team
loop (:class:`TeamParallelEnv` over :class:`hqcnbv.loop.team.TeamExplorationEnv`); needs
``pettingzoo``."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray
from pettingzoo import ParallelEnv

from hqcnbv.envs.codes import N_CODES, action_to_pose, encode_map, observed_pose
from hqcnbv.foundation.validation import check_real
from hqcnbv.loop.env import TERMINATING
from hqcnbv.loop.team import TeamExplorationEnv
from hqcnbv.planners.base import Proposal
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene, load_scene

__all__ = ["TeamParallelEnv"]

AgentObs = dict[str, NDArray[Any]]


class TeamParallelEnv(ParallelEnv):  # type: ignore[misc]
    """``K`` robots exploring one scene, one PettingZoo step per round.

    Parameters
    ----------
    scene : str or Scene
        A scene name or file (as ``hqcnbv run --scene``), or a :class:`Scene`.
    robots : int
        ``K``.
    starts : {"scene", "random"} or sequence of Pose
        The team's starts (:func:`hqcnbv.loop.team.team_starts`).
    path_cost : float
        Reward per unit of an agent's own move.
    resolution : float, optional
        Grid cell size of a loaded scene [units/cell].
    camera : Camera, optional
    clearance, coverage_target, max_views, stall_views
        As :class:`~hqcnbv.loop.team.TeamExplorationEnv` (``max_views`` counts rounds).

    Notes
    -----
    - Agents ``robot_0 .. robot_{K-1}``, all acting every round (synchronous rounds: one
      :meth:`step` is one round of the team loop, its blocking of close goals included).
    - Observation of each agent: ``{"map": uint8 (n_rows, n_cols), "pose": float64 (3,),
      "poses": float64 (K, 3)}``: the shared map in the codes of :mod:`hqcnbv.envs.codes`,
      the agent's own pose and every robot's, robot 0 first.
    - Action of each agent: ``Box(-1, 1, (3,), float32)``, the normalised target pose of
      :func:`~hqcnbv.envs.codes.action_to_pose` (straight move, the loop's fallback), or a
      :class:`~hqcnbv.planners.base.Proposal`. A live agent without an action stays where
      it is and takes its view there.
    - Reward of each agent: the team's coverage gain of the round minus ``path_cost`` times
      its own executed move (a cooperative reward).
    - The episode ends as the team loop's does (its end reasons, rounds counted as views);
      then every agent is terminated (:data:`~hqcnbv.loop.env.TERMINATING`) or truncated,
      and :attr:`agents` is empty.
    - ``reset(seed=s)`` seeds the loop as ``explore_team(seed=s)`` does; without a seed, the
      next seed is drawn from the environment's own generator. Reset options: ``"starts"``
      (``"scene"``, ``"random"`` or ``K`` poses); other keys are ignored, as PettingZoo's
      API test passes one.
    """

    metadata = {"name": "hqcnbv_team_v0", "render_modes": []}

    def __init__(self, scene: str | Scene = "S4", *, robots: int = 2,
                 starts: str | Sequence[Pose] = "scene", path_cost: float = 0.0,
                 resolution: float | None = None, camera: Camera | None = None,
                 clearance: float = 0.25, coverage_target: float = 0.95,
                 max_views: int = 100, stall_views: int | None = 10):
        check_real(path_cost, "path_cost", low=0.0)
        self.scene = scene if isinstance(scene, Scene) else load_scene(scene,
                                                                       resolution=resolution)
        self.loop = TeamExplorationEnv(self.scene, robots=robots, starts=starts, camera=camera,
                                       clearance=clearance, coverage_target=coverage_target,
                                       max_views=max_views, stall_views=stall_views)
        self.path_cost = float(path_cost)
        self._starts = starts
        self.possible_agents = [f"robot_{i}" for i in range(self.loop.n_robots)]
        self.agents: list[str] = []
        self.render_mode = None
        self._rng = np.random.default_rng()
        self._spaces()

    def observation_space(self, agent: str) -> spaces.Space[Any]:
        """The agent's observation space (the same object at every call)."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space[Any]:
        """The agent's action space (the same object at every call)."""
        return self._action_spaces[agent]

    def _spaces(self) -> None:
        n_rows, n_cols = self.scene.shape
        k = self.loop.n_robots
        low = np.array([0.0, 0.0, -math.pi])
        high = np.array([self.scene.width, self.scene.height, math.pi])
        self._observation_spaces = {a: spaces.Dict({
            "map": spaces.Box(0, N_CODES - 1, shape=(n_rows, n_cols), dtype=np.uint8),
            "pose": spaces.Box(low, high, dtype=np.float64),
            "poses": spaces.Box(np.tile(low, (k, 1)), np.tile(high, (k, 1)), dtype=np.float64),
        }) for a in self.possible_agents}
        self._action_spaces = {a: spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
                               for a in self.possible_agents}

    def reset(self, seed: int | None = None, options: Mapping[str, Any] | None = None
              ) -> tuple[dict[str, AgentObs], dict[str, dict[str, Any]]]:
        """Start an episode: every robot observes at its start (class notes)."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        loop_seed = seed if seed is not None else int(self._rng.integers(0, 2**63))
        if "starts" in (options or {}):
            self._starts = (options or {})["starts"]
            self.loop = TeamExplorationEnv(
                self.scene, robots=self.loop.n_robots, starts=self._starts, camera=self.loop.camera,
                clearance=self.loop.clearance, coverage_target=self.loop.coverage_target,
                max_views=self.loop.max_views, stall_views=self.loop.stall_views)
        self.loop.reset(seed=loop_seed)
        self.agents = list(self.possible_agents)
        return self._observations(), {a: self._info(i, 0.0) for i, a in enumerate(self.agents)}

    def step(self, actions: Mapping[str, Any]) -> tuple[
            dict[str, AgentObs], dict[str, float], dict[str, bool], dict[str, bool],
            dict[str, dict[str, Any]]]:
        """One round: every live agent's action (class notes)."""
        loop = self.loop
        live = list(self.agents)
        if not live:
            return {}, {}, {}, {}, {}
        if loop.done:  # the episode ended with the start views: report it without moving
            gain, moves = 0.0, [0.0] * loop.n_robots
        else:
            before = loop.coverage
            proposals = []
            for i, agent in enumerate(self.possible_agents):
                a = actions.get(agent)
                if isinstance(a, Proposal):
                    proposals.append(a)
                elif a is None:
                    proposals.append(Proposal(loop.poses[i]))
                else:
                    proposals.append(Proposal(action_to_pose(a, self.scene.width,
                                                             self.scene.height)))
            n_rounds = loop.n_rounds
            loop.step(proposals)
            gain = loop.coverage - before
            moves = ([loop.views[v].step_length if v >= 0 else 0.0
                      for v in loop.rounds[-1].views] if loop.n_rounds > n_rounds
                     else [0.0] * loop.n_robots)  # every proposal was done: no round
        ended = loop.done
        terminated = ended and loop.terminated_by in TERMINATING
        obs = self._observations()
        rewards = {a: float(gain - self.path_cost * moves[i]) for i, a in enumerate(live)}
        infos = {a: self._info(i, moves[i]) for i, a in enumerate(live)}
        terms = dict.fromkeys(live, terminated)
        truncs = dict.fromkeys(live, ended and not terminated)
        if ended:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def render(self) -> None:
        """No rendering (``episode.png`` of the team is drawn from the loop's record)."""
        return None

    def close(self) -> None:
        return None

    def _observations(self) -> dict[str, AgentObs]:
        m = encode_map(self.loop.map)
        poses = np.array([observed_pose(p) for p in self.loop.poses], dtype=np.float64)
        return {a: {"map": m, "pose": poses[i].copy(), "poses": poses.copy()}
                for i, a in enumerate(self.possible_agents) if a in self.agents}

    def _info(self, robot: int, move: float) -> dict[str, Any]:
        loop = self.loop
        rounds = loop.rounds
        return {"coverage": loop.coverage, "robot_coverage": loop.robot_coverage()[robot],
                "round": loop.n_rounds, "step_length": move, "makespan": loop.makespan,
                "blocked": bool(rounds) and robot in rounds[-1].blocked,
                "terminated_by": loop.terminated_by}
