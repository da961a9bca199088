"""The exploration loop of the paper's Algorithm 1."""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from hqcnbv import __version__
from hqcnbv.errors import ConfigError
from hqcnbv.loop.episode import Episode, View, jsonable
from hqcnbv.loop.world import World
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.base import Observation, Planner, PlanningContext
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene

__all__ = ["explore", "replay", "DEFAULT_MAX_VIEWS", "DEFAULT_STALL_VIEWS"]

log = logging.getLogger(__name__)

DEFAULT_MAX_VIEWS = 100
DEFAULT_STALL_VIEWS = 10

Seed = int | np.random.SeedSequence | None


def _seed_sequence(seed: Seed) -> tuple[np.random.SeedSequence, int | None]:
    if isinstance(seed, np.random.SeedSequence):
        ent = seed.entropy
        return seed, ent if isinstance(ent, int) else None
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise ConfigError(f"must be a non-negative integer, got {seed!r}", field="seed")
    return np.random.SeedSequence(seed), seed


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
    if not (isinstance(coverage_target, int | float) and 0.0 < coverage_target <= 1.0):
        raise ConfigError(f"must be in (0, 1], got {coverage_target!r}", field="coverage")
    if isinstance(max_views, bool) or not isinstance(max_views, int) or max_views < 1:
        raise ConfigError(f"must be a positive integer, got {max_views!r}", field="max_views")
    if stall_views is not None and (not isinstance(stall_views, int) or stall_views < 1):
        raise ConfigError(f"must be a positive integer, got {stall_views!r}", field="stall_views")
    camera = camera or Camera()
    motion = MotionModel(scene.width, scene.height, scene.resolution, clearance)
    context = PlanningContext(scene.width, scene.height, scene.resolution, camera, motion)
    ss, seed_value = _seed_sequence(seed)
    t_start = time.perf_counter()
    planner.reset(context, np.random.default_rng(ss))

    world = World(scene, camera, motion)
    pose = scene.start
    new = world.view(pose)
    views = [View(pose.x, pose.y, pose.theta, world.coverage, 0.0, 0.0, False, 0.0, new,
                  ((pose.x, pose.y),))]
    if callback:
        callback(1, views[0])
    total = 0.0
    stalled = 0
    terminated = "max_views"
    while True:
        if views[-1].coverage >= coverage_target - 1e-12:
            terminated = "coverage"
            break
        if len(views) >= max_views:
            terminated = "max_views"
            break
        if stall_views is not None and stalled >= stall_views:
            terminated = "stalled"
            break
        ro_map = world.map.view()
        ro_map.setflags(write=False)
        obs = Observation(ro_map, pose, len(views), context)
        t0 = time.perf_counter()
        proposal = planner.plan(obs)
        plan_time = time.perf_counter() - t0
        if proposal.done:
            terminated = "planner_done"
            log.info("planner %s reports nothing left to explore", planner.name)
            break
        target = Pose(float(proposal.pose[0]), float(proposal.pose[1]), float(proposal.pose[2]))
        execution = motion.execute(world.map, pose, target, tuple(proposal.via))
        pose = execution.pose
        step = execution.length
        total += step
        new = world.view(pose)
        stalled = stalled + 1 if new == 0 else 0
        planned = (target.x, target.y, target.theta)
        view = View(pose.x, pose.y, pose.theta, world.coverage, total, step,
                    execution.fallback, plan_time, new, execution.path,
                    planned if all(math.isfinite(v) for v in planned) else None,
                    jsonable(dict(proposal.diagnostics)))
        views.append(view)
        if callback:
            callback(len(views), view)
    settings: dict[str, Any] = {
        "camera": camera.to_dict(),
        "clearance": clearance,
        "stall_views": stall_views,
        "resolution": scene.resolution,
    }
    return Episode(
        scene={"name": scene.name, "hash": scene.geometry_hash},
        planner={"name": planner.name, "options": jsonable(planner.options)},
        seed=seed_value,
        coverage_target=float(coverage_target),
        max_views=max_views,
        views=tuple(views),
        terminated_by=terminated,
        settings=settings,
        package_version=__version__,
        wall_time_s=time.perf_counter() - t_start,
    )


def replay(scene: Scene, episode: Episode, *, camera: Camera | None = None,
           clearance: float | None = None) -> list[World]:
    """Re-observe an episode's views; the world after each view (for rendering).

    The sensor is deterministic, so the maps are those the run saw.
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
