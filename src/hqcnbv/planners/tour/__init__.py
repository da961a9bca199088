"""The ``tour`` planner (:class:`TourPlanner`, :mod:`.planner`; options :mod:`.options`): an open
asymmetric TSP (:mod:`.atsp`, path plus turn costs :mod:`.costs`) through viewpoints
(:mod:`.viewpoints`, gains :mod:`.gains`, :mod:`.gainmemo`) of incrementally updated frontier
clusters (:mod:`.clusters`, information structure :mod:`.info`), refined locally (:mod:`.refine`).
"""

from __future__ import annotations

from hqcnbv.planners.tour.options import TourOptions
from hqcnbv.planners.tour.planner import TourPlanner

__all__ = ["TourPlanner", "TourOptions"]
