"""Options of the oracle bound."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int, check_positive, check_real
from hqcnbv.sensor.camera import Camera

__all__ = ["OracleOptions"]

@dataclass(frozen=True, kw_only=True)
class OracleOptions(OptionsMixin):
    """How the oracle bound is computed.

    Attributes
    ----------
    levels : tuple of float
        Coverage levels in ``(0, 1]``.
    spacing : float
        Lattice spacing of candidate positions [units].
    headings : int
        Candidate headings per position.
    camera : Camera
        The sensor (default: the loop's camera, FOV 2*pi/3, range 8 units).
    clearance : float
        Robot clearance radius [units]; positions must satisfy the loop's clearance rule.
    time_limit : float or None
        HiGHS's wall-clock limit per level [s] (the solver's own option, not a test timing;
        ``None`` or ``inf``: none).
    node_limit : int or None
        HiGHS's branch-and-bound node limit per level (a work budget).
    prune, merge : bool
        Dominance pruning of candidates and merging of equivalent cells (both exact).
    lagrange_iterations : int
        Subgradient steps of the Lagrangian lower bound (0: skip it); a lower bound that holds
        when the MILP stops at its limit before its own bound is useful.
    exact : bool
        Solve the exact MILP (default). ``False`` keeps only the greedy cover (upper bound)
        and the counting and Lagrangian lower bounds: minutes faster on S1-S4, where HiGHS
        proves nothing within its limit anyway.
    """

    levels: tuple[float, ...] = (0.9, 0.95)
    spacing: float = 0.5
    headings: int = 16
    camera: Camera = field(default_factory=Camera)
    clearance: float = 0.25
    time_limit: float | None = 60.0
    node_limit: int | None = None
    prune: bool = True
    merge: bool = True
    lagrange_iterations: int = 300
    exact: bool = True

    def __post_init__(self) -> None:
        levels = tuple(self.levels)
        if not levels:
            raise ConfigError("give at least one level", field="levels")
        for lv in levels:
            check_real(lv, "levels", low=0.0, low_open=True, high=1.0)
        object.__setattr__(self, "levels", tuple(float(lv) for lv in levels))
        check_positive(self.spacing, "spacing")
        check_count(self.headings, "headings", minimum=1)
        check_positive(self.clearance, "clearance", allow_zero=True)
        if self.time_limit is not None and self.time_limit != math.inf:
            check_positive(self.time_limit, "time_limit")
        if self.node_limit is not None:
            check_int(self.node_limit, "node_limit", minimum=1)
        check_count(self.lagrange_iterations, "lagrange_iterations", limit="max_iterations")
        if not isinstance(self.camera, Camera):
            raise ConfigError(f"expected a Camera, got {self.camera!r}", field="camera")

    def settings(self) -> dict[str, Any]:
        """Every option but the levels, as JSON-ready types (the record's ``settings``)."""
        out = self.to_dict()
        del out["levels"]
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None, *,
                  source: str = "options") -> OracleOptions:
        """The options from :meth:`to_dict`'s output; ``camera`` may be a mapping."""
        kw = dict(d or {})
        if isinstance(kw.get("camera"), Mapping):
            try:
                kw["camera"] = Camera.from_dict(dict(kw["camera"]))
            except ConfigError as exc:
                raise ConfigError(exc.message, source=source,
                                  field=f"camera.{exc.field}") from None
            except TypeError as exc:
                raise ConfigError(str(exc), source=source, field="camera") from None
        out: OracleOptions = super().from_dict(kw, source=source)
        return out
