"""The state of an exploration: ground truth, the robot's map and what the camera has seen."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import MotionModel
from hqcnbv.sensor.camera import Camera, observe
from hqcnbv.world.grid import FREE, OCCUPIED, coverage, new_map
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene

__all__ = ["World"]


class World:
    """Ground truth plus the robot's knowledge, updated by views.

    Parameters
    ----------
    scene : Scene
        The scene (its ground truth stays here, never reaching a planner).
    camera : Camera
        The robot's camera.
    motion : MotionModel
        Motion rules (its clearance gives the robot's footprint).

    Attributes
    ----------
    map : ndarray of int8
        The robot's map ``M``.
    observed : ndarray of bool
        Cells the camera has observed (coverage counts only these).
    """

    def __init__(self, scene: Scene, camera: Camera, motion: MotionModel):
        self.scene = scene
        self.camera = camera
        self.motion = motion
        self.map: NDArray[np.int8] = new_map(scene.shape)
        self.observed: NDArray[np.bool_] = np.zeros(scene.shape, dtype=bool)

    def view(self, pose: Pose, *, seen: NDArray[np.bool_] | None = None) -> int:
        """Observe from ``pose`` and know the robot's own footprint; return new observed cells.

        ``seen``, if given, is a mask of the map's shape where this view's observed cells are
        set (one robot's own observed cells in a team). The footprint
        (:meth:`MotionModel.footprint`: what the standing rule checks at the position) becomes
        known in ``M`` because the robot stands there; it does not count towards coverage.
        """
        rows, cols = observe(self.scene.occupancy, self.map, pose, self.camera,
                             self.scene.resolution)
        before = int(np.count_nonzero(self.observed))
        self.observed[rows, cols] = True
        if seen is not None:
            seen[rows, cols] = True
        fr, fc = self.motion.footprint((pose.x, pose.y))
        unknown = self.map[fr, fc] == -1
        fr, fc = fr[unknown], fc[unknown]
        self.map[fr, fc] = np.where(self.scene.occupancy[fr, fc], OCCUPIED, FREE).astype(np.int8)
        return int(np.count_nonzero(self.observed)) - before

    @property
    def coverage(self) -> float:
        """Observed free cells over all free ground-truth cells."""
        return coverage(self.observed, self.scene.occupancy)
