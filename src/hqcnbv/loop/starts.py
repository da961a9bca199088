"""Random start poses: one per (scene, seed), shared by every arm; and the starts of a team."""

from __future__ import annotations

import math

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.motion.model import MotionModel
from hqcnbv.sensor.ceiling import reachable_from_start
from hqcnbv.world.pose import Pose
from hqcnbv.world.scenemodel import Scene

__all__ = ["random_start", "random_starts", "scene_starts", "start_generator"]


def start_generator(scene: Scene, master_seed: int, seed_index: int) -> np.random.Generator:
    """The generator of seed ``seed_index``'s start on ``scene`` (:func:`random_start`'s notes)."""
    ss = np.random.SeedSequence(entropy=(int(master_seed), int(scene.geometry_hash, 16)),
                                spawn_key=(int(seed_index),))
    return np.random.default_rng(ss)


def random_start(scene: Scene, *, master_seed: int, seed_index: int,
                 clearance: float = 0.25) -> Pose:
    """The start pose of seed ``seed_index`` on ``scene``.

    Parameters
    ----------
    scene : Scene
    master_seed : int
        The suite's master seed.
    seed_index : int
        The run's seed index.
    clearance : float
        Robot clearance radius [units].

    Returns
    -------
    Pose
        The scene's own start when no cell is reachable from it.

    Notes
    -----
    The start of seed ``i`` on a scene is the centre of a cell drawn uniformly from the standable
    cells reachable from the scene's own start (:func:`hqcnbv.sensor.ceiling.reachable_from_start`:
    the cells the loop's motion rule lets the robot reach), with a heading uniform in
    ``[-pi, pi)``. The generator is ``SeedSequence(entropy=(master_seed, h), spawn_key=(i,))``
    with ``h`` the scene's geometry hash as an integer: it depends on the scene and the seed only,
    never on the planner, so every arm of a seed starts from the same pose, and it is a stream of
    its own (the planners' streams are ``SeedSequence(master_seed, spawn_key=(i,))``).
    """
    return random_starts(scene, 1, master_seed=master_seed, seed_index=seed_index,
                         clearance=clearance)[0]


def random_starts(scene: Scene, n_robots: int, *, master_seed: int, seed_index: int,
                  clearance: float = 0.25, separation: float | None = None,
                  max_draws: int = 10000) -> tuple[Pose, ...]:
    """The starts of a team of ``n_robots``: robot 0's is :func:`random_start`'s.

    Parameters
    ----------
    scene : Scene
    n_robots : int
    master_seed, seed_index : int
        As :func:`random_start`.
    clearance : float
        Robot clearance radius [units].
    separation : float, optional
        Least distance between two starts [units]; default two clearances.
    max_draws : int
        Draws per robot before giving up.

    Raises
    ------
    ConfigError
        No start at least ``separation`` from the others was drawn in ``max_draws`` draws.

    Notes
    -----
    The starts continue :func:`random_start`'s stream: each further robot's is the next draw
    whose cell centre lies at least ``separation`` from every earlier robot's start (rejection,
    at most ``max_draws`` draws per robot).
    """
    motion = MotionModel(scene.width, scene.height, scene.resolution, clearance)
    rows, cols = np.nonzero(reachable_from_start(scene, motion))
    rng = start_generator(scene, master_seed, seed_index)
    if rows.size == 0:
        if n_robots > 1:
            raise ConfigError("no cell is reachable from the scene's start for a team",
                              source=scene.name, field="starts")
        return (scene.start,)
    sep = 2.0 * clearance if separation is None else float(separation)
    res = scene.resolution
    out: list[Pose] = []
    for _ in range(int(n_robots)):
        for _ in range(max_draws):
            k = int(rng.integers(rows.size))
            theta = float(rng.uniform(-math.pi, math.pi))
            pose = Pose((int(cols[k]) + 0.5) * res, (int(rows[k]) + 0.5) * res, theta)
            if all(math.hypot(pose.x - p.x, pose.y - p.y) >= sep for p in out):
                out.append(pose)
                break
        else:
            raise ConfigError(f"no start {sep:g} units from the others in {max_draws} draws",
                              source=scene.name, field="starts")
    return tuple(out)


def scene_starts(scene: Scene, n_robots: int, *, clearance: float = 0.25,
                 separation: float | None = None) -> tuple[Pose, ...]:
    """A team of ``n_robots`` around the scene's start.

    Raises
    ------
    ConfigError
        Fewer than ``n_robots`` reachable cells lie ``separation`` apart.

    Notes
    -----
    Robot 0 stands on the scene's start, each further robot on the centre of the reachable
    cell nearest to it (ties: row-major order) that lies at least ``separation`` from every
    earlier robot, all with the start's heading; deterministic, and robot 0's start is the
    scene's for any ``K``.
    """
    start = scene.start
    if n_robots == 1:
        return (start,)
    motion = MotionModel(scene.width, scene.height, scene.resolution, clearance)
    rows, cols = np.nonzero(reachable_from_start(scene, motion))
    res = scene.resolution
    xs, ys = (cols + 0.5) * res, (rows + 0.5) * res
    order = np.argsort(np.hypot(xs - start.x, ys - start.y), kind="stable")
    sep = 2.0 * clearance if separation is None else float(separation)
    out = [start]
    for k in order:
        if len(out) == n_robots:
            break
        x, y = float(xs[k]), float(ys[k])
        if all(math.hypot(x - p.x, y - p.y) >= sep for p in out):
            out.append(Pose(x, y, start.theta))
    if len(out) < n_robots:
        raise ConfigError(f"only {len(out)} reachable places {sep:g} units apart for "
                          f"{n_robots} robots", source=scene.name, field="starts")
    return tuple(out)
