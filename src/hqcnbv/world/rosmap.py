"""Real occupancy maps in the ROS ``map_server`` format (a YAML file naming an image), read and
turned into a :class:`Scene` by the rules of ``map_server`` and Nav2 ``map_io``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import MapError
from hqcnbv.foundation.limits import Limits
from hqcnbv.foundation.validation import check_positive, check_real
from hqcnbv.foundation.yamlio import load_yaml_file
from hqcnbv.world.grid import FREE, OCCUPIED, UNKNOWN
from hqcnbv.world.mapgrid import largest_clearance_start, resample_occupied, resampled_shape
from hqcnbv.world.mapimage import read_image, read_pgm
from hqcnbv.world.pose import Pose, wrap_angle
from hqcnbv.world.scenemodel import DEFAULT_RESOLUTION, Scene, check_grid_cells

__all__ = [
    "RosMap",
    "MAP_KEYS",
    "read_pgm",
    "read_ros_map",
    "classify",
    "resample_occupied",
    "largest_clearance_start",
    "map_to_scene",
    "scene_to_map",
    "load_ros_map",
    "occupancy_scene",
]

log = logging.getLogger(__name__)

MAP_KEYS: frozenset[str] = frozenset(
    {"image", "mode", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"})
_REQUIRED = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
_MODES = ("trinary", "scale")
_EPS = 1e-9  # [m] tolerance of the resolution-versus-extent check


@dataclass(frozen=True, eq=False)
class RosMap:
    """A parsed ROS map.

    Attributes
    ----------
    yaml_path : Path
        The map's YAML file.
    image_path : Path
        The occupancy image.
    resolution : float
        Pixel size [m/pixel].
    origin : tuple of float
        Map-frame pose of the lower-left pixel's corner ``(x, y, yaw)`` [m, m, rad].
    negate : bool
        Whether white means occupied.
    occupied_thresh, free_thresh : float
        Occupancy probability thresholds, in ``[0, 1]``.
    mode : str
        ``"trinary"`` or ``"scale"``.
    maxval : int
        The image's maximum pixel value.
    pixels : ndarray of int, shape (n_rows, n_cols)
        Pixel values, row 0 at the **bottom** (already flipped).
    states : ndarray of int8, shape (n_rows, n_cols)
        ``FREE`` / ``OCCUPIED`` / ``UNKNOWN`` per pixel, row 0 at the bottom.
    """

    yaml_path: Path
    image_path: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str
    maxval: int
    pixels: NDArray[np.int64] = field(repr=False)
    states: NDArray[np.int8] = field(repr=False)

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_rows, n_cols)`` of the image [pixels]."""
        return (int(self.pixels.shape[0]), int(self.pixels.shape[1]))

    @property
    def occupied(self) -> NDArray[np.bool_]:
        """Ground truth at the map's resolution: occupied or unknown pixels are ``True``."""
        return np.asarray(self.states != FREE)


# --------------------------------------------------------------------------- YAML


def _num(d: dict[str, Any], key: str, src: str, *, lo: float | None = None,
         positive: bool = False) -> float:
    v = d[key]
    check_real(v, key, low=0.0 if positive else (-math.inf if lo is None else lo),
               low_open=positive, source=src, error=MapError)
    return float(v)


def classify(pixels: NDArray[Any], maxval: int, *, negate: bool, occupied_thresh: float,
             free_thresh: float, mode: str = "trinary",
             transparent: NDArray[np.bool_] | None = None) -> NDArray[np.int8]:
    """Per-pixel ``FREE`` / ``OCCUPIED`` / ``UNKNOWN`` by the ``map_server`` rules.

    Parameters
    ----------
    pixels : ndarray of int
        Pixel values in ``[0, maxval]``.
    maxval : int
        The image's maximum value.
    negate : bool
        ``p = x / maxval`` if true, else ``p = (maxval - x) / maxval``.
    occupied_thresh, free_thresh : float
        ``p > occupied_thresh`` is occupied, ``p < free_thresh`` free.
    mode : str
        ``"trinary"`` or ``"scale"`` (in-between and transparent pixels are unknown).
    transparent : ndarray of bool, optional
        Pixels whose alpha is below 255 (used in ``scale`` mode only, as in ROS).

    Examples
    --------
    >>> classify(np.array([[0, 205, 254]]), 255, negate=False, occupied_thresh=0.65,
    ...          free_thresh=0.196).tolist()
    [[100, -1, 0]]
    """
    x = np.asarray(pixels, dtype=np.float64)
    p = x / maxval if negate else (maxval - x) / maxval
    out = np.full(x.shape, UNKNOWN, dtype=np.int8)
    out[p > occupied_thresh] = OCCUPIED
    out[p < free_thresh] = FREE
    if mode == "scale" and transparent is not None:
        out[transparent] = UNKNOWN
    return out


