"""Occupancy maps from ROS 2 bags: a ``nav_msgs/msg/OccupancyGrid`` message of a topic, read with
the ``rosbags`` library (the ``ros`` extra: ``pip install 'hqcnbv[ros]'``; no ROS installation
is needed) from a ``.mcap`` file, a ``.db3`` file or a rosbag2 folder (one holding
``metadata.yaml``).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import MapError
from hqcnbv.foundation.limits import DEFAULT_LIMITS, Limits
from hqcnbv.foundation.readers import check_input_file
from hqcnbv.foundation.validation import check_real
from hqcnbv.world.baginflate import bounded_inflation
from hqcnbv.world.grid import UNKNOWN
from hqcnbv.world.pose import Pose
from hqcnbv.world.rosmap import classify, occupancy_scene
from hqcnbv.world.scenemodel import Scene

__all__ = ["BagMap", "BAG_SUFFIXES", "DEFAULT_TOPIC", "OCCUPANCY_GRID", "is_bag",
           "read_bag_map", "load_bag_map", "decode_grid", "grid_states", "yaw_of"]

log = logging.getLogger(__name__)

BAG_SUFFIXES: tuple[str, ...] = (".mcap", ".db3")
DEFAULT_TOPIC = "/map"
OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
DEFAULT_OCCUPIED_THRESH = 0.65
DEFAULT_FREE_THRESH = 0.25
_HEADER_BYTES = 1 << 16  # the most a message may hold besides its cells


@dataclass(frozen=True, eq=False)
class BagMap:
    """One ``OccupancyGrid`` message read from a bag.

    Attributes
    ----------
    path : Path
        The bag.
    topic : str
        The topic read.
    time_s : float
        When the message was recorded, after the bag's start [s].
    index, count : int
        The message's number on the topic (from 1) and the topic's message count.
    frame_id : str
        The message header's frame.
    resolution : float
        Cell size [m/cell].
    origin : tuple of float
        Map-frame pose of the lower-left cell's corner ``(x, y, yaw)`` [m, m, rad].
    values : ndarray of int8, shape (height, width)
        The message's cells (-1, 0..100), row 0 at the bottom.
    states : ndarray of int8, shape (height, width)
        ``FREE`` / ``OCCUPIED`` / ``UNKNOWN`` per cell.
    """

    path: Path
    topic: str
    time_s: float
    index: int
    count: int
    frame_id: str
    resolution: float
    origin: tuple[float, float, float]
    values: NDArray[np.int8] = field(repr=False)
    states: NDArray[np.int8] = field(repr=False)


def is_bag(path: str | Path) -> bool:
    """Whether ``path`` names a ROS 2 bag: a ``.mcap`` / ``.db3`` file or a rosbag2 folder."""
    p = Path(path)
    if p.suffix.lower() in BAG_SUFFIXES:
        return True
    return p.is_dir() and (p / "metadata.yaml").is_file()


def _rosbags(src: str) -> Any:
    try:
        import rosbags.highlevel
        import rosbags.typesys
    except ModuleNotFoundError:
        raise MapError("reading ROS 2 bags needs the rosbags package: pip install "
                       "'hqcnbv[ros]'", source=src) from None
    return rosbags


def _pick(reader: Any, conns: list[Any], topic: str, time: float | None,
          src: str) -> tuple[int, bytes, int, int]:
    """``(time after the bag's start [ns], raw message, index, count)`` of the message to
    read: the latest one at or before ``time`` (ties: the last stored)."""
    start, end = int(reader.start_time), int(reader.end_time)
    # a time past the bag's end selects its last message (and 1e300 s overflows int64)
    stop = None
    if time is not None and time * 1e9 <= end - start:
        stop = start + int(round(time * 1e9)) + 1  # exclusive
    count = sum(int(c.msgcount) for c in conns)
    chosen: tuple[int, bytes] | None = None
    index = 0
    for _, stamp, raw in reader.messages(connections=conns, stop=stop):
        index += 1
        if chosen is None or stamp >= chosen[0]:
            chosen = (stamp, raw)
    if chosen is None:
        stamps = [stamp for _, stamp, _ in reader.messages(connections=conns)]
        if not stamps:
            raise MapError(f"topic {topic} has no messages", source=src, field="topic")
        raise MapError(f"no {topic} message at or before {time:g} s (the first is at "
                       f"{(min(stamps) - start) / 1e9:g} s after the bag's start)", source=src,
                       field="time")
    return chosen[0] - start, chosen[1], index, max(count, index)


def _quaternion_part(q: Any, key: str, src: str, field: str) -> float:
    name = f"{field}.{key}"
    value = getattr(q, key, None)
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise MapError(f"expected a number, got {type(value).__name__}", source=src,
                       field=name)
    return float(value)


def yaw_of(q: Any, src: str, *, field: str = "info.origin.orientation") -> float:
    """The yaw [rad] of a quaternion (normalised or not; roll and pitch are ignored).

    Raises
    ------
    MapError
        Naming ``src`` and ``field``: a component is missing, not a number, not finite, or
        all are zero.
    """
    x, y, z, w = (_quaternion_part(q, k, src, field) for k in "xyzw")
    if not all(math.isfinite(v) for v in (x, y, z, w)) or x * x + y * y + z * z + w * w == 0:
        raise MapError(f"expected a rotation quaternion, got ({x}, {y}, {z}, {w})", source=src,
                       field=field)
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def _field(msg: Any, name: str, src: str) -> Any:
    """``msg.<name>`` (dotted), or :class:`MapError`: the bag carries its own message
    definition, which may lack a field of the standard one."""
    value = msg
    for part in name.split("."):
        try:
            value = getattr(value, part)
        except AttributeError:
            raise MapError(f"the bag's {OCCUPANCY_GRID} definition has no field {name!r}",
                           source=src, field=name) from None
    return value


def _number(msg: Any, name: str, src: str, *, integer: bool = False) -> float:
    """A numeric field of the message, checked for its type (a bag's own definition may make
    it a string) and, for a float, finiteness."""
    value = _field(msg, name, src)
    numeric = isinstance(value, int | float | np.integer | np.floating)
    if (isinstance(value, bool) or not numeric
            or (integer and not isinstance(value, int | np.integer))):
        raise MapError(f"expected {'an integer' if integer else 'a number'}, got "
                       f"{type(value).__name__} {value!r:.40}", source=src, field=name)
    if not integer:
        check_real(float(value), name, source=src, error=MapError)
    return float(value)


def decode_grid(msg: Any, src: str, limits: Limits | None = None
                ) -> tuple[NDArray[np.int8], float, tuple[float, float, float]]:
    """The cells (checked), resolution and origin of an ``OccupancyGrid`` message.

    ``msg`` is any object with the message's fields: one decoded by ``rosbags`` (whose
    definition comes from the bag and is checked field by field) or an ``rclpy`` message.

    Returns
    -------
    values : ndarray of int8, shape (height, width)
        The message's cells (-1, 0..100), row 0 at the bottom.
    resolution : float
        Cell size [m/cell], the shortest decimal that rounds to the message's ``float32``.
    origin : tuple of float
        Map-frame pose of the lower-left cell's corner ``(x, y, yaw)`` [m, m, rad].

    Raises
    ------
    MapError
        Naming ``src`` and the field at fault (``info``, ``info.resolution``, ``data``, ...).

    Notes
    -----
    The grid is ``info.width x info.height`` cells of ``info.resolution`` metres, row-major from
    the cell at ``info.origin`` (row 0 at the bottom, as in this package), the origin's yaw taken
    from its quaternion (roll and pitch are ignored, as ``map_server`` does).

    ``info.resolution`` is a ``float32`` in the message; it is read as the shortest decimal that
    rounds to it (0.05, not 0.05000000074505806), the value a map file states, so that the
    resampled grid matches the ``map_server`` path cell for cell.
    """
    lim = DEFAULT_LIMITS if limits is None else limits
    width = int(_number(msg, "info.width", src, integer=True))
    height = int(_number(msg, "info.height", src, integer=True))
    if width < 1 or height < 1:
        raise MapError(f"the grid is {width} x {height} cells", source=src, field="info")
    if width * height > lim.max_image_pixels:
        raise MapError(f"{width} x {height} = {width * height} cells, above the limit of "
                       f"{lim.max_image_pixels} (Limits.max_image_pixels)", source=src,
                       field="info")
    res = _number(msg, "info.resolution", src)
    check_real(res, "info.resolution", low=0.0, low_open=True, source=src, error=MapError)
    resolution = float(str(np.float32(res)))
    ox = _number(msg, "info.origin.position.x", src)
    oy = _number(msg, "info.origin.position.y", src)
    data = np.asarray(_field(msg, "data", src))
    if data.dtype != np.int8:  # int16 or float cells would be clipped or cast silently
        raise MapError(f"expected int8 cells (-1, 0..100), got {data.dtype} (the bag's own "
                       f"definition of {OCCUPANCY_GRID})", source=src, field="data")
    if data.size != width * height:
        raise MapError(f"expected {width * height} values for {width} x {height} cells, got "
                       f"{data.size}", source=src, field="data")
    values = data.reshape(height, width)
    bad = (values < -1) | (values > 100)
    if bad.any():
        raise MapError(f"{int(np.count_nonzero(bad))} value(s) outside -1..100, e.g. "
                       f"{int(values[bad][0])}", source=src, field="data")
    return values, resolution, (ox, oy, yaw_of(_field(msg, "info.origin.orientation", src),
                                               src))


def grid_states(values: NDArray[np.int8], *, occupied_thresh: float = DEFAULT_OCCUPIED_THRESH,
                free_thresh: float = DEFAULT_FREE_THRESH) -> NDArray[np.int8]:
    """``FREE`` / ``OCCUPIED`` / ``UNKNOWN`` per cell of an ``OccupancyGrid``'s values, by the
    ``map_server`` loader's thresholds.

    Notes
    -----
    -1 is unknown; ``v`` in 0..100 is the occupancy probability ``p = v / 100``, occupied if
    ``p > occupied_thresh``, free if ``p < free_thresh``, unknown otherwise, by the
    ``map_server`` loader's rule (:func:`hqcnbv.world.rosmap.classify`) with Nav2's default
    thresholds 0.65 and 0.25. Any other value makes the message malformed.
    """
    states = classify(np.maximum(values, 0), 100, negate=True, occupied_thresh=occupied_thresh,
                      free_thresh=free_thresh)
    states[values == UNKNOWN] = UNKNOWN
    return states


@contextmanager
def _bag_errors(src: str) -> Iterator[None]:
    """Turn the errors of ``rosbags`` and its storage back-ends into one :class:`MapError`:
    they raise many types (their own, ``OSError``, SQLite and decoder errors) on a file that
    is not a readable bag."""
    try:
        yield
    except MapError:
        raise
    except Exception as exc:
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise MapError(f"not a readable ROS 2 bag ({text})", source=src) from None


def read_bag_map(path: str | Path, *, topic: str | None = None, time: float | None = None,
                 occupied_thresh: float = DEFAULT_OCCUPIED_THRESH,
                 free_thresh: float = DEFAULT_FREE_THRESH,
                 limits: Limits | None = None) -> BagMap:
    """Read one ``OccupancyGrid`` message from a ROS 2 bag.

    Parameters
    ----------
    path : str or Path
        A ``.mcap`` or ``.db3`` file, or a rosbag2 folder.
    topic : str, optional
        The map topic (default ``/map``).
    time : float, optional
        Bag time [s] after the bag's start; default: the topic's last message.
    occupied_thresh, free_thresh : float
        Occupancy thresholds in ``[0, 1]``.
    limits : Limits, optional
        ``max_image_pixels`` bounds the message's cells (checked before it is decoded).

    Raises
    ------
    MapError
        Naming the bag and the field at fault: ``topic`` (missing, wrong type, no message),
        ``time``, ``data`` / ``info...`` (a malformed message), or none (not a readable bag).

    Notes
    -----
    The message is the topic's last message, or with ``time=T`` the last one recorded at or
    before ``T`` seconds after the bag's start (the earliest message of any topic), by the bag's
    recording timestamps. Its grid is read by :func:`decode_grid`, its values by
    :func:`grid_states`; everything after that is the ``map_server`` loader's
    (:func:`hqcnbv.world.rosmap.occupancy_scene`): unknown counts as occupied, resampling to
    0.25 m by default, the largest-clearance default start, a given start in the map frame.
    """
    src = str(path)
    topic = DEFAULT_TOPIC if topic is None else topic
    if not isinstance(topic, str) or not topic:
        raise MapError(f"expected a topic name, got {topic!r}", source=src, field="topic")
    if time is not None:
        check_real(time, "time", low=0.0, source=src, error=MapError)
    for key, v in (("occupied_thresh", occupied_thresh), ("free_thresh", free_thresh)):
        check_real(v, key, low=0.0, high=1.0, source=src, error=MapError)
    lim = DEFAULT_LIMITS if limits is None else limits
    if not Path(path).exists():
        raise MapError("no such file or folder", source=src)
    check_input_file(path, allow_dir=True, error=MapError)
    rb = _rosbags(src)
    with _bag_errors(src):
        store = rb.typesys.get_typestore(rb.typesys.Stores.ROS2_HUMBLE)
        reader = rb.highlevel.AnyReader([Path(path)], default_typestore=store)
        reader.open()
    try:
        conns = [c for c in reader.connections if c.topic == topic]
        if not conns:
            names = ", ".join(sorted({c.topic for c in reader.connections})) or "none"
            raise MapError(f"no topic {topic} in the bag (topics: {names})", source=src,
                           field="topic")
        types = sorted({c.msgtype for c in conns})
        if types != [OCCUPANCY_GRID]:
            raise MapError(f"topic {topic} has type {', '.join(types)}, expected "
                           f"{OCCUPANCY_GRID}", source=src, field="topic")
        inflated = max(lim.max_image_pixels + _HEADER_BYTES, lim.max_record_bytes)
        with _bag_errors(src), bounded_inflation(inflated, src):
            offset, raw, index, count = _pick(reader, conns, topic, time, src)
        if len(raw) > lim.max_image_pixels + _HEADER_BYTES:
            raise MapError(f"a {len(raw)}-byte message holds more cells than the limit of "
                           f"{lim.max_image_pixels} (Limits.max_image_pixels)", source=src,
                           field="data")
        try:
            msg = reader.deserialize(raw, OCCUPANCY_GRID)
        except Exception as exc:  # rosbags' decoders raise many types on a corrupt message
            raise MapError(f"malformed {OCCUPANCY_GRID} message ({type(exc).__name__}: "
                           f"{exc})", source=src, field="data") from None
    finally:
        reader.close()
    values, resolution, origin = decode_grid(msg, src, lim)
    states = grid_states(values, occupied_thresh=occupied_thresh, free_thresh=free_thresh)
    frame = _field(msg, "header.frame_id", src)
    return BagMap(Path(path), topic, offset / 1e9, index, count, str(frame),
                  resolution, origin, values, states)


def load_bag_map(path: str | Path, *, topic: str | None = None, time: float | None = None,
                 resolution: float | None = None, start: Pose | None = None,
                 limits: Limits | None = None) -> Scene:
    """Load a map from a ROS 2 bag as a :class:`Scene`, like a ``map_server`` map.

    Parameters
    ----------
    path, topic, time, limits
        As in :func:`read_bag_map`.
    resolution : float, optional
        Grid cell size [m/cell]; default 0.25 or the map's own if coarser.
    start : Pose, optional
        Start pose in the **map frame** [m, m, rad]; default the free cell with the largest
        clearance.

    Returns
    -------
    Scene
        Named after the bag (its stem), ``source`` the bag's path; the description records
        the topic, the message and the origin.

    Raises
    ------
    MapError
        Naming the bag and the field at fault.
    """
    bag = read_bag_map(path, topic=topic, time=time, limits=limits)
    n_rows, n_cols = bag.values.shape
    label = (f"ROS 2 bag {bag.path.name}: {bag.topic} message {bag.index} of {bag.count} at "
             f"{bag.time_s:g} s (frame {bag.frame_id or '?'}), {n_cols} x {n_rows} cells at "
             f"{bag.resolution:g} m/cell")
    return occupancy_scene(bag.states, bag.resolution, bag.origin, name=bag.path.stem,
                           source=str(path), label=label, data_field="data",
                           resolution=resolution, start=start, limits=limits)
