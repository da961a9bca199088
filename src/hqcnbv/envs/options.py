"""The options of the Gymnasium environment: the loop's settings of ``hqcnbv run`` plus the
reward's path cost and the start rule."""

from __future__ import annotations

import math
from dataclasses import dataclass

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_bool, check_int, check_positive, check_real
from hqcnbv.loop.env import DEFAULT_MAX_VIEWS, DEFAULT_STALL_VIEWS
from hqcnbv.sensor.camera import Camera

__all__ = ["ExploreOptions", "RENDER_MODES"]

RENDER_MODES: tuple[str, ...] = ("rgb_array", "human")
"""The render modes of :class:`~hqcnbv.envs.env.ExplorationGymEnv`."""


@dataclass(frozen=True)
class ExploreOptions(OptionsMixin):
    """Settings of one :class:`~hqcnbv.envs.env.ExplorationGymEnv`; the defaults are
    ``hqcnbv run``'s.

    Parameters
    ----------
    fov : float
        Camera field of view [rad], in ``(0, 2*pi]`` (the paper: ``2*pi/3``).
    range : float
        Camera range [units] (the paper: 8).
    clearance : float
        Robot clearance radius [units].
    coverage_target : float
        The episode terminates once coverage reaches it, in ``(0, 1]``.
    max_views : int
        View budget, the start view included; the episode is truncated when it is spent.
    stall_views : int, optional
        The episode is truncated after this many consecutive views that observe nothing new
        (``None``: never).
    path_cost : float
        Weight of the executed path in the reward [1/unit], ``>= 0``.
    random_start : bool
        Start each episode at a pose drawn from the environment's generator (a cell where
        the robot may stand in the ground truth, uniformly, and a uniform heading) instead
        of the scene's start.

    Notes
    -----
    The reward of a step is ``coverage_gain - path_cost * step_length``: the fraction of the
    scene's free cells first observed by the step's view, minus the weighted path length
    [units] the step executed. Over an episode the rewards add up to the final coverage
    minus the start view's coverage minus ``path_cost`` times the total path length.
    """

    fov: float = 2.0 * math.pi / 3.0
    range: float = 8.0
    clearance: float = 0.25
    coverage_target: float = 0.95
    max_views: int = DEFAULT_MAX_VIEWS
    stall_views: int | None = DEFAULT_STALL_VIEWS
    path_cost: float = 0.0
    random_start: bool = False

    def __post_init__(self) -> None:
        Camera(fov=self.fov, range=self.range)  # the camera's own checks of fov and range
        check_positive(self.clearance, "clearance", allow_zero=True)
        check_real(self.coverage_target, "coverage_target", low=0.0, high=1.0, low_open=True)
        check_int(self.max_views, "max_views", minimum=1)
        check_int(self.stall_views, "stall_views", minimum=1, allow_none=True)
        check_positive(self.path_cost, "path_cost", allow_zero=True)
        check_bool(self.random_start, "random_start")

    @property
    def camera(self) -> Camera:
        """The camera of these options."""
        return Camera(fov=self.fov, range=self.range)