def read_ros_map(yaml_path: str | Path, *, limits: Limits | None = None) -> RosMap:
    """Read and validate a ROS map (YAML + image).

    Parameters
    ----------
    yaml_path : str or Path
        The map's YAML file.
    limits : Limits, optional
        File size, YAML and image pixel limits; default
        :data:`~hqcnbv.foundation.limits.DEFAULT_LIMITS`.

    Raises
    ------
    MapError
        Naming the file (the YAML or the image) and the field at fault.

    Notes
    -----
    The format (ROS ``map_server`` and Nav2 ``map_io``):

    - ``image``: the occupancy image, relative to the YAML file (or absolute), read by
      :func:`hqcnbv.world.mapimage.read_image` (PGM natively, any other format with Pillow).
    - ``resolution`` [m/pixel], ``origin: [x, y, yaw]`` the pose of the lower-left pixel's
      corner in the map frame [m, m, rad], ``negate`` (0/1), ``occupied_thresh`` and
      ``free_thresh`` (required, as in ``map_server``), ``mode`` (optional, default ``trinary``).
    - A pixel value ``x`` (``0..maxval``) reads as ``p = (maxval - x) / maxval`` when ``negate`` is
      0 and ``p = x / maxval`` when it is 1; ``p > occupied_thresh`` is occupied,
      ``p < free_thresh`` is free, anything else unknown (``trinary``; in ``scale`` mode the
      in-between values, partial occupancies in ROS, are unknown too). ``raw`` mode is rejected.
    - Image row 0 is the top of the map; it is flipped so that our row 0 is the bottom.

    Each limit is checked before the allocation it bounds: the YAML file's size and content, the
    image's pixel count (from its header) and, in :func:`occupancy_scene`, the grid's cells.
    """
    ypath = Path(yaml_path)
    src = str(ypath)
    d = load_yaml_file(ypath, limits=limits, error=MapError)
    if not isinstance(d, dict):
        raise MapError("a map file must be a mapping", source=src)
    d = {str(k): v for k, v in d.items()}
    unknown = sorted(set(d) - MAP_KEYS)
    if unknown:
        known = ", ".join(sorted(MAP_KEYS))
        raise MapError(f"unknown key(s) {', '.join(unknown)} (known: {known})", source=src,
                       field=unknown[0])
    for key in _REQUIRED:
        if key not in d:
            raise MapError("missing", source=src, field=key)
    if not isinstance(d["image"], str) or not d["image"].strip():
        raise MapError("expected a file name", source=src, field="image")
    resolution = _num(d, "resolution", src, positive=True)
    origin = d["origin"]
    if not isinstance(origin, list) or len(origin) != 3:
        raise MapError("expected [x, y, yaw]", source=src, field="origin")
    for i, v in enumerate(origin):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise MapError(f"expected a finite number, got {v!r}", source=src,
                           field=f"origin[{i}]")
    negate = d["negate"]
    if negate not in (0, 1) or (not isinstance(negate, bool | int)):
        raise MapError(f"expected 0 or 1, got {negate!r}", source=src, field="negate")
    occ = _num(d, "occupied_thresh", src)
    free = _num(d, "free_thresh", src)
    for key, v in (("occupied_thresh", occ), ("free_thresh", free)):
        check_real(v, key, low=0.0, high=1.0, source=src, error=MapError)
    if free > occ:
        raise MapError(f"free_thresh {free} is above occupied_thresh {occ}", source=src,
                       field="free_thresh")
    mode = d.get("mode", "trinary")
    if mode == "raw":
        raise MapError("mode 'raw' is not supported: raw pixel values carry no free/occupied "
                       "thresholds (use trinary or scale)", source=src, field="mode")
    if mode not in _MODES:
        raise MapError(f"unknown mode {mode!r} (use trinary or scale)", source=src, field="mode")
    ipath = Path(d["image"])
    if not ipath.is_absolute():
        ipath = ypath.parent / ipath
    if not ipath.is_file():
        raise MapError(f"image {str(ipath)!r} does not exist", source=src, field="image")
    pixels, maxval, transparent = read_image(ipath, limits=limits)
    states = classify(pixels, maxval, negate=bool(negate), occupied_thresh=occ,
                      free_thresh=free, mode=str(mode), transparent=transparent)
    pixels = np.ascontiguousarray(pixels[::-1])
    states = np.ascontiguousarray(states[::-1])
    return RosMap(ypath, ipath, resolution, (float(origin[0]), float(origin[1]),
                                             float(origin[2])), bool(negate), occ, free,
                  str(mode), maxval, pixels, states)


