"""Scenes by name or file: the built-in scenes (``S1``..``S4``), scene YAML files (see
``docs/scenes.md``), ROS maps (:mod:`hqcnbv.world.rosmap`) and ROS 2 bags
(:mod:`hqcnbv.world.rosbag`); the model itself is :mod:`hqcnbv.world.scenemodel`, whose names
this module also exports.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from hqcnbv.errors import SceneError, UnknownNameError
from hqcnbv.foundation.limits import Limits
from hqcnbv.foundation.yamlio import load_yaml_file
from hqcnbv.world.pose import Pose
from hqcnbv.world.rosbag import is_bag, load_bag_map
from hqcnbv.world.rosmap import load_ros_map
from hqcnbv.world.scenemodel import DEFAULT_RESOLUTION, Scene, check_grid_cells, scene_from_dict

__all__ = ["Scene", "load_scene", "builtin_scenes", "scene_from_dict", "check_grid_cells",
           "DEFAULT_RESOLUTION"]


def builtin_scenes() -> list[str]:
    """Names of the built-in scenes, e.g. ``['S1', 'S2', 'S3', 'S4']``."""
    folder = resources.files("hqcnbv.world") / "scenes"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_scene(name_or_path: str | Path, *, resolution: float | None = None,
               start: Pose | None = None, limits: Limits | None = None,
               topic: str | None = None, time: float | None = None) -> Scene:
    """Load a built-in scene by name (``"S1"``, case-insensitive), a scene YAML, a ROS map or
    a ROS 2 bag.

    A YAML file with an ``image`` key is read as a ROS ``map_server`` map; a ``.mcap`` or
    ``.db3`` file or a folder holding ``metadata.yaml`` as a ROS 2 bag.

    Parameters
    ----------
    name_or_path : str or Path
        Built-in name or path to a ``.yaml`` file.
    resolution : float, optional
        Override the grid resolution [units/cell].
    start : Pose, optional
        Override the start pose.
    topic : str, optional
        ROS 2 bags only: the ``nav_msgs/OccupancyGrid`` topic (default ``/map``).
    time : float, optional
        ROS 2 bags only: bag time [s] after the bag's start; the last map message at or
        before it is read (default: the topic's last message).
    limits : Limits, optional
        Grid, file and YAML limits; default
        :data:`~hqcnbv.foundation.limits.DEFAULT_LIMITS`. Raise ``max_cells`` to load a
        bigger grid knowingly, e.g. ``limits=Limits(max_cells=10**8)``.

    Raises
    ------
    SceneError, MapError
        Naming the file and field at fault, any limit exceeded included; ``topic`` or
        ``time`` given for a scene that is not a bag.
    UnknownNameError
        No built-in scene or file of that name.

    Notes
    -----
    Built-in names are case-insensitive. Files are read with
    :func:`hqcnbv.foundation.yamlio.load_yaml_file` (duplicate keys and aliases are errors,
    ``1e9`` is a number).

    Examples
    --------
    >>> load_scene("s2").shape
    (80, 80)
    """
    text = str(name_or_path)
    if is_bag(text):
        return load_bag_map(text, topic=topic, time=time, resolution=resolution, start=start,
                            limits=limits)
    for key, value in (("topic", topic), ("time", time)):
        if value is not None:
            raise SceneError("applies only to a ROS 2 bag (.mcap, .db3 or a rosbag2 folder)",
                             source=text, field=key)
    names = {n.lower(): n for n in builtin_scenes()}
    if text.lower() in names and not Path(text).exists():
        path = Path(str(resources.files("hqcnbv.world") / "scenes" / f"{names[text.lower()]}.yaml"))
        data = load_yaml_file(path, limits=limits, error=SceneError)
        src = names[text.lower()]
    else:
        path = Path(text)
        if not path.exists():
            raise UnknownNameError(
                f"no built-in scene or file named {text!r} (built-in: {', '.join(names.values())})",
                source="scene")
        data = load_yaml_file(path, limits=limits, error=SceneError)
        src = str(path)
        if isinstance(data, dict) and "image" in data:
            return load_ros_map(path, resolution=resolution, start=start, limits=limits)
    if resolution is not None:
        if not isinstance(data, dict):
            raise SceneError("a scene file must be a mapping", source=src)
        data = dict(data, resolution=resolution)
    scene = scene_from_dict(data, source=src, limits=limits)
    if start is not None:
        scene = scene.with_start(start)
    return scene
