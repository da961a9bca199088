"""Messages <-> the package's maps and poses, by the ROS 2 bag loader's rules, so that a pose and
a map survive the round trip bit for bit.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import MapError
from hqcnbv.foundation.limits import Limits
from hqcnbv.foundation.validation import check_real
from hqcnbv.world.grid import FREE, OCCUPIED, UNKNOWN
from hqcnbv.world.mapgrid import resample_occupied
from hqcnbv.world.pose import Pose
from hqcnbv.world.rosbag import (
    DEFAULT_FREE_THRESH,
    DEFAULT_OCCUPIED_THRESH,
    decode_grid,
    grid_states,
    yaw_of,
)
from hqcnbv.world.rosmap import map_to_scene, scene_to_map
from hqcnbv.world.scenemodel import DEFAULT_RESOLUTION

__all__ = ["PlannerMap", "planner_map", "resample_belief", "yaw_to_quaternion", "scene_pose",
           "map_pose", "stamp_ns", "Origin"]

Origin = tuple[float, float, float]
_NUDGES = sorted(itertools.product(range(-3, 4), repeat=2), key=lambda p: abs(p[0]) + abs(p[1]))


@dataclass(frozen=True, eq=False)
class PlannerMap:
    """A map message as the planner sees it.

    Attributes
    ----------
    map : ndarray of int8, shape (n_rows, n_cols)
        -1 unknown, 0 free, 100 occupied, at :attr:`resolution`, row 0 at the bottom.
    resolution : float
        The planner's cell size [m/cell].
    origin : tuple of float
        Map-frame pose of the grid's lower-left corner ``(x, y, yaw)`` [m, m, rad].
    frame_id : str
        The message's frame.
    stamp_ns : int
        The message's header stamp [ns].
    """

    map: NDArray[np.int8] = field(repr=False)
    resolution: float
    origin: Origin
    frame_id: str
    stamp_ns: int

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.map.shape[0]), int(self.map.shape[1]))

    @property
    def width(self) -> float:
        """Extent along x [m], as the map loader rounds it."""
        return round(self.shape[1] * self.resolution, 9)

    @property
    def height(self) -> float:
        """Extent along y [m]."""
        return round(self.shape[0] * self.resolution, 9)

    @property
    def geometry(self) -> tuple[tuple[int, int], float, Origin]:
        """What fixes the planning context: shape, resolution and origin."""
        return (self.shape, self.resolution, self.origin)

    @property
    def known_fraction(self) -> float:
        """Cells known (free or occupied) over all cells: the node's coverage estimate."""
        return float(np.count_nonzero(self.map != UNKNOWN)) / self.map.size


def resample_belief(states: NDArray[np.int8], src_resolution: float,
                    dst_resolution: float) -> NDArray[np.int8]:
    """Resample a three-state map conservatively (occupied, else unknown, else free).

    Parameters
    ----------
    states : ndarray of int8
        ``FREE`` / ``OCCUPIED`` / ``UNKNOWN`` per cell, row 0 at the bottom.
    src_resolution, dst_resolution : float
        Cell sizes [m/cell].

    Examples
    --------
    >>> s = np.array([[0, 0, -1, 0], [0, 0, 0, 100]], dtype=np.int8)
    >>> resample_belief(s, 1.0, 2.0).tolist()
    [[0, 100]]
    """
    occupied = resample_occupied(states == OCCUPIED, src_resolution, dst_resolution)
    not_free = resample_occupied(states != FREE, src_resolution, dst_resolution)
    out = np.where(occupied, OCCUPIED, np.where(not_free, UNKNOWN, FREE))
    return np.ascontiguousarray(out, dtype=np.int8)


