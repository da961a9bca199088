"""The ``random`` planner: a random valid move and a random heading (a sanity baseline)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_positive, check_real
from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.world.pose import Pose

__all__ = ["RandomPlanner", "RandomOptions"]


@dataclass(frozen=True)
class RandomOptions(OptionsMixin):
    """Options of the ``random`` planner.

    Parameters
    ----------
    min_step, max_step : float
        Range of the move length [units].
    tries : int
        Random moves tried per view before staying in place and only turning.
    """

    min_step: float = 0.5
    max_step: float = 4.0
    tries: int = 50

    def __post_init__(self) -> None:
        check_positive(self.min_step, "min_step")
        check_positive(self.max_step, "max_step")
        check_count(self.tries, "tries", minimum=1)
        check_real(self.max_step, "max_step", low=self.min_step)


class RandomPlanner:
    """Uniformly random direction, length and heading; the first valid move wins."""

    name = "random"
    Options = RandomOptions

    def __init__(self, options: RandomOptions | None = None):
        self.options = options or RandomOptions()
        self._rng = np.random.default_rng(0)
        self._context: PlanningContext | None = None

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self._context = context
        self._rng = np.random.default_rng(rng)

    def plan(self, obs: Observation) -> Proposal:
        o, rng, motion = self.options, self._rng, obs.context.motion
        here = (obs.pose.x, obs.pose.y)
        for attempt in range(o.tries):
            phi = rng.uniform(-math.pi, math.pi)
            step = rng.uniform(o.min_step, o.max_step)
            theta = rng.uniform(-math.pi, math.pi)
            target = (here[0] + step * math.cos(phi), here[1] + step * math.sin(phi))
            if motion.segment_is_valid(obs.map, here, target):
                return Proposal(Pose(target[0], target[1], theta),
                                diagnostics={"tries": attempt + 1})
        theta = rng.uniform(-math.pi, math.pi)
        return Proposal(Pose(here[0], here[1], theta), diagnostics={"tries": o.tries,
                                                                      "stayed": True})
