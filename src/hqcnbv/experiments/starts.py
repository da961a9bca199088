"""Random start poses: one per (scene, seed), shared by every arm."""

from __future__ import annotations

import math

import numpy as np

from hqcnbv.motion.model import MotionModel
from hqcnbv.sensor.ceiling import reachable_from_start
from hqcnbv.world.pose import Pose
from hqcnbv.world.scenemodel import Scene

__all__ = ["random_start", "start_generator"]


def start_generator(scene: Scene, master_seed: int, seed_index: int) -> np.random.Generator:
    """The generator of seed ``seed_index``'s start on ``scene`` (see :func:`random_start`)."""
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
    motion = MotionModel(scene.width, scene.height, scene.resolution, clearance)
    rows, cols = np.nonzero(reachable_from_start(scene, motion))
    rng = start_generator(scene, master_seed, seed_index)
    if rows.size == 0:
        return scene.start
    k = int(rng.integers(rows.size))
    theta = float(rng.uniform(-math.pi, math.pi))
    res = scene.resolution
    return Pose((int(cols[k]) + 0.5) * res, (int(rows[k]) + 0.5) * res, theta)