def planner_map(msg: Any, *, resolution: float | None = None,
                occupied_thresh: float = DEFAULT_OCCUPIED_THRESH,
                free_thresh: float = DEFAULT_FREE_THRESH,
                limits: Limits | None = None, source: str = "map") -> PlannerMap:
    """Read an ``OccupancyGrid`` message as the planner's map.

    Parameters
    ----------
    msg : nav_msgs/OccupancyGrid
        Any object with the message's fields.
    resolution : float, optional
        The planner's cell size [m/cell]; default 0.25 or the map's own if coarser (the map
        loader's default).
    occupied_thresh, free_thresh : float
        Occupancy thresholds in ``[0, 1]``.
    limits : Limits, optional
        Bounds the message's cells.
    source : str
        The topic to name in errors.

    Raises
    ------
    MapError
        Naming ``source`` and the field at fault (``data``, ``info.resolution``, ...).

    Notes
    -----
    The map arrives as a ``nav_msgs/OccupancyGrid`` and is read by the ROS 2 bag loader's rules
    (:func:`hqcnbv.world.rosbag.decode_grid`, :func:`~hqcnbv.world.rosbag.grid_states`: -1
    unknown, 0..100 by ``map_server``'s thresholds), then resampled to the planner's resolution
    conservatively by the loader's rule (:func:`hqcnbv.world.mapgrid.resample_occupied`: a cell
    is occupied if any map cell in it is, else unknown if any is, else free). Scene coordinates
    start at the grid's origin (:func:`hqcnbv.world.rosmap.map_to_scene`).
    """
    values, map_res, origin = decode_grid(msg, source, limits)
    states = grid_states(values, occupied_thresh=occupied_thresh, free_thresh=free_thresh)
    res = max(map_res, DEFAULT_RESOLUTION) if resolution is None else float(resolution)
    height, width = values.shape
    if res > min(width, height) * map_res + 1e-9:
        raise MapError(f"the planner's resolution {res:g} is coarser than the "
                       f"{width * map_res:g} x {height * map_res:g} m map", source=source,
                       field="info")
    grid = resample_belief(states, map_res, res)
    grid.setflags(write=False)
    return PlannerMap(grid, res, origin, str(msg.header.frame_id), stamp_ns(msg.header.stamp))


def stamp_ns(stamp: Any) -> int:
    """A ``builtin_interfaces/Time`` in nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def yaw_to_quaternion(theta: float) -> tuple[float, float]:
    """``(z, w)`` of the yaw quaternion that :func:`~hqcnbv.world.rosbag.yaw_of` decodes to
    ``theta`` exactly; ``x = y = 0``.

    Notes
    -----
    A heading travels as a quaternion ``(0, 0, sin(theta/2), cos(theta/2))``. About one
    heading in twelve does not decode to the same float, so the components are nudged by at
    most a few units in the last place until :func:`~hqcnbv.world.rosbag.yaw_of` gives
    ``theta`` back exactly: with positions (``float64`` in the messages) and the map
    (integers) the pose survives the round trip bit for bit, and an episode over ROS equals
    the in-process one. A subnormal heading (``|theta|`` below about ``2.2e-308``) is the
    exception: its half angle is not a float, and it decodes to a neighbouring heading.
    """
    z, w = math.sin(theta / 2.0), math.cos(theta / 2.0)

    def nudge(v: float, k: int) -> float:
        for _ in range(abs(k)):
            v = math.nextafter(v, math.inf if k > 0 else -math.inf)
        return v

    for dz, dw in _NUDGES:
        zz, ww = nudge(z, dz), nudge(w, dw)
        if math.atan2(2.0 * ww * zz, ww * ww - zz * zz) == theta:
            return zz, ww
    return z, w  # outside (-pi, pi]: the nearest representable heading is the wrapped one


def scene_pose(position: Any, orientation: Any, grid: PlannerMap, *,
               source: str = "pose") -> Pose:
    """A map-frame ``geometry_msgs/Pose``'s fields in the planner's scene coordinates.

    Raises
    ------
    MapError
        Naming ``source``: a non-finite number, or a position outside the map.
    """
    x, y = float(position.x), float(position.y)
    for name, v in (("x", x), ("y", y)):
        check_real(v, f"position.{name}", source=source, error=MapError)
    theta = yaw_of(orientation, source, field="orientation")
    pose = map_to_scene(Pose(x, y, theta), grid.origin)
    if not (0.0 <= pose.x <= grid.width and 0.0 <= pose.y <= grid.height):
        ox, oy, _ = grid.origin
        raise MapError(f"({x:g}, {y:g}) is outside the map [{ox:g}, {ox + grid.width:g}] x "
                       f"[{oy:g}, {oy + grid.height:g}]", source=source, field="position")
    return pose


def map_pose(pose: Pose, origin: Origin) -> tuple[float, float, float, float]:
    """A scene pose in the map frame as ``(x, y, qz, qw)``."""
    p = scene_to_map(pose, origin)
    z, w = yaw_to_quaternion(p.theta)
    return p.x, p.y, z, w


def polyline(points: Sequence[tuple[float, float]]) -> list[float]:
    """Headings [rad] along a polyline's segments (the last repeats), for path messages."""
    out = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in itertools.pairwise(points)]
    return out + out[-1:] if out else [0.0] * len(points)
