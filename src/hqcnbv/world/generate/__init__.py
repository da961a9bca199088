"""Scene generator: office floors (``rooms``), mazes (``maze``) and cluttered halls
(``clutter``), each connected for the robot's clearance, written as ordinary scene files
(``generate_scene("rooms", 7, size=(12.0, 10.0)).name == "rooms-7"``).
"""

from __future__ import annotations

from hqcnbv.world.generate.core import KINDS, GeneratedScene, generate, generate_scene
from hqcnbv.world.generate.reach import reach_defects, reachable_cells, standable_cells
from hqcnbv.world.generate.sceneyaml import scene_yaml, write_scene_yaml

__all__ = [
    "KINDS",
    "GeneratedScene",
    "generate",
    "generate_scene",
    "reach_defects",
    "reachable_cells",
    "standable_cells",
    "scene_yaml",
    "write_scene_yaml",
]
