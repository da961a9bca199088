"""Any registered planner as a policy of the Gymnasium environment."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.envs.codes import decode_map, pose_to_action
from hqcnbv.errors import ConfigError
from hqcnbv.planners.base import Observation, Planner, PlanningContext, Proposal, make_planner
from hqcnbv.world.pose import Pose

__all__ = ["PlannerPolicy"]


class PlannerPolicy:
    """A planner acting on ``hqcnbv/Explore-v0``.

    Parameters
    ----------
    planner : Planner or str
        A planner, or a registered planner's name.
    options : mapping, optional
        The planner's options (with a name only).

    Notes
    -----
    The policy turns the environment's observation back into the planner's
    :class:`~hqcnbv.planners.base.Observation` (the map decoded cell for cell, the pose as
    observed) and returns the planner's :class:`~hqcnbv.planners.base.Proposal`, which the
    environment accepts as an action and executes as ``explore()`` does, waypoints included. So
    the same seed gives the episode of ``hqcnbv run``. :meth:`action` gives the same target as a
    normalised ``Box`` action instead (e.g. as labels for imitation learning); it drops the
    waypoints, so the robot then moves in a straight line.

    Examples
    --------
    >>> from hqcnbv.envs.env import ExplorationGymEnv
    >>> env = ExplorationGymEnv("S2", max_views=4)
    >>> policy = PlannerPolicy("frontier")
    >>> obs, info = env.reset(seed=0)
    >>> policy.reset(env)
    >>> done = False
    >>> while not done:
    ...     obs, reward, terminated, truncated, info = env.step(policy(obs, info))
    ...     done = terminated or truncated
    >>> info["views"]
    4
    """

    def __init__(self, planner: Planner | str, options: Mapping[str, Any] | None = None):
        if isinstance(planner, str):
            self.planner: Planner = make_planner(planner, dict(options or {}))
        elif options is not None:
            raise ConfigError("options apply to a planner given by name", field="options")
        else:
            self.planner = planner
        self._context: PlanningContext | None = None
        self._views = 0

    @property
    def name(self) -> str:
        """The planner's registry name."""
        return self.planner.name

    def reset(self, env: Any) -> None:
        """Reset the planner for the episode ``env`` has just started.

        Parameters
        ----------
        env : gymnasium.Env
            An ``hqcnbv/Explore-v0`` environment (wrapped or not), after ``env.reset()``.
        """
        base = getattr(env, "unwrapped", env)
        if not hasattr(base, "context") or not hasattr(base, "planner_rng"):
            raise ConfigError(f"expected an hqcnbv/Explore-v0 environment, got {env!r}",
                              field="env")
        self._context = base.context
        self.planner.reset(base.context, base.planner_rng)
        self._views = 1

    def observation(self, obs: Mapping[str, Any],
                    info: Mapping[str, Any] | None = None) -> Observation:
        """The planner's view of an environment observation.

        The view count comes from ``info["views"]`` if given, else from the number of calls
        since :meth:`reset` (one step per call).
        """
        if self._context is None:
            raise ConfigError("call reset(env) after env.reset() first", field="policy")
        m = decode_map(obs["map"])
        m.setflags(write=False)
        x, y, theta = (float(v) for v in np.asarray(obs["pose"], dtype=np.float64))
        views = int(info["views"]) if info is not None and "views" in info else self._views
        return Observation(m, Pose(x, y, theta), views, self._context)

    def __call__(self, obs: Mapping[str, Any],
                 info: Mapping[str, Any] | None = None) -> Proposal:
        """The planner's proposal for ``obs``: an action the environment executes as is."""
        proposal = self.planner.plan(self.observation(obs, info))
        self._views += 1
        return proposal

    def action(self, obs: Mapping[str, Any],
               info: Mapping[str, Any] | None = None) -> NDArray[np.float32]:
        """The planner's target for ``obs`` as a normalised ``Box`` action (no waypoints; a
        ``done`` proposal becomes the current pose)."""
        proposal = self(obs, info)
        assert self._context is not None
        pose = proposal.pose
        if proposal.done:
            x, y, theta = (float(v) for v in np.asarray(obs["pose"], dtype=np.float64))
            pose = Pose(x, y, theta)
        return pose_to_action(pose, self._context.width, self._context.height)
