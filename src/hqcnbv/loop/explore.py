"""The exploration loop of the paper's Algorithm 1: a rollout of a planner over the
:class:`~hqcnbv.loop.env.ExplorationEnv`, and the replay of a recorded episode."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

from hqcnbv.loop.env import DEFAULT_MAX_VIEWS, DEFAULT_STALL_VIEWS, ExplorationEnv, Seed
from hqcnbv.loop.episode import Episode, View
from hqcnbv.loop.world import World
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.base import Planner
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene

__all__ = ["explore", "rollout", "replay", "DEFAULT_MAX_VIEWS", "DEFAULT_STALL_VIEWS"]

log = logging.getLogger(__name__)


def explore(
    scene: Scene,
    planner: Planner,
    *,
    coverage_target: float = 0.95,
    max_views: int = DEFAULT_MAX_VIEWS,
    seed: Seed = None,
    camera: Camera | None = None,
    clearance: float = 0.25,
    stall_views: int | None = DEFAULT_STALL_VIEWS,
    callback: Callable[[int, View], None] | None = None,
) -> Episode:
    """Explore ``scene`` with ``planner`` (Algorithm 1) and return the episode record.

    The robot observes at the start pose (view 1), then repeats: the planner proposes a
    viewpoint and path from the map and pose; the loop validates the motion, applies the
    classical fallback if needed, moves, observes at the new viewpoint only, and records the
    step.

    Parameters
    ----------
    scene : Scene
        Where to explore.
    planner : Planner
        Any registered planner (it is reset here).
    coverage_target : float
        Stop once coverage reaches it, in ``(0, 1]``.
    max_views : int
        Stop after this many views (the start view counts).
    seed : int or SeedSequence, optional
        Seeds the planner's generator; the same seed gives the same episode.
    camera : Camera, optional
        Sensor model (default: FOV 2*pi/3, range 8 units).
    clearance : float
        Robot clearance radius [units].
    stall_views : int, optional
        Stop after this many consecutive views that observe nothing new (``None``: never).
    callback : callable, optional
        Called as ``callback(view_number, view)`` after every view (progress bars).

    Examples
    --------
    >>> from hqcnbv.world import load_scene
    >>> from hqcnbv.planners import make_planner
    >>> ep = explore(load_scene("S2"), make_planner("random"), max_views=3, seed=0)
    >>> len(ep.views)
    3
    """
    env = ExplorationEnv(scene, camera=camera, clearance=clearance,
                         coverage_target=coverage_target, max_views=max_views,
                         stall_views=stall_views)
    return rollout(env, planner, seed=seed, callback=callback)


def rollout(
    env: ExplorationEnv,
    planner: Planner,
    *,
    seed: Seed = None,
    callback: Callable[[int, View], None] | None = None,
) -> Episode:
    """Run one episode of ``planner`` in ``env`` and return its record.

    Resets ``env`` with ``seed`` and the planner with the environment's context and
    generator, then steps the planner's proposals, timed, until the episode ends.

    Parameters
    ----------
    env : ExplorationEnv
        The environment (reset here).
    planner : Planner
        The planner (reset here).
    seed : int or SeedSequence, optional
        Seeds the planner's generator.
    callback : callable, optional
        Called as ``callback(view_number, view)`` after every recorded view.
    """
    obs, start = env.reset(seed=seed)
    planner.reset(env.context, env.planner_rng)
    if callback:
        callback(1, start)
    while not env.done:
        t0 = time.perf_counter()
        proposal = planner.plan(obs)
        result = env.step(proposal, plan_time_s=time.perf_counter() - t0)
        if result.view is None:
            log.info("planner %s reports nothing left to explore", planner.name)
        elif callback:
            callback(env.n_views, result.view)
        obs = result.observation
    return env.episode(planner)


def replay(scene: Scene, episode: Episode, *, camera: Camera | None = None,
           clearance: float | None = None) -> list[World]:
    """Re-observe an episode's views; the world after each view (for rendering).

    The sensor is deterministic, so the maps are those the run saw.

    Parameters
    ----------
    scene : Scene
        The episode's scene.
    episode : Episode
        The record to replay.
    camera : Camera, optional
        Sensor model (default: the episode's).
    clearance : float, optional
        Robot clearance radius [units] (default: the episode's).

    Returns
    -------
    list of World
        One snapshot per view, the start view first.
    """
    settings = episode.settings
    if camera is None:
        camera = Camera.from_dict(settings["camera"]) if "camera" in settings else Camera()
    if clearance is None:
        clearance = float(settings.get("clearance", 0.25))
    motion = MotionModel(scene.width, scene.height, scene.resolution, clearance)
    world = World(scene, camera, motion)
    states = []
    for v in episode.views:
        world.view(Pose(v.x, v.y, v.theta))
        snap = World(scene, camera, motion)
        snap.map = world.map.copy()
        snap.observed = world.observed.copy()
        states.append(snap)
    return states
