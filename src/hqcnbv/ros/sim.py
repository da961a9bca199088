"""A simulated robot on the ROS 2 graph: :class:`~hqcnbv.loop.env.ExplorationEnv` as the node
``hqcnbv_sim``, publishing the robot's map and pose and executing each goal by the loop's rules.
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass, replace
from typing import Any, cast

from hqcnbv.loop.env import ExplorationEnv, Seed
from hqcnbv.loop.episode import Episode
from hqcnbv.planners.base import Planner, Proposal
from hqcnbv.ros import NODE_NAME, SIM_NODE_NAME, require_rclpy, topics
from hqcnbv.ros.convert import Origin, stamp_ns
from hqcnbv.world.pose import Pose
from hqcnbv.world.rosbag import yaw_of
from hqcnbv.world.rosmap import map_to_scene

__all__ = ["make_sim_node", "RemotePlanner"]

log = logging.getLogger(__name__)

ORIGIN: Origin = (0.0, 0.0, 0.0)
FINAL_STATES: tuple[str, ...] = ("done", "coverage")
"""The node's states that end the episode (``planner_done``): it plans no more."""


@dataclass(frozen=True)
class RemotePlanner:
    """The planner on the other end of the graph, as its status names it (for the episode)."""

    name: str
    options: Any


