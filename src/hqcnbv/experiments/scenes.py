"""Scene references of the experiment table: built-in names, generated scenes (``gen:KIND:SEED``),
shipped maps (``map:NAME``), each a string that is part of the run hash.
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path

from hqcnbv.errors import SceneError
from hqcnbv.world.scene import Scene, load_scene

__all__ = [
    "GEN_PREFIX",
    "MAP_PREFIX",
    "MAPS_ENV",
    "generated_ref",
    "map_ref",
    "parse_generated",
    "map_dirs",
    "resolve_scene",
    "scene_label",
]

GEN_PREFIX = "gen:"
MAP_PREFIX = "map:"
#: Environment variable naming a directory of ROS maps for ``map:`` references.
MAPS_ENV = "HQCNBV_MAPS"


def generated_ref(kind: str, seed: int, size: tuple[float, float] | None = None) -> str:
    """The reference of a generated scene, e.g. ``"gen:rooms:1000003"``."""
    tail = "" if size is None else f":{size[0]:g}x{size[1]:g}"
    return f"{GEN_PREFIX}{kind}:{int(seed)}{tail}"


def map_ref(name: str) -> str:
    """The reference of a shipped real map, e.g. ``"map:depot"``."""
    return f"{MAP_PREFIX}{name}"


def parse_generated(ref: str) -> tuple[str, int, tuple[float, float] | None]:
    """``(kind, seed, size)`` of a ``gen:`` reference.

    Raises
    ------
    SceneError
        Malformed reference.
    """
    parts = ref[len(GEN_PREFIX):].split(":")
    try:
        if len(parts) not in (2, 3):
            raise ValueError
        kind, seed = parts[0], int(parts[1])
        size = None
        if len(parts) == 3:
            w, h = (float(v) for v in parts[2].lower().split("x"))
            size = (w, h)
    except ValueError:
        raise SceneError(f"expected gen:KIND:SEED or gen:KIND:SEED:WxH, got {ref!r}",
                         source="scene") from None
    return kind, seed, size


def map_dirs() -> list[Path]:
    """Where ``map:`` references are looked up, in order."""
    dirs = []
    env = os.environ.get(MAPS_ENV)
    if env:
        dirs.append(Path(env))
    # src/hqcnbv/experiments/scenes.py -> the checkout's root is three levels above hqcnbv
    dirs.append(Path(__file__).resolve().parents[3] / "tests" / "data" / "maps")
    dirs.append(Path.cwd() / "tests" / "data" / "maps")
    return dirs


def _map_path(name: str) -> Path:
    for d in map_dirs():
        p = d / f"{name}.yaml"
        if p.is_file():
            return p
    raise SceneError(f"no map {name}.yaml in {', '.join(str(d) for d in map_dirs())} (the "
                     f"real maps ship with the source tree; set {MAPS_ENV} to their folder)",
                     source=f"{MAP_PREFIX}{name}")


@lru_cache(maxsize=64)
def resolve_scene(ref: str, resolution: float | None = None) -> Scene:
    """The scene a reference names.

    Parameters
    ----------
    ref : str
        A scene reference.
    resolution : float, optional
        Grid resolution override [units/cell].

    Raises
    ------
    SceneError, UnknownNameError
        An unknown or malformed reference, or a scene that does not load.

    Notes
    -----
    A task names its scene by a *reference* (a string, part of the run hash):

    - a built-in name (``"S1"``), a scene YAML or a ROS map path: :func:`hqcnbv.world.load_scene`;
    - ``"gen:KIND:SEED"`` or ``"gen:KIND:SEED:WxH"``: the scene
      :func:`hqcnbv.world.generate.generate_scene` draws for ``KIND`` (``rooms``, ``maze``,
      ``clutter``) and ``SEED``, of size ``W x H`` units (default the generator's, 20 x 20); the
      suite's resolution override, if any, is the generator's resolution;
    - ``"map:NAME"``: the real ROS map ``NAME.yaml`` shipped with the source tree in
      ``tests/data/maps/`` (``depot``, ``tb3_sandbox``), looked up in the directory named by the
      environment variable :data:`MAPS_ENV`, then in the source checkout the package runs from,
      then under the working directory.

    Resolved scenes are cached per process (generation and map loading are deterministic).
    """
    if ref.startswith(GEN_PREFIX):
        from hqcnbv.world.generate import generate_scene

        kind, seed, size = parse_generated(ref)
        kwargs: dict[str, object] = {}
        if size is not None:
            kwargs["size"] = size
        if resolution is not None:
            kwargs["resolution"] = resolution
        return generate_scene(kind, seed, **kwargs)  # type: ignore[arg-type]
    if ref.startswith(MAP_PREFIX):
        return load_scene(_map_path(ref[len(MAP_PREFIX):]), resolution=resolution)
    return load_scene(ref, resolution=resolution)


def scene_label(ref: str) -> str:
    """A short label of a reference for tables: ``"rooms-1000003"``, ``"depot"``, ``"S1"``."""
    if ref.startswith(GEN_PREFIX):
        kind, seed, size = parse_generated(ref)
        return f"{kind}-{seed}" + ("" if size is None else f" ({size[0]:g}x{size[1]:g})")
    if ref.startswith(MAP_PREFIX):
        return ref[len(MAP_PREFIX):]
    return ref