def map_to_scene(pose: Pose, origin: tuple[float, float, float]) -> Pose:
    """A map-frame pose in scene coordinates: ``R(-yaw) (p - origin)``, ``theta - yaw``."""
    ox, oy, yaw = origin
    dx, dy = pose.x - ox, pose.y - oy
    c, s = math.cos(yaw), math.sin(yaw)
    return Pose(c * dx + s * dy, -s * dx + c * dy, wrap_angle(pose.theta - yaw)
                if yaw else pose.theta)


def scene_to_map(pose: Pose, origin: tuple[float, float, float]) -> Pose:
    """The inverse of :func:`map_to_scene`."""
    ox, oy, yaw = origin
    c, s = math.cos(yaw), math.sin(yaw)
    return Pose(ox + c * pose.x - s * pose.y, oy + s * pose.x + c * pose.y,
                wrap_angle(pose.theta + yaw) if yaw else pose.theta)


def load_ros_map(yaml_path: str | Path, *, resolution: float | None = None,
                 start: Pose | None = None, limits: Limits | None = None) -> Scene:
    """Load a ROS ``map_server`` map as a :class:`Scene` (the format: :func:`read_ros_map`;
    the conventions: :func:`occupancy_scene`).

    Parameters
    ----------
    yaml_path : str or Path
        The map's YAML file.
    resolution : float, optional
        Grid cell size [m/cell]; default the scene default (0.25) or the map's own if that is
        coarser. A value coarser than the map's resamples conservatively (any occupied or
        unknown pixel makes its cell occupied). At a map's own 0.05 m the 8-unit camera range
        spans 160 cells and a view costs about a second, hence the default.
    start : Pose, optional
        Start pose in the **map frame** [m, m, rad]; default the free cell with the largest
        clearance.
    limits : Limits, optional
        File, image pixel and grid cell limits; default
        :data:`~hqcnbv.foundation.limits.DEFAULT_LIMITS`.

    Returns
    -------
    Scene
        ``raster`` = ground truth (unknown = occupied), ``obstacles=()``, name = the file stem,
        ``source`` = the YAML path; the description records the origin.

    Raises
    ------
    MapError
        Naming the file and field at fault.

    Examples
    --------
    >>> s = load_ros_map("tests/data/maps/depot.yaml", resolution=0.25)  # doctest: +SKIP
    >>> s.shape  # doctest: +SKIP
    (62, 121)
    """
    rmap = read_ros_map(yaml_path, limits=limits)
    label = (f"ROS map {rmap.image_path.name}: {rmap.shape[1]} x {rmap.shape[0]} px at "
             f"{rmap.resolution:g} m/px, mode {rmap.mode}")
    return occupancy_scene(rmap.states, rmap.resolution, rmap.origin, name=Path(yaml_path).stem,
                           source=str(yaml_path), label=label, resolution=resolution,
                           start=start, limits=limits)


