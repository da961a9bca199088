"""The planner interface: what a planner sees (the robot's map ``M``, its pose and the static
facts of the episode, never the ground truth; the ``oracle`` bound, not an online planner, is
the one exception), what it returns, and the registry by name.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from hqcnbv.foundation.registry import Registry
from hqcnbv.foundation.validation import check_choice, check_int, check_positive, check_real
from hqcnbv.motion.model import MotionModel, Point
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.pose import Pose

__all__ = [
    "PlanningContext",
    "Observation",
    "Proposal",
    "Planner",
    "check_positive",
    "check_int",
    "check_real",
    "check_choice",
    "PLANNERS",
    "make_planner",
    "planner_names",
    "planner_class",
]


@dataclass(frozen=True)
class PlanningContext:
    """Static facts of an episode that a planner may use.

    Attributes
    ----------
    width, height : float
        Area size [units].
    resolution : float
        Grid cell size [units/cell].
    camera : Camera
        The robot's camera.
    motion : MotionModel
        The motion rules the loop validates with.
    """

    width: float
    height: float
    resolution: float
    camera: Camera
    motion: MotionModel

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_rows, n_cols)`` of the map."""
        return (int(round(self.height / self.resolution)), int(round(self.width / self.resolution)))


@dataclass(frozen=True)
class Observation:
    """What a planner sees at a step.

    Attributes
    ----------
    map : ndarray of int8, shape (n_rows, n_cols)
        The robot's map ``M`` (-1 unknown, 0 free, 100 occupied), read-only.
    pose : Pose
        The current pose.
    view : int
        Number of views taken so far (1 after the start observation).
    context : PlanningContext
        Static facts of the episode.
    """

    map: NDArray[np.int8]
    pose: Pose
    view: int
    context: PlanningContext


@dataclass(frozen=True)
class Proposal:
    """A planner's answer: the next viewpoint and the path to it.

    Attributes
    ----------
    pose : Pose
        The next viewpoint ``(x, y, theta)``.
    via : tuple of (x, y)
        Intermediate waypoints between the current position and ``pose`` [units]; empty for a
        straight move.
    done : bool
        The planner has nothing left to explore (the loop stops; ``pose`` is ignored).
    diagnostics : Mapping
        JSON-serialisable facts about this step, recorded in the episode.
    """

    pose: Pose
    via: tuple[Point, ...] = ()
    done: bool = False
    diagnostics: Mapping[str, Any] = field(default_factory=dict)


@runtime_checkable
class Planner(Protocol):
    """A next-best-view planner.

    Attributes
    ----------
    name : str
        Registry name.
    options : Any
        A frozen dataclass of every option, with ``to_dict``.
    """

    name: str
    options: Any

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        """Start a new episode; all randomness must come from ``rng``."""
        ...

    def plan(self, obs: Observation) -> Proposal:
        """Propose the next viewpoint from what the robot knows."""
        ...


PLANNERS = Registry("planner", {
    "random": "hqcnbv.planners.random:RandomPlanner",
    "frontier": "hqcnbv.planners.frontier:FrontierPlanner",
    "rhnbv": "hqcnbv.planners.rhnbv:RhnbvPlanner",
    "greedy": "hqcnbv.planners.greedy:GreedyPlanner",
    "hqc": "hqcnbv.planners.hqc:HQCPlanner",
    "tour": "hqcnbv.planners.tour:TourPlanner",
    "independent": "hqcnbv.planners.team.independent:IndependentPlanner",
    "coordinated": "hqcnbv.planners.team.joint:CoordinatedPlanner",
    "coordinated-greedy": "hqcnbv.planners.team.coordinated_greedy:CoordinatedGreedyPlanner",
    "joint-exact": "hqcnbv.planners.team.joint:JointExactPlanner",
    "joint-anneal": "hqcnbv.planners.team.joint:JointAnnealPlanner",
}, group="hqcnbv.planners")
"""Every planner by name; other packages add theirs through the ``hqcnbv.planners`` entry points.
The team planners (``independent``, ``coordinated``, ``coordinated-greedy``, ``joint-exact``,
``joint-anneal``) also plan a team of one (:mod:`hqcnbv.planners.teamplan`)."""

planner_names = PLANNERS.names
planner_class = PLANNERS.get
make_planner = PLANNERS.make