def make_sim_node(env: ExplorationEnv, *, seed: Seed = 0, frame: str = "map",
                  pair_wait: float = 1.0) -> Any:
    """Build the simulated robot (``rclpy`` must be initialised); it resets ``env`` and
    publishes the start view.

    The node's ``done`` is true once the episode has ended, and ``episode()`` returns it.

    Notes
    -----
    It publishes the robot's own map on ``map`` (-1 unknown, 0 free, 100 occupied, at the scene's
    resolution, the origin at the scene's lower-left corner) and its pose on ``amcl_pose``, both
    with one stamp per view. It takes each ``goal_pose`` with the path of the same stamp on
    ``hqcnbv_planner/plan`` (and the planner's status of that stamp, for the view's diagnostics
    and planning time), executes the move by the loop's motion rules, observes, and publishes
    again, until the episode ends (the loop's end rules, or the node's status ``done`` or
    ``coverage``: it plans no more).

    A goal whose path has not arrived within ``pair_wait`` seconds is executed as a straight move
    (a goal sent by hand, e.g. from RViz). Each view's diagnostics gain ``ros_latency_s``, the
    time from publishing the map and pose to receiving the goal (the round trip) [s], and
    ``ros_node_latency_s``, the node's time from receiving the map and pose to publishing the goal
    [s].
    """
    require_rclpy()
    from rclpy.node import Node

    class SimNode(Node):  # type: ignore[misc]
        def __init__(self) -> None:
            super().__init__(SIM_NODE_NAME)
            from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
            from nav_msgs.msg import OccupancyGrid, Path
            from std_msgs.msg import String

            self.env = env
            self.map_pub = self.create_publisher(OccupancyGrid, topics.MAP, topics.latched())
            self.pose_pub = self.create_publisher(PoseWithCovarianceStamped, topics.AMCL_POSE,
                                                  topics.latched())
            self.create_subscription(PoseStamped, topics.GOAL, self.on_goal, topics.latched())
            self.create_subscription(Path, f"{NODE_NAME}/plan", self.on_path, topics.latched())
            self.create_subscription(String, f"{NODE_NAME}/status", self.on_status,
                                     topics.latched(10))
            self.create_timer(0.05, self.on_timer)
            self.goals: dict[int, tuple[Any, float]] = {}
            self.paths: dict[int, Any] = {}
            self.status: dict[int, dict[str, Any]] = {}
            self.planner = RemotePlanner("remote", {})
            self.seed: int | None = None
            self.last_stamp = -1
            self.published_at = 0.0
            env.reset(seed=seed)
            self.publish_state()

        @property
        def done(self) -> bool:
            return self.env.done

        def episode(self) -> Episode:
            ep = self.env.episode(cast(Planner, self.planner))
            return replace(ep, seed=self.seed if self.seed is not None else ep.seed)

        def publish_state(self) -> None:
            from geometry_msgs.msg import PoseWithCovarianceStamped

            stamp = self.get_clock().now().nanoseconds
            self.published_at = time.perf_counter()  # the latency runs from the map message
            self.map_pub.publish(topics.occupancy_grid(self.env.map, env.scene.resolution,
                                                       ORIGIN, frame, stamp))
            msg = PoseWithCovarianceStamped()
            ps = topics.pose_stamped(self.env.pose, ORIGIN, frame, stamp)
            msg.header, msg.pose.pose = ps.header, ps.pose
            self.pose_pub.publish(msg)

        def on_goal(self, msg: Any) -> None:
            stamp = stamp_ns(msg.header.stamp)
            if stamp > self.last_stamp and not self.done:
                self.goals[stamp] = (msg, time.perf_counter())
                self.try_execute()

        def on_path(self, msg: Any) -> None:
            self.paths[stamp_ns(msg.header.stamp)] = msg
            self.try_execute()

        def on_status(self, msg: Any) -> None:
            try:
                fields = json.loads(msg.data)
            except ValueError:
                self.get_logger().warning("status skipped: not JSON")
                return
            planner = fields.get("planner") or {}
            self.planner = RemotePlanner(str(planner.get("name", "remote")),
                                         planner.get("options", {}))
            if isinstance(fields.get("seed"), int):
                self.seed = fields["seed"]
            if "goal_stamp_ns" in fields:
                self.status[int(fields["goal_stamp_ns"])] = fields
                self.try_execute()
            elif fields.get("state") in FINAL_STATES and not self.done:
                self.env.step(Proposal(self.env.pose, done=True,
                                       diagnostics=fields.get("diagnostics") or {}))
                self.get_logger().info(f"planner done: {fields.get('reason')}")

        def on_timer(self) -> None:
            self.try_execute(expired=True)

        def try_execute(self, expired: bool = False) -> None:
            now = time.perf_counter()
            for stamp in sorted(self.goals):
                msg, received = self.goals[stamp]
                paired = stamp in self.paths and stamp in self.status
                if paired or (expired and now - received > pair_wait):
                    self.execute(stamp, msg, received)
                    return

        def execute(self, stamp: int, msg: Any, received: float) -> None:
            path = self.paths.get(stamp)
            status = self.status.get(stamp, {})
            self.goals = {s: g for s, g in self.goals.items() if s > stamp}
            self.paths = {s: p for s, p in self.paths.items() if s > stamp}
            self.status = {s: v for s, v in self.status.items() if s > stamp}
            self.last_stamp = stamp
            if self.done:
                return
            p = msg.pose
            goal = map_to_scene(Pose(float(p.position.x), float(p.position.y),
                                     yaw_of(p.orientation, "goal_pose", field="orientation")),
                                ORIGIN)
            via: tuple[tuple[float, float], ...] = ()
            if path is not None and len(path.poses) > 2:
                via = tuple(map_to_scene(Pose(float(q.pose.position.x),
                                              float(q.pose.position.y), 0.0), ORIGIN)[:2]
                            for q in path.poses[1:-1])
            diagnostics = dict(status.get("diagnostics") or {})
            diagnostics["ros_latency_s"] = received - self.published_at
            if "latency_s" in status:
                diagnostics["ros_node_latency_s"] = status["latency_s"]
            plan_time = float(status.get("plan_time_s", received - self.published_at))
            result = self.env.step(Proposal(goal, via=via, diagnostics=diagnostics),
                                   plan_time_s=plan_time)
            if result.done:
                self.get_logger().info(f"episode over: {result.terminated_by}, coverage "
                                       f"{self.env.coverage:.4f} after {self.env.n_views} "
                                       "views")
            self.publish_state()

    return SimNode()
