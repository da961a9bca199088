"""Joining and leaving the ROS 2 graph: the ``rclpy`` context and the spin loop."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from hqcnbv.ros import require_rclpy

__all__ = ["ros_context", "spin_until"]


@contextmanager
def ros_context(ros_args: Sequence[str] = ()) -> Iterator[Any]:
    """Initialise ``rclpy`` (with ``--ros-args`` ``ros_args``) and shut it down afterwards.

    ``rclpy``'s own signal handlers stay off: the command line's turn SIGINT and SIGTERM into
    :class:`KeyboardInterrupt`, so every ``finally`` (a recording's close) runs.
    """
    rclpy = require_rclpy()
    from rclpy.signals import SignalHandlerOptions

    args = ["hqcnbv", "--ros-args", *ros_args] if ros_args else None
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield rclpy
    finally:
        rclpy.try_shutdown()


def spin_until(node: Any, done: Callable[[], bool] | None = None, *,
               linger: float = 0.0) -> None:
    """Spin ``node`` until ``done()`` (forever without it), then ``linger`` seconds more so
    that its last messages are delivered."""
    import rclpy

    while done is None or not done():
        rclpy.spin_once(node, timeout_sec=0.1)
    end = time.monotonic() + linger
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
