"""A scripted robot for tests/test_ros.py: it feeds ``hqcnbv ros`` bad and good input on a real
ROS 2 graph, drives its services and parameters, and prints what happened as one JSON object.

Run inside the test's network namespace: ``python tests/ros_probe.py``.
"""

from __future__ import annotations

import json
import math
import sys
import time
from typing import Any

import rclpy
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from std_msgs.msg import String
from std_srvs.srv import Trigger

from hqcnbv.loop import ExplorationEnv
from hqcnbv.ros import topics
from hqcnbv.world import load_scene
from hqcnbv.world.pose import Pose
from hqcnbv.world.rosbag import yaw_of

WAIT = 60.0  # [s] the most to wait for an answer that must come


class Probe:
    def __init__(self) -> None:
        self.node = rclpy.create_node("hqcnbv_probe")
        n = self.node
        self.map_pub = n.create_publisher(OccupancyGrid, "map", topics.latched())
        self.pose_pub = n.create_publisher(PoseWithCovarianceStamped, "amcl_pose",
                                           topics.latched())
        self.odom_pub = n.create_publisher(Odometry, "odom", topics.sensor())
        self.goals: list[Any] = []
        self.status: list[dict[str, Any]] = []
        n.create_subscription(PoseStamped, "goal_pose", self.goals.append, topics.latched())
        n.create_subscription(String, "hqcnbv_planner/status",
                              lambda m: self.status.append(json.loads(m.data)),
                              topics.latched(10))
        self.env = ExplorationEnv(load_scene("S1"))
        self.env.reset(seed=0)
        self.t = 1

    def spin(self, until: Any, timeout: float = WAIT) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if until():
                return True
            rclpy.spin_once(self.node, timeout_sec=0.05)
        return bool(until())

    def stamp(self) -> int:
        self.t += 1
        return self.t * 1_000_000_000

    def send_map(self, stamp: int, **bad: Any) -> None:
        msg = topics.occupancy_grid(self.env.map, 0.25, (0.0, 0.0, 0.0), "map", stamp)
        if bad.get("short"):
            msg.data = msg.data[:-7]
        if "resolution" in bad:
            msg.info.resolution = bad["resolution"]
        self.map_pub.publish(msg)

    def send_pose(self, pose: Pose, stamp: int, *, x: float | None = None,
                  frame: str = "map") -> None:
        ps = topics.pose_stamped(pose, (0.0, 0.0, 0.0), frame, stamp)
        msg = PoseWithCovarianceStamped()
        msg.header, msg.pose.pose = ps.header, ps.pose
        if x is not None:
            msg.pose.pose.position.x = x
        self.pose_pub.publish(msg)

    def view(self, stamp: int, pose: Pose) -> None:
        self.send_map(stamp)
        self.send_pose(pose, stamp)

    def call(self, name: str) -> Any:
        cli = self.node.create_client(Trigger, f"hqcnbv_planner/{name}")
        assert cli.wait_for_service(timeout_sec=WAIT), name
        fut = cli.call_async(Trigger.Request())
        assert self.spin(fut.done), name
        return fut.result()

    def set_param(self, name: str, value: Any) -> Any:
        cli = self.node.create_client(SetParameters, "hqcnbv_planner/set_parameters")
        assert cli.wait_for_service(timeout_sec=WAIT)
        pv = (ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
              if isinstance(value, str) else
              ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value))
        fut = cli.call_async(SetParameters.Request(parameters=[Parameter(name=name, value=pv)]))
        assert self.spin(fut.done)
        r = fut.result().results[0]
        return {"successful": r.successful, "reason": r.reason}


def goal_pose(msg: Any) -> Pose:
    p = msg.pose
    return Pose(p.position.x, p.position.y, yaw_of(p.orientation, "goal"))


def main() -> int:
    rclpy.init()
    probe = Probe()
    out: dict[str, Any] = {}
    s0 = probe.stamp()
    probe.view(s0, probe.env.pose)
    out["first_goal"] = probe.spin(lambda: len(probe.goals) >= 1)
    g1 = goal_pose(probe.goals[-1])
    # bad input, one of each; none may stop the node
    # (spaced: the node keeps the latest message of a topic, as a map subscriber does)
    for send in (lambda: probe.send_map(probe.stamp(), short=True),
                 lambda: probe.send_map(probe.stamp(), resolution=0.0),
                 lambda: probe.send_pose(g1, probe.stamp(), x=math.nan),
                 lambda: probe.send_pose(g1, probe.stamp(), x=-50.0),
                 lambda: probe.send_pose(g1, probe.stamp(), frame="odom")):
        send()
        probe.spin(lambda: False, timeout=0.5)
    out["goals_after_bad_input"] = len(probe.goals)
    s = probe.stamp()
    probe.view(s, g1)  # the robot reached the goal: the node plans again
    out["still_planning"] = probe.spin(lambda: len(probe.goals) >= 2)
    # parameters: refused when invalid, with the reason
    out["bad_options"] = probe.set_param("planner_options", "bogus_option: 1")
    out["bad_coverage"] = probe.set_param("coverage_target", 2.0)
    out["good_timeout"] = probe.set_param("replan_timeout", 300.0)
    # control
    out["stop"] = probe.call("stop").success
    g2 = goal_pose(probe.goals[-1])
    n_before = len(probe.goals)
    probe.view(probe.stamp(), g2)
    probe.spin(lambda: False, timeout=2.0)
    out["goals_while_stopped"] = len(probe.goals) - n_before
    out["stopped_status"] = any(st.get("state") == "stopped" for st in probe.status)
    out["start"] = probe.call("start").success
    out["goal_after_start"] = probe.spin(lambda: len(probe.goals) > n_before)
    n_before = len(probe.goals)
    out["plan_once"] = probe.call("plan_once").success
    out["goal_after_plan_once"] = probe.spin(lambda: len(probe.goals) > n_before)
    # the pose from odometry instead
    out["odom_param"] = probe.set_param("pose_source", "odom")
    g = goal_pose(probe.goals[-1])
    n_before = len(probe.goals)
    s = probe.stamp()
    probe.send_map(s)
    odom = Odometry()
    ps = topics.pose_stamped(g, (0.0, 0.0, 0.0), "map", s)
    odom.header, odom.pose.pose = ps.header, ps.pose
    probe.odom_pub.publish(odom)
    out["goal_from_odom"] = probe.spin(lambda: len(probe.goals) > n_before)
    # a goal not reached is re-planned after replan_timeout
    n_before = len(probe.goals)
    out["timeout_param"] = probe.set_param("replan_timeout", 0.5)
    out["goal_after_timeout"] = probe.spin(lambda: len(probe.goals) > n_before)
    probe.set_param("replan_timeout", 300.0)
    last = probe.goals[-1]
    stamp = last.header.stamp.sec * 1_000_000_000 + last.header.stamp.nanosec
    probe.spin(lambda: any(st.get("goal_stamp_ns") == stamp for st in probe.status))
    out["status_states"] = sorted({st.get("state") for st in probe.status})
    planned = [st for st in probe.status if st.get("goal_stamp_ns") == stamp]
    out["frontiers"] = planned[-1]["frontiers"] if planned else None
    out["goal_in_status"] = planned[-1]["goal"] if planned else None
    out["last_goal"] = list(goal_pose(last))
    print(json.dumps(out), flush=True)
    probe.node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
