"""Motion: trajectory validation against the robot's map and the classical fallback."""

from __future__ import annotations

from hqcnbv.motion.model import Execution, MotionModel, polyline_length

__all__ = ["Execution", "MotionModel", "polyline_length"]
