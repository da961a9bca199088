"""The scene model: a bounded 2D area (its border is a wall: nothing outside ``[0, W] x [0, H]``
exists), its obstacles, a grid resolution bounded by ``Limits.max_cells`` before anything is
allocated, a start pose, and the validation of a scene mapping (as read from YAML).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError, SceneError
from hqcnbv.foundation.limits import DEFAULT_LIMITS, Limits
from hqcnbv.foundation.validation import check_positive, check_real
from hqcnbv.world.geometry import Obstacle, obstacle_from_dict, rasterise
from hqcnbv.world.pose import Pose

__all__ = ["Scene", "scene_from_dict", "check_grid_cells", "DEFAULT_RESOLUTION"]

DEFAULT_RESOLUTION = 0.25
_KEYS = {"name", "description", "size", "resolution", "start", "obstacles"}


@dataclass(frozen=True, eq=False)
class Scene:
    """A bounded area ``[0, width] x [0, height]`` [units] with obstacles.

    Parameters
    ----------
    name : str
        Scene name, e.g. ``"S1"``.
    width, height : float
        Size of the area [units].
    start : Pose
        Start pose ``(x, y, theta)`` [units, units, rad].
    obstacles : tuple of Rect or Polygon
        Obstacles [units].
    resolution : float
        Grid cell size [units/cell].
    description : str
        Free text.
    raster : ndarray of bool, optional
        Ground-truth occupancy given directly (real maps); overrides ``obstacles``.
    source : str, optional
        The file the scene came from.
    """

    name: str
    width: float
    height: float
    start: Pose
    obstacles: tuple[Obstacle, ...] = ()
    resolution: float = DEFAULT_RESOLUTION
    description: str = ""
    raster: NDArray[np.bool_] | None = field(default=None, repr=False)
    source: str | None = None

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_rows, n_cols)`` of the grid."""
        if self.raster is not None:
            return (int(self.raster.shape[0]), int(self.raster.shape[1]))
        return (
            int(round(self.height / self.resolution)),
            int(round(self.width / self.resolution)),
        )

    @cached_property
    def occupancy(self) -> NDArray[np.bool_]:
        """Ground-truth occupancy grid, ``True`` = occupied, indexed ``[row, col]`` (read-only)."""
        if self.raster is not None:
            grid = np.array(self.raster, dtype=bool)
        else:
            grid = rasterise(self.obstacles, self.shape, self.resolution)
        grid.setflags(write=False)
        return grid

    @cached_property
    def geometry_hash(self) -> str:
        """SHA-256 (first 16 hex digits) of the geometry: size, resolution, start, grid."""
        h = hashlib.sha256()
        head = {"size": [self.width, self.height], "resolution": self.resolution,
                "start": list(self.start)}
        h.update(json.dumps(head, sort_keys=True).encode())
        h.update(np.packbits(self.occupancy).tobytes())
        return h.hexdigest()[:16]

    @property
    def n_free(self) -> int:
        """Number of free ground-truth cells."""
        return int(np.count_nonzero(~self.occupancy))

    def with_start(self, start: Pose) -> Scene:
        """A copy with another start pose (validated)."""
        s = Scene(self.name, self.width, self.height, start, self.obstacles, self.resolution,
                  self.description, self.raster, self.source)
        _check_start(s, source=self.source)
        return s

    def to_dict(self) -> dict[str, Any]:
        """The scene as its YAML mapping (real-map rasters are not included)."""
        return {
            "name": self.name,
            "description": self.description,
            "size": [self.width, self.height],
            "resolution": self.resolution,
            "start": list(self.start),
            "obstacles": [ob.to_dict() for ob in self.obstacles],
        }

    @classmethod
    def from_dict(cls, d: Any, *, source: str | None = None,
                  limits: Limits | None = None) -> Scene:
        """Build and validate a scene from its YAML mapping."""
        return scene_from_dict(d, source=source, limits=limits)


