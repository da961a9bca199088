"""``hqcnbv ros``: the planner as the ROS 2 node ``hqcnbv_planner``, its flags the node's initial
parameters (:class:`hqcnbv.ros.params.NodeOptions`), all checked and the planner built before
the node joins the graph; ``--ros-args`` passes the rest of the line to ROS.
"""

from __future__ import annotations

import argparse
import logging
from typing import Any

import yaml

from hqcnbv.cli.flags import as_flag
from hqcnbv.cli.run import add_planner_flags, add_robot_flags, planner_options
from hqcnbv.errors import ConfigError
from hqcnbv.ros.params import POSE_SOURCES, NodeOptions

__all__ = ["register", "run", "node_options"]

log = logging.getLogger(__name__)

_FLAGS = {"seed": "--seed", "fov": "--fov", "range": "--range", "clearance": "--clearance",
          "resolution": "--resolution", "coverage_target": "--coverage",
          "pose_source": "--pose-source", "goal_tolerance": "--goal-tolerance",
          "heading_tolerance": "--heading-tolerance", "replan_timeout": "--replan-timeout",
          "map_wait": "--map-wait"}
_DEFAULT = NodeOptions()


def register(subparsers: Any) -> None:
    """Add the ``ros`` subcommand."""
    p = subparsers.add_parser(
        "ros", help="run the planner as the ROS 2 node hqcnbv_planner (the ros2 extra)",
        description="Run the planner as the ROS 2 node hqcnbv_planner: it reads map "
                    "(nav_msgs/OccupancyGrid) and amcl_pose or odom, and publishes goal_pose "
                    "(geometry_msgs/PoseStamped), ~/plan (nav_msgs/Path), ~/views "
                    "(visualization_msgs/MarkerArray) and ~/status (std_msgs/String, JSON); "
                    "services ~/start, ~/stop, ~/plan_once (std_srvs/Trigger). Every flag "
                    "is a node parameter of the same name (underscores).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_planner_flags(p)
    add_robot_flags(p)
    p.add_argument("--resolution", type=float, default=None, metavar="R",
                   help="the planner's cell size [m/cell]; default 0.25 or the map's own if "
                        "coarser (the map loader's rule)")
    p.add_argument("--coverage", type=float, default=_DEFAULT.coverage_target, metavar="C",
                   help="stop once the coverage estimate (known cells / all map cells) "
                        "reaches C, in (0, 1]")
    p.add_argument("--pose-source", choices=POSE_SOURCES, default=_DEFAULT.pose_source,
                   help="where the robot's map-frame pose comes from")
    p.add_argument("--goal-tolerance", type=float, default=_DEFAULT.goal_tolerance,
                   metavar="M", help="the goal is reached within this distance [m]")
    p.add_argument("--heading-tolerance", type=float, default=_DEFAULT.heading_tolerance,
                   metavar="RAD", help="... and this heading difference [rad]")
    p.add_argument("--replan-timeout", type=float, default=_DEFAULT.replan_timeout,
                   metavar="S", help="re-plan when a goal is not reached after S seconds "
                                     "(0: never)")
    p.add_argument("--map-wait", type=float, default=_DEFAULT.map_wait, metavar="S",
                   help="wait up to S seconds for a map at least as recent as the pose")
    p.add_argument("--record", default=None, metavar="RUN.mcap",
                   help="record the node's inputs and outputs as a rosbag2 .mcap file")
    p.add_argument("--ros-args", nargs=argparse.REMAINDER, default=[], dest="ros_args",
                   help="the rest of the line goes to ROS (e.g. -r map:=/slam/map)")
    p.set_defaults(func=run)


def node_options(args: argparse.Namespace) -> NodeOptions:
    """The node's parameters from the flags, checked (the planner is built once)."""
    opts = planner_options(args)
    with as_flag(_FLAGS):
        node = NodeOptions(
            planner=args.planner,
            planner_options=yaml.safe_dump(opts, sort_keys=True) if opts else "",
            seed=args.seed, fov=args.fov, range=args.range_, clearance=args.clearance,
            resolution=0.0 if args.resolution is None else args.resolution,
            coverage_target=args.coverage, pose_source=args.pose_source,
            goal_tolerance=args.goal_tolerance, heading_tolerance=args.heading_tolerance,
            replan_timeout=args.replan_timeout, map_wait=args.map_wait)
    if args.resolution is not None and not args.resolution > 0:
        raise ConfigError(f"must be positive, got {args.resolution!r}", source="--resolution")
    return node.checked()


def run(args: argparse.Namespace) -> int:
    """Run ``hqcnbv ros`` until interrupted; returns the exit code."""
    options = node_options(args)
    from hqcnbv.ros.record import Recorder

    recorder = Recorder(args.record) if args.record else None
    from hqcnbv.ros import require_rclpy

    try:
        require_rclpy()
    except BaseException:
        if recorder is not None:
            recorder.close()
        raise
    from hqcnbv.ros.graph import ros_context, spin_until
    from hqcnbv.ros.node import make_planner_node

    try:
        with ros_context(args.ros_args):
            node = make_planner_node(options, record=recorder)
            log.info("node %s: planner %s", node.get_fully_qualified_name(), options.planner)
            try:
                spin_until(node)
            finally:
                node.destroy_node()
    finally:
        if recorder is not None:
            recorder.close()
    return 0
