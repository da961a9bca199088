"""The planner node's parameters: one frozen dataclass, checked as the CLI checks its flags."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int, check_real
from hqcnbv.foundation.yamlio import load_yaml_text
from hqcnbv.planners import make_planner
from hqcnbv.planners.base import Planner
from hqcnbv.sensor.camera import Camera

__all__ = ["NodeOptions", "POSE_SOURCES"]

POSE_SOURCES: tuple[str, ...] = ("amcl_pose", "odom")


@dataclass(frozen=True)
class NodeOptions(OptionsMixin):
    """Parameters of the planner node.

    Attributes
    ----------
    planner : str
        A registered planner name.
    planner_options : str
        The planner's options as a YAML mapping (``""``: the defaults).
    seed : int
        Seeds the planner's generator, as ``hqcnbv run --seed`` does.
    fov : float
        Camera field of view [rad], in ``(0, 2*pi]``.
    range : float
        Camera range [m].
    clearance : float
        Robot clearance radius [m].
    resolution : float
        The planner's cell size [m/cell]; 0: 0.25 or the map's own if coarser (the map
        loader's default).
    coverage_target : float
        Stop once the coverage estimate (known cells over all cells of the map) reaches it, in
        ``(0, 1]``.
    pose_source : str
        ``"amcl_pose"`` (``geometry_msgs/PoseWithCovarianceStamped`` on ``amcl_pose``) or
        ``"odom"`` (``nav_msgs/Odometry`` on ``odom``, taken to be in the map frame).
    goal_tolerance : float
        The goal is reached within this distance [m] ...
    heading_tolerance : float
        ... and this heading difference [rad].
    replan_timeout : float
        Re-plan when a goal has not been reached after this long [s]; 0: never.
    map_wait : float
        Plan from a map stamped no earlier than the pose that triggers the plan, waiting at
        most this long for one [s] (0: plan from the latest map at once).
    occupied_thresh, free_thresh : float
        ``map_server``'s occupancy thresholds in ``[0, 1]`` for the map's 0..100 values.

    Notes
    -----
    Every field is a ROS parameter of the node ``hqcnbv_planner`` of the same name. A change is
    refused at set time, with the one-line reason, unless the whole set is valid: the planner's
    options go through the planner's own ``from_dict`` (via :func:`hqcnbv.planners.make_planner`)
    and the camera through :class:`~hqcnbv.sensor.camera.Camera`.
    """

    planner: str = "hqc"
    planner_options: str = ""
    seed: int = 0
    fov: float = 2.0 * math.pi / 3.0
    range: float = 8.0
    clearance: float = 0.25
    resolution: float = 0.0
    coverage_target: float = 0.95
    pose_source: str = "amcl_pose"
    goal_tolerance: float = 0.1
    heading_tolerance: float = 0.1
    replan_timeout: float = 120.0
    map_wait: float = 2.0
    occupied_thresh: float = 0.65
    free_thresh: float = 0.25

    def __post_init__(self) -> None:
        if not isinstance(self.planner, str) or not self.planner:
            raise ConfigError(f"expected a planner name, got {self.planner!r}", field="planner")
        if not isinstance(self.planner_options, str):
            raise ConfigError("expected a YAML mapping as text", field="planner_options")
        check_int(self.seed, "seed", minimum=0)
        check_real(self.resolution, "resolution", low=0.0)
        check_real(self.clearance, "clearance", low=0.0)
        check_real(self.coverage_target, "coverage_target", low=0.0, high=1.0, low_open=True)
        check_choice(self.pose_source, "pose_source", POSE_SOURCES)
        for name in ("goal_tolerance", "heading_tolerance", "replan_timeout", "map_wait"):
            check_real(getattr(self, name), name, low=0.0)
        for name in ("occupied_thresh", "free_thresh"):
            check_real(getattr(self, name), name, low=0.0, high=1.0)
        self.camera  # noqa: B018 - checks fov and range

    @property
    def camera(self) -> Camera:
        """The camera the planner plans for."""
        return Camera(fov=self.fov, range=self.range)

    @property
    def options(self) -> dict[str, Any]:
        """The planner options, parsed (YAML, safe loading)."""
        if not self.planner_options.strip():
            return {}
        data = load_yaml_text(self.planner_options, source="planner_options")
        if data is None:
            return {}
        if not isinstance(data, dict) or not all(isinstance(k, str) for k in data):
            raise ConfigError("expected a mapping of option names to values",
                              source="planner_options")
        return data

    def make_planner(self) -> Planner:
        """The planner, its options checked by the planner's own ``from_dict``."""
        return make_planner(self.planner, self.options)

    def checked(self) -> NodeOptions:
        """``self`` once the planner and its options are known valid."""
        self.make_planner()
        return self