def occupancy_scene(states: NDArray[np.int8], map_resolution: float,
                    origin: tuple[float, float, float], *, name: str, source: str, label: str,
                    data_field: str = "image", resolution: float | None = None,
                    start: Pose | None = None, limits: Limits | None = None) -> Scene:
    """A :class:`Scene` from a real map's per-cell states (the rules are in Notes).

    Shared by the ``map_server`` loader (:func:`load_ros_map`) and the ROS 2 bag loader.

    Parameters
    ----------
    states : ndarray of int8, shape (n_rows, n_cols)
        ``FREE`` / ``OCCUPIED`` / ``UNKNOWN`` per map cell, row 0 at the bottom.
    map_resolution : float
        The map's cell size [m/cell].
    origin : tuple of float
        Map-frame pose of the lower-left cell's corner ``(x, y, yaw)`` [m, m, rad].
    name, source : str
        The scene's name and the file to name in errors.
    label : str
        The description's head, e.g. ``"ROS map depot.pgm: 604 x 307 px at 0.05 m/px"``.
    data_field : str
        The field to name when the map has no free cell.
    resolution, start, limits
        As in :func:`load_ros_map`.

    Raises
    ------
    MapError
        Naming ``source`` and the field at fault.

    Notes
    -----
    The loader's conventions (recorded in the scene description):

    - One scene unit is one metre. The scene's area ``[0, W] x [0, H]`` is the image's extent:
      scene ``(0, 0)`` is the map-frame ``origin``; with a non-zero yaw the scene axes are the
      image's axes (a map-frame pose is rotated by ``-yaw`` after subtracting the origin).
    - Unknown pixels count as occupied in the ground truth (outside the building).
    - With ``resolution=R`` different from the map's own, the grid is resampled: a cell is
      occupied if any map pixel overlapping its interior is occupied or unknown (conservative).
      If the image extent is not a whole number of cells, the last row/column of cells is padded
      with occupied space (outside the image is unknown).
    - ``start`` is given in the **map frame** (the frame of ``origin``), like a ROS pose; without
      one the start is the free cell centre with the largest clearance (Euclidean distance
      transform of the free space, the area border counting as an obstacle), ties broken by the
      distance to the area centre, then by row, then by column; heading 0.
    """
    src = source
    occupied = np.asarray(states != FREE)
    shape = (int(occupied.shape[0]), int(occupied.shape[1]))
    res = max(map_resolution, DEFAULT_RESOLUTION)
    if resolution is not None:
        check_positive(resolution, "resolution", source=src, error=MapError)
        res = float(resolution)
    ext_w = shape[1] * map_resolution
    ext_h = shape[0] * map_resolution
    if res > min(ext_w, ext_h) + _EPS:
        raise MapError(f"{res} is larger than the map ({ext_w:g} x {ext_h:g})", source=src,
                       field="resolution")
    n_r, n_c = resampled_shape(shape, map_resolution, res)
    check_grid_cells(n_c, n_r, limits=limits, error=MapError, source=src, field="resolution",
                     what=f"the {ext_w:g} x {ext_h:g} m map at resolution {res:g}")
    grid = resample_occupied(occupied, map_resolution, res)
    n_rows, n_cols = grid.shape
    width, height = round(n_cols * res, 9), round(n_rows * res, 9)
    if start is None:
        try:
            pose = largest_clearance_start(grid, res)
        except MapError as exc:
            raise MapError(exc.message, source=src, field=data_field) from None
        how = "largest clearance"
    else:
        pose = map_to_scene(Pose(float(start[0]), float(start[1]), float(start[2])),
                            origin)
        how = "given"
        if not all(math.isfinite(v) for v in pose):
            raise MapError("expected finite numbers", source=src, field="start")
        if not (0.0 <= pose.x <= width and 0.0 <= pose.y <= height):
            ox, oy, _ = origin
            # the start in full: rounded, a start just outside would look inside
            raise MapError(f"start ({float(start[0])!r}, {float(start[1])!r}) (map frame) is "
                           "outside the map "
                           f"[{ox:g}, {ox + width:g}] x [{oy:g}, {oy + height:g}]",
                           source=src, field="start")
        row = min(n_rows - 1, int(math.floor(pose.y / res)))
        col = min(n_cols - 1, int(math.floor(pose.x / res)))
        if grid[row, col]:
            raise MapError(f"start ({float(start[0])!r}, {float(start[1])!r}) (map frame) is in "
                           "an occupied or unknown cell", source=src, field="start")
    ox, oy, yaw = origin
    n_px = states.size
    frac_free = float(np.count_nonzero(states == FREE)) / n_px
    frac_unknown = float(np.count_nonzero(states == UNKNOWN)) / n_px
    desc = (f"{label}, {100 * frac_free:.1f} % free, "
            f"{100 * frac_unknown:.1f} % unknown (counted as occupied); grid {n_cols} x "
            f"{n_rows} cells at {res:g} m/cell; scene (0, 0) = map frame ({ox:g}, {oy:g}), "
            f"yaw {yaw:g} rad; start {how}")
    log.info("loaded %s", desc)
    grid.setflags(write=False)
    return Scene(name=name, width=width, height=height, start=pose,
                 obstacles=(), resolution=res, description=desc, raster=grid, source=src)
