"""The planner on a ROS 2 graph: the node ``hqcnbv_planner``, a simulated robot, the message
conversions, the node's parameters and the rosbag2 recording. Needs the ``ros2`` extra
(``pip install 'hqcnbv[ros2]'``), which :func:`require_rclpy` names when it is missing; only
:mod:`~hqcnbv.ros.params` and :mod:`~hqcnbv.ros.convert` import without it.
"""

from __future__ import annotations

from typing import Any

from hqcnbv.errors import ConfigError

__all__ = ["require_rclpy", "NODE_NAME", "SIM_NODE_NAME"]

NODE_NAME = "hqcnbv_planner"
SIM_NODE_NAME = "hqcnbv_sim"


def require_rclpy() -> Any:
    """Import and return ``rclpy``, or raise a :class:`ConfigError` naming the extra."""
    try:
        import rclpy
    except ImportError as exc:
        raise ConfigError(f"the ROS 2 commands need rclpy and the message packages ({exc}): "
                          "pip install 'hqcnbv[ros2]'", source="ros2") from None
    return rclpy
