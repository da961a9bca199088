"""Deprecated: the map features moved to :mod:`hqcnbv.planners.hqc.features` (removed in 0.3)."""

from __future__ import annotations

from types import ModuleType

from hqcnbv.foundation.deprecation import moved_names


def _features() -> ModuleType:
    from hqcnbv.planners.hqc import (  # layer-exception: deprecated alias, removed in 0.3
        features,
    )
    return features


def _maps() -> ModuleType:
    from hqcnbv.planners.hqc.features import (  # layer-exception: deprecated alias
        maps,
    )
    return maps


def _moves() -> ModuleType:
    from hqcnbv.planners.hqc import (  # layer-exception: deprecated alias, removed in 0.3
        moves,
    )
    return moves


def _geometry() -> ModuleType:
    from hqcnbv.planners import (  # layer-exception: deprecated alias, removed in 0.3
        geometry,
    )
    return geometry


__getattr__ = moved_names(__name__, {
    **dict.fromkeys(("FeatureOptions", "Features", "compute_features", "sector_masks",
                     "geodesic_to_frontier", "CARDINALS", "DIAGONALS"), _features),
    "standable": _maps,
    "reachable_point": _moves,
    "has_frontier": _geometry,
})
