"""The planner as the ROS 2 node ``hqcnbv_planner``: it reads the map and the robot's pose and
publishes the next view, the path to it, the views and its state.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from hqcnbv.errors import HqcnbvError
from hqcnbv.loop.env import seed_sequence
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.base import Observation, Planner, PlanningContext
from hqcnbv.planners.frontier_clusters import find_frontiers
from hqcnbv.ros import NODE_NAME, require_rclpy, topics
from hqcnbv.ros.convert import PlannerMap, planner_map, scene_pose, stamp_ns
from hqcnbv.ros.params import NodeOptions
from hqcnbv.ros.record import Recorder
from hqcnbv.world.grid import FREE
from hqcnbv.world.pose import Pose, wrap_angle
from hqcnbv.world.rosmap import map_to_scene, scene_to_map

__all__ = ["make_planner_node", "Goal", "FRONTIER_MIN_SIZE"]

FRONTIER_MIN_SIZE = 0.75
"""Frontiers shorter than this [m] are not published (explore_lite's ``min_frontier_size``)."""

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Goal:
    """A published goal: the map-frame pose, its stamp, when it was sent [perf_counter s]."""

    pose: Pose
    stamp_ns: int
    sent_at: float


def make_planner_node(options: NodeOptions, *, record: Recorder | None = None) -> Any:
    """Build the node (``rclpy`` must be initialised).

    Parameters
    ----------
    options : NodeOptions
        The initial parameters (checked).
    record : Recorder, optional
        Writes every input and output message.

    Notes
    -----
    It reads the map (``nav_msgs/OccupancyGrid`` on ``map``) and the robot's pose in the map frame
    (``amcl_pose`` or ``odom``, by the ``pose_source`` parameter), and publishes the next view on
    ``goal_pose`` (``geometry_msgs/PoseStamped``), the path to it on ``~/plan``
    (``nav_msgs/Path``), the chosen and candidate views on ``~/views``
    (``visualization_msgs/MarkerArray``) and its state on ``~/status`` (``std_msgs/String``, one
    JSON object). ``~/start``, ``~/stop`` and ``~/plan_once`` (``std_srvs/Trigger``) control it.

    When it plans: there is no goal yet, the robot has reached the goal (``goal_tolerance``,
    ``heading_tolerance``), a map update puts the goal in a cell that is not free, or the goal is
    older than ``replan_timeout``. It plans from a map stamped no earlier than the pose that
    triggered the plan (waiting up to ``map_wait`` for one), once per trigger: the map and the pose
    of one view, as the in-process loop gives them.

    What it publishes is executable: the proposal goes through the loop's motion rules
    (:meth:`hqcnbv.motion.model.MotionModel.execute`, the classical fallback included) on the map
    it was planned on, and the goal is where that execution ends. It stops, and says why on
    ``~/status``, when the planner reports that no reachable frontier with positive gain is left
    (``done``) or when the coverage estimate reaches ``coverage_target``.
    """
    require_rclpy()
    from rclpy.node import Node

    class PlannerNode(Node):  # type: ignore[misc]
        def __init__(self) -> None:
            super().__init__(NODE_NAME)
            self.opts = options.checked()
            self.recorder = record
            self._declare(options)
            self.grid: PlannerMap | None = None
            self.pose: Pose | None = None  # map frame
            self.early_pose: tuple[Any, str] | None = None
            self.map_msg: Any = None
            self.pose_stamp = -1
            self.pose_at = 0.0
            self.map_at = 0.0
            self.goal: Goal | None = None
            self.active = True
            self.finished: str | None = None
            self.used: tuple[int, int] | None = None  # (map, pose) stamps of the last plan
            self.n_views = 0
            self.planner: Planner | None = None
            self.ctx: PlanningContext | None = None
            self.rng: np.random.Generator | None = None
            self.geometry: Any = None
            self._wire()
            self.publish_status("waiting", "no map and pose yet")

        # -- setup -------------------------------------------------------------------------
        def _declare(self, opts: NodeOptions) -> None:
            for key, value in opts.to_dict().items():
                self.declare_parameter(key, value)
            # --ros-args -p overrides the declared values: check what the node got
            given = {key: self.get_parameter(key).value for key in opts.to_dict()}
            self.opts = NodeOptions.from_dict(given, source="parameter").checked()
            self.add_on_set_parameters_callback(self.on_parameters)

        def _wire(self) -> None:
            from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
            from nav_msgs.msg import OccupancyGrid, Odometry, Path
            from std_msgs.msg import String
            from std_srvs.srv import Trigger
            from visualization_msgs.msg import MarkerArray

            self.create_subscription(OccupancyGrid, topics.MAP, self.on_map, topics.latched())
            self.create_subscription(PoseWithCovarianceStamped, topics.AMCL_POSE,
                                     lambda m: self.on_pose(m, topics.AMCL_POSE),
                                     topics.latched())
            self.create_subscription(Odometry, topics.ODOM,
                                     lambda m: self.on_pose(m, topics.ODOM), topics.sensor())
            self.goal_pub = self.create_publisher(PoseStamped, topics.GOAL, topics.latched())
            self.path_pub = self.create_publisher(Path, topics.PLAN, topics.latched())
            self.marker_pub = self.create_publisher(MarkerArray, topics.MARKERS,
                                                    topics.latched())
            self.status_pub = self.create_publisher(String, topics.STATUS, topics.latched(10))
            self.create_service(Trigger, "~/start", self.on_start)
            self.create_service(Trigger, "~/stop", self.on_stop)
            self.create_service(Trigger, "~/plan_once", self.on_plan_once)
            self.create_timer(0.05, self.on_timer)
            if self.recorder is not None:
                for pub in (self.goal_pub, self.path_pub, self.marker_pub, self.status_pub):
                    self.recorder.add(pub.topic_name, pub.msg_type)
                for topic, msgtype in ((topics.MAP, OccupancyGrid),
                                       (topics.AMCL_POSE, PoseWithCovarianceStamped),
                                       (topics.ODOM, Odometry)):
                    self.recorder.add(self.resolve_topic_name(topic), msgtype)

        def _record(self, topic: str, msg: Any) -> None:
            if self.recorder is not None:
                self.recorder.write(self.resolve_topic_name(topic), msg,
                                    self.get_clock().now().nanoseconds)

        def _publish(self, pub: Any, msg: Any) -> None:
            pub.publish(msg)
            if self.recorder is not None:
                self.recorder.write(pub.topic_name, msg, self.get_clock().now().nanoseconds)

        # -- parameters --------------------------------------------------------------------
        def on_parameters(self, params: list[Any]) -> Any:
            from rcl_interfaces.msg import SetParametersResult

            merged = self.opts.to_dict()
            merged.update({p.name: p.value for p in params})
            try:
                new = NodeOptions.from_dict(merged, source="parameter").checked()
            except HqcnbvError as exc:
                return SetParametersResult(successful=False, reason=exc.one_line())
            if new != self.opts:
                self.opts = new
                self.planner = self.rng = None  # rebuilt, and reset, at the next plan
                self.geometry = None
                log.info("parameters set: %s", {p.name: p.value for p in params})
                if self.map_msg is not None:  # at the new resolution and thresholds
                    self.read_map(self.map_msg)
            return SetParametersResult(successful=True)

        # -- inputs ------------------------------------------------------------------------
        def on_map(self, msg: Any) -> None:
            self._record(topics.MAP, msg)
            self.read_map(msg)

        def read_map(self, msg: Any) -> None:
            res = self.opts.resolution or None
            try:
                grid = planner_map(msg, resolution=res, occupied_thresh=self.opts.occupied_thresh,
                                   free_thresh=self.opts.free_thresh,
                                   source=self.resolve_topic_name(topics.MAP))
            except HqcnbvError as exc:
                self.get_logger().warning(f"map skipped: {exc.one_line()}")
                return
            self.grid, self.map_at, self.map_msg = grid, time.perf_counter(), msg
            if self.early_pose is not None:
                early, self.early_pose = self.early_pose, None
                self.take_pose(*early)
            self.consider(map_update=True)

        def on_pose(self, msg: Any, topic: str) -> None:
            if topic != self.opts.pose_source:
                return
            self._record(topic, msg)
            if self.grid is None:
                self.early_pose = (msg, topic)  # read once the map says where it is
                return
            self.take_pose(msg, topic)

        def take_pose(self, msg: Any, topic: str) -> None:
            assert self.grid is not None
            name = self.resolve_topic_name(topic)
            frame = str(msg.header.frame_id)
            if frame and self.grid.frame_id and frame.lstrip("/") != self.grid.frame_id.lstrip("/"):
                self.get_logger().warning(f"pose skipped: {name}: header.frame_id: {frame!r} is "
                                          f"not the map's frame {self.grid.frame_id!r} (no tf)")
                return
            try:
                scene = scene_pose(msg.pose.pose.position, msg.pose.pose.orientation, self.grid,
                                   source=name)
            except HqcnbvError as exc:
                self.get_logger().warning(f"pose skipped: {exc.one_line()}")
                return
            self.pose = scene_to_map(scene, self.grid.origin)
            self.pose_stamp = stamp_ns(msg.header.stamp)
            self.pose_at = time.perf_counter()
            self.consider()

        def on_timer(self) -> None:
            self.consider()

        # -- control -----------------------------------------------------------------------
        def on_start(self, request: Any, response: Any) -> Any:
            self.active, self.finished, self.used = True, None, None
            self.goal = None
            self.publish_status("waiting", "started")
            response.success, response.message = True, "started"
            self.consider()
            return response

        def on_stop(self, request: Any, response: Any) -> Any:
            self.active = False
            self.publish_status("stopped", "stopped by ~/stop")
            response.success, response.message = True, "stopped"
            return response

        def on_plan_once(self, request: Any, response: Any) -> Any:
            if self.grid is None or self.pose is None:
                response.success, response.message = False, "no map and pose yet"
                return response
            why = self.plan()
            response.success, response.message = why is None, why or "goal published"
            return response

        # -- planning ----------------------------------------------------------------------
        def scene(self, pose: Pose) -> Pose:
            assert self.grid is not None
            return map_to_scene(pose, self.grid.origin)

        def trigger(self, map_update: bool) -> str | None:
            """Why to plan now, or ``None``."""
            assert self.grid is not None and self.pose is not None
            o = self.opts
            if self.goal is None:
                return "first goal"
            g, p = self.goal.pose, self.pose
            if (math.hypot(g.x - p.x, g.y - p.y) <= o.goal_tolerance
                    and abs(wrap_angle(g.theta - p.theta)) <= o.heading_tolerance):
                return "goal reached"
            if map_update and not self.goal_free():
                return "goal no longer free"
            if o.replan_timeout > 0 and time.perf_counter() - self.goal.sent_at > (
                    o.replan_timeout):
                return "timeout"
            return None

        def goal_free(self) -> bool:
            assert self.grid is not None and self.goal is not None and self.ctx
            g = self.scene(self.goal.pose)
            if not self.ctx.motion.in_area(g.x, g.y):
                return False
            rows, cols, _ = self.ctx.motion.swept_cells((g.x, g.y), (g.x, g.y))
            return bool(np.all(self.grid.map[rows, cols] == FREE))

        def consider(self, map_update: bool = False) -> None:
            if not self.active or self.finished or self.grid is None or self.pose is None:
                return
            if self.used == (self.grid.stamp_ns, self.pose_stamp):
                return  # planned from this map and pose already
            if self.ctx is None or self.geometry != self.grid.geometry:
                self.reset_planner()
            why = self.trigger(map_update)
            if why is None:
                return
            fresh = self.grid.stamp_ns >= self.pose_stamp
            if not fresh and time.perf_counter() - self.pose_at < self.opts.map_wait:
                return  # the map of this pose is on its way
            self.get_logger().debug(f"planning: {why}")
            self.plan()

        def reset_planner(self) -> None:
            assert self.grid is not None
            o, g = self.opts, self.grid
            motion = MotionModel(g.width, g.height, g.resolution, o.clearance)
            self.ctx = PlanningContext(g.width, g.height, g.resolution, o.camera, motion)
            if self.planner is None or self.rng is None:
                self.planner = o.make_planner()
                self.rng = np.random.default_rng(seed_sequence(o.seed)[0])
            self.planner.reset(self.ctx, self.rng)
            self.geometry = g.geometry

        def plan(self) -> str | None:
            """Plan once from the latest map and pose and publish; the reason if not."""
            if self.planner is None or self.ctx is None or self.geometry != (
                    self.grid.geometry if self.grid else None):
                self.reset_planner()
            assert self.grid and self.pose and self.planner and self.ctx
            g, start = self.grid, self.scene(self.pose)
            self.used = (g.stamp_ns, self.pose_stamp)
            estimate = g.known_fraction
            if estimate >= self.opts.coverage_target - 1e-12:
                return self.finish("coverage", f"coverage estimate {estimate:.4f} reached "
                                   f"the target {self.opts.coverage_target:g}")
            t_in = max(self.map_at, self.pose_at)
            t0 = time.perf_counter()
            try:
                proposal = self.planner.plan(Observation(g.map, start, self.n_views + 1,
                                                         self.ctx))
            except HqcnbvError as exc:
                self.get_logger().error(f"planning failed: {exc.one_line()}")
                return exc.one_line()
            plan_time = time.perf_counter() - t0
            if proposal.done:
                reason = str(proposal.diagnostics.get(
                    "reason", "no reachable frontier with positive gain is left"))
                return self.finish("done", reason, diagnostics=proposal.diagnostics)
            target = Pose(float(proposal.pose[0]), float(proposal.pose[1]),
                          float(proposal.pose[2]))
            ex = self.ctx.motion.execute(g.map, start, target, tuple(proposal.via))
            stamp = self.get_clock().now().nanoseconds
            goal_map = scene_to_map(ex.pose, g.origin)
            frame = g.frame_id or "map"
            self._publish(self.path_pub, topics.path_msg(ex.path, ex.pose, g.origin, frame,
                                                         stamp))
            self._publish(self.goal_pub, topics.pose_stamped(ex.pose, g.origin, frame, stamp))
            latency = time.perf_counter() - t_in
            self.goal = Goal(goal_map, stamp, time.perf_counter())
            self.n_views += 1
            # after the goal, so that they add nothing to its latency
            fronts = find_frontiers(g.map, g.resolution, min_size=FRONTIER_MIN_SIZE)
            self._publish(self.marker_pub, topics.markers_msg(
                ex.pose, ex.path, _candidates(proposal.diagnostics),
                [f.centroid for f in fronts], origin=g.origin, frame=frame, stamp_ns=stamp,
                camera_range=self.opts.range))
            self.publish_status("planning", "goal published", goal_stamp_ns=stamp,
                                plan_time_s=plan_time, latency_s=latency,
                                coverage_estimate=estimate, fallback=ex.fallback,
                                planned=[target.x, target.y, target.theta],
                                goal=[goal_map.x, goal_map.y, goal_map.theta],
                                frontiers=[[*scene_to_map(Pose(*f.centroid, 0.0), g.origin)[:2],
                                            f.length] for f in fronts],
                                diagnostics=proposal.diagnostics)
            return None

        def finish(self, state: str, reason: str, **extra: Any) -> str:
            self.finished = reason
            self.publish_status(state, reason, **extra)
            self.get_logger().info(f"exploration {state}: {reason}")
            return reason

        def publish_status(self, state: str, reason: str, **extra: Any) -> None:
            fields = {"state": state, "reason": reason, "view": self.n_views,
                      "planner": {"name": self.opts.planner, "options": self.planner.options
                                  if self.planner is not None else self.opts.options},
                      "seed": self.opts.seed, **extra}
            if "coverage_estimate" not in fields and self.grid is not None:
                fields["coverage_estimate"] = self.grid.known_fraction
            self._publish(self.status_pub, topics.status_msg(fields))

    return PlannerNode()


def _candidates(diagnostics: Any) -> list[Pose]:
    """Candidate views a planner lists in its diagnostics (``"candidates"``: ``[x, y, theta]``
    rows), if any."""
    rows = diagnostics.get("candidates") if hasattr(diagnostics, "get") else None
    out: list[Pose] = []
    for row in rows or ():
        try:
            x, y, th = (float(v) for v in row)
        except (TypeError, ValueError):
            continue
        if all(math.isfinite(v) for v in (x, y, th)):
            out.append(Pose(x, y, th))
    return out

