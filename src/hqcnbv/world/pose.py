"""The robot's pose."""

from __future__ import annotations

import math
from typing import NamedTuple

__all__ = ["Pose", "wrap_angle"]


def wrap_angle(theta: float) -> float:
    """``theta`` wrapped into ``[-pi, pi)`` [rad]."""
    return (theta + math.pi) % (2.0 * math.pi) - math.pi


class Pose(NamedTuple):
    """A camera viewpoint ``v = (x, y, theta)``: position [units], heading [rad] from +x."""

    x: float
    y: float
    theta: float
