"""Deprecated: the map features moved to :mod:`hqcnbv.planners.hqc.features` (removed in 0.3)."""

from __future__ import annotations

from typing import Any

from hqcnbv.quantum._deprecated import moved, no_attribute

_MOVED = frozenset({"FeatureOptions", "Features", "compute_features", "sector_masks",
                    "geodesic_to_frontier", "CARDINALS", "DIAGONALS"})


def __getattr__(name: str) -> Any:
    if name == "has_frontier":
        from hqcnbv.planners import (  # layer-exception: deprecated alias, removed in 0.3
            geometry,
        )
        return moved(__name__, name, geometry)
    if name == "standable":
        from hqcnbv.planners.hqc.features import (  # layer-exception: deprecated alias
            maps,
        )
        return moved(__name__, name, maps)
    if name == "reachable_point":
        from hqcnbv.planners.hqc import (  # layer-exception: deprecated alias, removed in 0.3
            moves,
        )
        return moved(__name__, name, moves)
    if name in _MOVED:
        from hqcnbv.planners.hqc import (  # layer-exception: deprecated alias, removed in 0.3
            features,
        )
        return moved(__name__, name, features)
    raise no_attribute(__name__, name)
