"""Map features, every coefficient of the HQC-NBV Hamiltonian from the robot's map ``M`` and
pose only, never the ground truth: :func:`compute_features` defines and computes each quantity
the paper names (unexplored density per cardinal and diagonal sector, obstacle proximity,
coverage, point density, angular dispersion, target angle and its bits), every choice an option
of :class:`FeatureOptions`; each ``e_mode`` is one function of :data:`E_MODES` (:mod:`.modes`).
"""

from __future__ import annotations

from hqcnbv.planners.hqc.features.compute import compute_features
from hqcnbv.planners.hqc.features.maps import frontier_distance, geodesic_to_frontier
from hqcnbv.planners.hqc.features.modes import E_MODES, Scan, SectorScores
from hqcnbv.planners.hqc.features.records import FeatureOptions, Features
from hqcnbv.planners.hqc.features.sectors import CARDINALS, DIAGONALS, SECTOR_ANGLES, sector_masks

__all__ = [
    "FeatureOptions",
    "Features",
    "compute_features",
    "E_MODES",
    "Scan",
    "SectorScores",
    "sector_masks",
    "geodesic_to_frontier",
    "frontier_distance",
    "CARDINALS",
    "DIAGONALS",
    "SECTOR_ANGLES",
]
