"""The ``tour`` planner: a global coverage tour through the frontier clusters, refined
locally, in the manner of FUEL (Zhou et al., RA-L 2021) and TARE (Cao et al., RSS 2021).

- :mod:`~hqcnbv.planners.tour.options`: :class:`TourOptions`.
- :mod:`~hqcnbv.planners.tour.clusters`: frontier clusters, updated incrementally and split.
- :mod:`~hqcnbv.planners.tour.viewpoints`: viewpoint candidates of a cluster by predicted gain.
- :mod:`~hqcnbv.planners.tour.info`: the frontier information structure (clusters with their
  candidates), redone only where the map changed.
- :mod:`~hqcnbv.planners.tour.costs`: path plus turn costs from per-viewpoint distance fields.
- :mod:`~hqcnbv.planners.tour.atsp`: the open asymmetric TSP, exact (Held-Karp) and by
  OR-Tools' guided local search.
- :mod:`~hqcnbv.planners.tour.refine`: the local refinement over the tour's first clusters.
- :mod:`~hqcnbv.planners.tour.planner`: :class:`TourPlanner`, which ties them together.
"""

from __future__ import annotations

from hqcnbv.planners.tour.options import TourOptions
from hqcnbv.planners.tour.planner import TourPlanner

__all__ = ["TourPlanner", "TourOptions"]
