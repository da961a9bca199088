"""``hqcnbv ros-sim``: a simulated robot on the ROS 2 graph for ``hqcnbv ros`` to explore, writing
``DIR/episode.json`` and ``DIR/episode.png`` when the episode ends, as ``hqcnbv run`` does.
"""

from __future__ import annotations

import argparse
from typing import Any

from hqcnbv.cli.run import add_episode_flags, print_summary, validate, write_outputs

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    """Add the ``ros-sim`` subcommand."""
    p = subparsers.add_parser(
        "ros-sim", help="a simulated robot on the ROS 2 graph for hqcnbv ros (the ros2 extra)",
        description="Simulate a robot on the ROS 2 graph: publish its map on map "
                    "(nav_msgs/OccupancyGrid: -1 unknown, 0 free, 100 occupied) and its pose "
                    "on amcl_pose, execute each goal_pose (with hqcnbv_planner/plan) by the "
                    "loop's motion rules, and write DIR/episode.json and DIR/episode.png "
                    "when the episode ends (the loop's end rules, or the planner's status "
                    "done). Scene coordinates are the map frame.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_episode_flags(p)
    p.add_argument("--frame", default="map", help="the frame of the map and the pose")
    p.add_argument("--ros-args", nargs=argparse.REMAINDER, default=[], dest="ros_args",
                   help="the rest of the line goes to ROS (e.g. -r map:=/sim/map)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hqcnbv ros-sim`` until the episode ends; returns the exit code."""
    env, _, out = validate(args)
    scene = env.scene
    from hqcnbv.ros import require_rclpy

    require_rclpy()
    from hqcnbv.ros.graph import ros_context, spin_until
    from hqcnbv.ros.sim import make_sim_node

    with ros_context(args.ros_args):
        node = make_sim_node(env, frame=args.frame)
        try:
            spin_until(node, lambda: bool(node.done), linger=0.5)
            episode = node.episode()
        finally:
            node.destroy_node()
    written = write_outputs(scene, episode, out, gif=False)
    print_summary(f"hqcnbv ros-sim: {scene.name} / {episode.planner.get('name')}", episode,
                  written)
    return 0
