"""A team episode as a rollout: a team planner over the
:class:`~hqcnbv.loop.team.TeamExplorationEnv`."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence

from hqcnbv.errors import ConfigError
from hqcnbv.loop.env import DEFAULT_MAX_VIEWS, DEFAULT_STALL_VIEWS, Seed
from hqcnbv.loop.episode import Episode
from hqcnbv.loop.team import TeamExplorationEnv
from hqcnbv.planners.base import Planner
from hqcnbv.planners.teamplan import TeamPlan, is_team_planner
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene

__all__ = ["explore_team", "rollout_team"]

log = logging.getLogger(__name__)


def explore_team(scene: Scene, planner: Planner, *, robots: int,
                 starts: str | Sequence[Pose] = "scene", coverage_target: float = 0.95,
                 max_views: int = DEFAULT_MAX_VIEWS, seed: Seed = None,
                 camera: Camera | None = None, clearance: float = 0.25,
                 stall_views: int | None = DEFAULT_STALL_VIEWS,
                 callback: Callable[[int, float], None] | None = None) -> Episode:
    """Explore ``scene`` with a team of ``robots`` and a team planner; the episode record.

    Parameters are those of :func:`hqcnbv.loop.explore` and
    :class:`~hqcnbv.loop.team.TeamExplorationEnv` (``max_views`` and ``stall_views`` count
    rounds); ``callback(round, coverage)`` is called after every round.
    """
    env = TeamExplorationEnv(scene, robots=robots, starts=starts, camera=camera,
                             clearance=clearance, coverage_target=coverage_target,
                             max_views=max_views, stall_views=stall_views)
    return rollout_team(env, planner, seed=seed, callback=callback)


def rollout_team(env: TeamExplorationEnv, planner: Planner, *, seed: Seed = None,
                 callback: Callable[[int, float], None] | None = None) -> Episode:
    """Run one team episode of ``planner`` in ``env`` (both reset here), timing each round.

    Raises
    ------
    ConfigError
        ``planner`` is not a team planner (:mod:`hqcnbv.planners.teamplan`).
    """
    if not is_team_planner(planner):
        raise ConfigError(f"planner {planner.name!r} plans one robot; a team needs a team "
                          "planner (independent, coordinated, coordinated-greedy, joint-exact, "
                          "joint-anneal, hqc with formulation team)",
                          field="planner")
    obs, _ = env.reset(seed=seed)
    planner.reset_team(env.context, env.planner_rng, env.n_robots)  # type: ignore[attr-defined]
    if callback:
        callback(0, env.coverage)
    while not env.done:
        t0 = time.perf_counter()
        plan: TeamPlan = planner.plan_team(obs)  # type: ignore[attr-defined]
        result = env.step(plan, plan_time_s=time.perf_counter() - t0)
        if result.view is None:
            log.info("team planner %s reports nothing left to explore", planner.name)
        elif callback:
            callback(env.n_rounds, env.coverage)
        obs = result.observation  # type: ignore[assignment]
    return env.episode(planner)