def check_grid_cells(n_cols: float, n_rows: float, *, what: str, limits: Limits | None,
                     error: type[ConfigError] = SceneError, source: str | None = None,
                     field: str | None = None) -> None:
    """Raise ``error`` unless an ``n_cols x n_rows`` grid fits ``Limits.max_cells``.

    Parameters
    ----------
    n_cols, n_rows : float
        Grid size [cells], rounded to the nearest integer (floats, so that an absurd size,
        even an infinite one, is reported rather than overflowed).
    what : str
        How the grid came about, e.g. ``"20 x 20 [units] at resolution 0.25"``.
    limits : Limits, optional
        Default :data:`~hqcnbv.foundation.limits.DEFAULT_LIMITS`.
    error, source, field
        The error to raise and what it names.
    """
    lim = DEFAULT_LIMITS if limits is None else limits
    n_cols, n_rows = (float(round(v)) if math.isfinite(v) else v for v in (n_cols, n_rows))
    cells = n_cols * n_rows
    if not cells <= lim.max_cells:
        raise error(f"{what} is {n_cols:.6g} x {n_rows:.6g} = {cells:.6g} cells, above the "
                    f"limit of {lim.max_cells} cells (Limits.max_cells)", source=source,
                    field=field)


def _check_start(scene: Scene, *, source: str | None) -> None:
    x, y, _ = scene.start
    if not (0.0 <= x <= scene.width and 0.0 <= y <= scene.height):
        raise SceneError(f"start ({x}, {y}) is outside the area "
                         f"[0, {scene.width}] x [0, {scene.height}]", source=source, field="start")
    n_rows, n_cols = scene.shape
    row = min(n_rows - 1, int(math.floor(y / scene.resolution)))
    col = min(n_cols - 1, int(math.floor(x / scene.resolution)))
    inside = bool(scene.occupancy[row, col]) or any(ob.contains(x, y) for ob in scene.obstacles)
    if inside:
        raise SceneError(f"start ({x}, {y}) is inside an obstacle", source=source, field="start")


def scene_from_dict(d: Any, *, source: str | None = None,
                    limits: Limits | None = None) -> Scene:
    """Validate a scene mapping (as read from YAML) and build the :class:`Scene`.

    Parameters
    ----------
    d : dict
        The mapping (keys as in ``docs/scenes.md``).
    source : str, optional
        The file to name in errors.
    limits : Limits, optional
        ``max_cells`` bounds the grid; default
        :data:`~hqcnbv.foundation.limits.DEFAULT_LIMITS`.

    Raises
    ------
    SceneError
        Naming ``source`` and the field at fault.
    """
    if not isinstance(d, dict):
        raise SceneError("a scene file must be a mapping", source=source)
    unknown = sorted(set(map(str, d)) - _KEYS)
    if unknown:
        raise SceneError(f"unknown key(s) {', '.join(unknown)}", source=source, field=unknown[0])
    for key in ("size", "start"):
        if key not in d:
            raise SceneError("missing", source=source, field=key)
    name = d.get("name", Path(source).stem if source else "scene")
    if not isinstance(name, str | int):
        raise SceneError("expected a string", source=source, field="name")
    size = d["size"]
    if not isinstance(size, list) or len(size) != 2:
        raise SceneError("expected [W, H]", source=source, field="size")
    width = check_positive(size[0], "size[0]", source=source, error=SceneError)
    height = check_positive(size[1], "size[1]", source=source, error=SceneError)
    res = check_positive(d.get("resolution", DEFAULT_RESOLUTION), "resolution", source=source,
                         error=SceneError)
    if res > min(width, height):
        raise SceneError("larger than the area", source=source, field="resolution")
    check_grid_cells(width / res, height / res, limits=limits, source=source,
                     field="size", what=f"{width:g} x {height:g} [units] at resolution {res:g}")
    start = d["start"]
    if not isinstance(start, list) or len(start) != 3:
        raise SceneError("expected [x, y, theta]", source=source, field="start")
    pose = Pose(*(check_real(v, f"start[{i}]", source=source, error=SceneError)
                  for i, v in enumerate(start)))
    raw_obs = d.get("obstacles") or []
    if not isinstance(raw_obs, list):
        raise SceneError("expected a list", source=source, field="obstacles")
    obstacles = []
    for i, ob in enumerate(raw_obs):
        f = f"obstacles[{i}]"
        o = obstacle_from_dict(ob, source=source, field=f)
        xmin, ymin, xmax, ymax = o.bounds()
        tol = 1e-9
        if xmin < -tol or ymin < -tol or xmax > width + tol or ymax > height + tol:
            raise SceneError(f"outside the area [0, {width}] x [0, {height}]", source=source,
                             field=f)
        obstacles.append(o)
    desc = d.get("description", "")
    scene = Scene(str(name), width, height, pose, tuple(obstacles), res,
                  str(desc) if desc is not None else "", None, source)
    _check_start(scene, source=source)
    return scene
