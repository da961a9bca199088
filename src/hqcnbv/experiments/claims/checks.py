"""The checks of the paper's claims, one function per kind of statement, gathered for the claims
table: the ablation and scaling claims (1-5) from :mod:`~.ablations`, the comparisons with the
classical planners (6-11) from :mod:`~.versus` (the targets beyond the paper are checked in
:mod:`~.objective` and :mod:`~.lookahead`).
"""

from __future__ import annotations

from hqcnbv.experiments.claims.ablations import (
    coherence_ceiling,
    convergence,
    coverage_order,
    more_views_to_level,
    scaling,
)
from hqcnbv.experiments.claims.versus import (
    coverage_and_views,
    coverage_lead,
    efficiency_gain,
    path_reduction,
    spread_over_seeds,
    stops_early,
)

__all__ = [
    "more_views_to_level",
    "coverage_order",
    "coherence_ceiling",
    "convergence",
    "scaling",
    "coverage_lead",
    "coverage_and_views",
    "stops_early",
    "path_reduction",
    "efficiency_gain",
    "spread_over_seeds",
]
