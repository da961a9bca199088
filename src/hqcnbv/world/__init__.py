"""The world: scenes, obstacles, grids and real ROS maps."""

from __future__ import annotations

from hqcnbv.world.geometry import Obstacle, Polygon, Rect, rasterise
from hqcnbv.world.grid import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    cell_centres,
    cell_of,
    coverage,
    known_fraction,
    new_map,
)
from hqcnbv.world.pose import Pose, wrap_angle
from hqcnbv.world.scene import DEFAULT_RESOLUTION, Scene, builtin_scenes, load_scene

__all__ = [
    "DEFAULT_RESOLUTION",
    "FREE",
    "OCCUPIED",
    "UNKNOWN",
    "Obstacle",
    "Polygon",
    "Pose",
    "Rect",
    "Scene",
    "builtin_scenes",
    "cell_centres",
    "cell_of",
    "coverage",
    "known_fraction",
    "load_scene",
    "new_map",
    "rasterise",
    "wrap_angle",
]
