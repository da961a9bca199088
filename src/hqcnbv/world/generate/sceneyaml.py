"""Write a scene as an ordinary scene YAML file (the schema of :mod:`hqcnbv.world.scenemodel`),
one obstacle a line, so that ``load_scene(path)`` gives back the same geometry, hash for hash.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import write_text_atomic
from hqcnbv.world.geometry import Rect
from hqcnbv.world.scenemodel import Scene

__all__ = ["scene_yaml", "write_scene_yaml"]


def _num(v: float) -> str:
    v = float(v)
    if not math.isfinite(v):
        raise ConfigError(f"cannot write the non-finite number {v!r}", field="scene")
    return repr(v + 0.0)  # + 0.0: no "-0.0"


def _list(values: list[float] | tuple[float, ...]) -> str:
    return "[" + ", ".join(_num(v) for v in values) + "]"


def scene_yaml(scene: Scene) -> str:
    """The scene file text of ``scene`` (an obstacle scene; a real map's raster has none).

    Raises
    ------
    ConfigError
        If the scene is a raster (a ROS map), which has no obstacles to write.

    Notes
    -----
    Numbers are written with Python's ``repr`` (the shortest text that reads back as the same
    float) and strings as JSON strings (valid YAML double-quoted scalars), so ``load_scene(path)``
    gives back the same geometry, hash for hash.
    """
    if scene.raster is not None:
        raise ConfigError("a raster scene (a ROS map) has no obstacles to write",
                          source=scene.source, field="scene")
    lines = [f"name: {json.dumps(scene.name)}",
             f"description: {json.dumps(scene.description)}",
             f"size: {_list((scene.width, scene.height))}",
             f"resolution: {_num(scene.resolution)}",
             f"start: {_list(tuple(scene.start))}"]
    if not scene.obstacles:
        lines.append("obstacles: []")
    else:
        lines.append("obstacles:")
        for ob in scene.obstacles:
            if isinstance(ob, Rect):
                lines.append(f"  - rect: {_list(ob.bounds())}")
            else:
                pts = ", ".join(_list(p) for p in ob.points)
                lines.append(f"  - polygon: [{pts}]")
    return "\n".join(lines) + "\n"


def write_scene_yaml(scene: Scene, path: str | Path) -> None:
    """Write :func:`scene_yaml` of ``scene`` to ``path`` atomically."""
    write_text_atomic(path, scene_yaml(scene))
