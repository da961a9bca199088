"""The ``tour`` planner: a global coverage tour through the frontier clusters, refined locally,
in the manner of FUEL (Zhou et al., RA-L 2021) and TARE (Cao et al., RSS 2021). Its parts:
the options (:mod:`.options`), frontier clusters updated incrementally and split
(:mod:`.clusters`), viewpoint candidates by predicted gain (:mod:`.viewpoints`, the gains in
:mod:`.gains` and :mod:`.gainmemo`), the frontier information structure redone only where the
map changed (:mod:`.info`), path plus turn costs (:mod:`.costs`), the open asymmetric TSP
(:mod:`.atsp`), the local refinement (:mod:`.refine`) and :class:`TourPlanner`
(:mod:`.planner`), which ties them together.
"""

from __future__ import annotations

from hqcnbv.planners.tour.options import TourOptions
from hqcnbv.planners.tour.planner import TourPlanner

__all__ = ["TourPlanner", "TourOptions"]
