"""Scene generator: office floors (``rooms``), mazes (``maze``) and cluttered halls
(``clutter``), each connected for the robot's clearance, written as ordinary scene files.

>>> from hqcnbv.world.generate import generate_scene
>>> generate_scene("rooms", 7, size=(12.0, 10.0)).name
'rooms-7'

The kinds are in :mod:`~hqcnbv.world.generate.rooms`, :mod:`~hqcnbv.world.generate.maze` and
:mod:`~hqcnbv.world.generate.clutter`; the connectivity rules in
:mod:`~hqcnbv.world.generate.reach`; the repair in :mod:`~hqcnbv.world.generate.core`; the
scene file writer in :mod:`~hqcnbv.world.generate.sceneyaml`. The coverage ceiling (what the
camera can see from where the robot can go) needs the sensor:
:func:`hqcnbv.sensor.ceiling.coverage_ceiling`.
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
