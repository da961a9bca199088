"""The graph's topic names, QoS profiles and message builders shared by the node and the sim;
names are relative, so a namespace or a remapping (``--ros-args -r map:=/slam/map``) moves
them.
"""

from __future__ import annotations

import array
import json
from collections.abc import Mapping, Sequence
from typing import Any

from hqcnbv.foundation.io import jsonable
from hqcnbv.ros.convert import Origin, map_pose, polyline, yaw_to_quaternion
from hqcnbv.world.pose import Pose

__all__ = ["MAP", "AMCL_POSE", "ODOM", "GOAL", "PLAN", "MARKERS", "STATUS", "latched",
           "sensor", "pose_stamped", "path_msg", "status_msg", "markers_msg", "time_msg",
           "occupancy_grid"]

MAP = "map"
AMCL_POSE = "amcl_pose"
ODOM = "odom"
GOAL = "goal_pose"
PLAN = "~/plan"
MARKERS = "~/views"
STATUS = "~/status"


def latched(depth: int = 1) -> Any:
    """Reliable, transient local, keep last ``depth``.

    Notes
    -----
    ``map`` and ``amcl_pose`` are reliable and transient local, as ``map_server``,
    ``slam_toolbox`` and AMCL publish them; the node's outputs are reliable and transient local
    too, so that a subscriber that joins late (RViz, the sim robot) gets the latest one, and a
    volatile subscriber (Nav2's ``bt_navigator`` on ``goal_pose``) is still compatible.
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def sensor(depth: int = 10) -> Any:
    """Reliable, volatile (odometry)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def time_msg(ns: int) -> Any:
    """A ``builtin_interfaces/Time`` of ``ns`` nanoseconds."""
    from builtin_interfaces.msg import Time

    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _fill_pose(target: Any, pose: Pose, origin: Origin) -> None:
    x, y, z, w = map_pose(pose, origin)
    target.position.x, target.position.y = x, y
    target.orientation.z, target.orientation.w = z, w


def pose_stamped(pose: Pose, origin: Origin, frame: str, stamp_ns: int) -> Any:
    """A scene pose as a map-frame ``geometry_msgs/PoseStamped``."""
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.header.stamp = time_msg(stamp_ns)
    _fill_pose(msg.pose, pose, origin)
    return msg


def path_msg(points: Sequence[tuple[float, float]], goal: Pose, origin: Origin, frame: str,
             stamp_ns: int) -> Any:
    """A scene polyline ending at ``goal`` as a map-frame ``nav_msgs/Path`` (each waypoint
    heads along its segment, the last one as the goal)."""
    from nav_msgs.msg import Path

    msg = Path()
    msg.header.frame_id = frame
    msg.header.stamp = time_msg(stamp_ns)
    headings = polyline(points)
    for i, ((x, y), th) in enumerate(zip(points, headings, strict=True)):
        last = i == len(points) - 1
        msg.poses.append(pose_stamped(goal if last else Pose(x, y, th), origin, frame,
                                      stamp_ns))
    return msg


def status_msg(fields: Mapping[str, Any]) -> Any:
    """The status as a ``std_msgs/String`` holding one JSON object."""
    from std_msgs.msg import String

    return String(data=json.dumps(jsonable(dict(fields)), sort_keys=True))


def markers_msg(goal: Pose, points: Sequence[tuple[float, float]],
                candidates: Sequence[Pose], frontiers: Sequence[tuple[float, float]], *,
                origin: Origin, frame: str, stamp_ns: int, camera_range: float) -> Any:
    """``visualization_msgs/MarkerArray``: the chosen view (an arrow), the candidate views
    (small arrows), the frontiers' centroids (spheres) and the planned polyline (a line
    strip); the previous set is deleted."""
    from geometry_msgs.msg import Point
    from visualization_msgs.msg import Marker, MarkerArray

    out = MarkerArray()
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = frame
    out.markers.append(clear)

    def arrow(pose: Pose, ns: str, ident: int, scale: float, rgba: tuple[float, ...]) -> Any:
        m = Marker(ns=ns, id=ident, type=Marker.ARROW, action=Marker.ADD)
        m.header.frame_id = frame
        m.header.stamp = time_msg(stamp_ns)
        _fill_pose(m.pose, pose, origin)
        m.scale.x, m.scale.y, m.scale.z = scale, scale / 5.0, scale / 5.0
        m.color.r, m.color.g, m.color.b, m.color.a = rgba
        return m

    out.markers.append(arrow(goal, "chosen", 0, max(camera_range / 8.0, 0.3),
                             (0.9, 0.1, 0.1, 1.0)))
    for i, cand in enumerate(candidates):
        out.markers.append(arrow(cand, "candidates", i, max(camera_range / 16.0, 0.15),
                                 (0.2, 0.4, 0.9, 0.6)))
    for i, (fx, fy) in enumerate(frontiers):
        dot = arrow(Pose(fx, fy, 0.0), "frontiers", i, 0.3, (0.95, 0.7, 0.1, 0.8))
        dot.type = Marker.SPHERE
        dot.scale.y = dot.scale.z = 0.3
        out.markers.append(dot)
    line = Marker(ns="path", id=0, type=Marker.LINE_STRIP, action=Marker.ADD)
    line.header.frame_id = frame
    line.header.stamp = time_msg(stamp_ns)
    line.scale.x = 0.05
    line.color.g, line.color.a = 0.7, 1.0
    line.pose.orientation.w = 1.0
    for x, y, _, _ in (map_pose(Pose(px, py, 0.0), origin) for px, py in points):
        line.points.append(Point(x=x, y=y, z=0.0))
    out.markers.append(line)
    return out


def occupancy_grid(grid: Any, resolution: float, origin: Origin, frame: str,
                   stamp_ns: int) -> Any:
    """A map (int8, -1 / 0 / 100, row 0 at the bottom) as a ``nav_msgs/OccupancyGrid``."""
    from nav_msgs.msg import OccupancyGrid

    msg = OccupancyGrid()
    msg.header.frame_id = frame
    msg.header.stamp = time_msg(stamp_ns)
    msg.info.map_load_time = time_msg(stamp_ns)
    msg.info.resolution = float(resolution)
    msg.info.height, msg.info.width = int(grid.shape[0]), int(grid.shape[1])
    msg.info.origin.position.x, msg.info.origin.position.y = origin[0], origin[1]
    z, w = yaw_to_quaternion(origin[2])
    msg.info.origin.orientation.z, msg.info.origin.orientation.w = z, w
    data = array.array("b")
    data.frombytes(grid.astype("int8").ravel().tobytes())
    msg.data = data
    return msg
