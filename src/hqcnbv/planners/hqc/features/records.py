"""The records of the ``hqc`` features: how they are computed and what they are."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_positive
from hqcnbv.planners.hqc.features.modes import E_MODES
from hqcnbv.planners.hqc.moves import Candidate

__all__ = ["FeatureOptions", "Features"]

_WEIGHTINGS = ("visible", "all")
_NORMALISE = ("sector_area", "in_area")
_COVERAGE = ("known", "known_free")
_TARGETS = ("mean_bearing", "centroid", "best_gain")


@dataclass(frozen=True)
class FeatureOptions(OptionsMixin):
    """How the map features are computed (definitions: :func:`~.compute.compute_features`).

    Parameters
    ----------
    e_mode : {"reachable", "density", "candidates"}
        What ``e_k`` measures (one function each in :data:`~.modes.E_MODES`): ``"density"``
        the unexplored fraction of sector ``k`` around the robot (the paper's words);
        ``"reachable"`` (default) the best camera view gain, over the table headings, at the
        position the robot would actually reach moving ``probe_step`` along sector ``k``'s
        centre direction (the loop's own motion rules and fallback, on ``M``), over the cells
        of a full camera wedge; ``"candidates"`` the same gain at the best of the decodable
        moves in the sector (every move's position and gain recorded, for the map-ranked
        decoding). Both view-gain modes descend the geodesic distance towards the nearest
        frontier instead when no position sees anything unknown.
    probe_step : float, optional
        Probe move length [units]; ``None`` uses the longest decode step.
    margin : float
        Back-off [units] of a probe move that the motion rules cut short (see
        :func:`~hqcnbv.planners.hqc.moves.reachable_point`); the planner's map-aware decoding
        uses the same margin.
    unknown_decay : float, optional
        In the view-gain modes each unknown cell's gain is weighted by
        ``exp(-max(depth - res, 0) / unknown_decay)``, ``depth`` [units] being its distance
        to the nearest known-free cell: unknown space just beyond a frontier is likely seen,
        unknown space deep inside an unexplored region (or an obstacle) likely hidden by
        what is not yet known. ``None``: every visible unknown cell counts 1 (optimistic).
    radius : float, optional
        Feature radius ``R`` [units]; ``None`` uses the camera range.
    adaptive_radius : bool
        Double ``R`` (up to the area diagonal) while no unknown cell counts.
    weighting : {"visible", "all"}
        ``"visible"``: count only unknown cells visible from the robot through known-occupied
        cells (360-degree view); ``"all"``: every unknown cell within ``R``.
    normalise : {"sector_area", "in_area"}
        Denominator of ``e_k``: a full quarter-disc of radius ``R`` or the sector's cells
        inside the area.
    relative : bool
        Divide the cardinal (and, separately, the diagonal) ``e_k`` by their maximum, so the
        largest is 1 (scale-free direction preferences late in an episode; default).
    d_max : float, optional
        Normalising distance of ``d_obs`` [units]; ``None`` uses the camera range.
    coverage : {"known", "known_free"}
        Estimate ``c``: known over all cells, or known free over all not-known-occupied cells.
    target : {"best_gain", "mean_bearing", "centroid"}
        How the target angle is chosen: ``"best_gain"`` (default) the table heading of the
        largest view gain (at the probe position of the best cardinal sector in
        ``"reachable"`` mode, at the pose in ``"density"`` mode); ``"mean_bearing"`` the
        circular mean bearing of the counted unknown cells; ``"centroid"`` the bearing of
        their centroid.
    """

    e_mode: str = "reachable"
    probe_step: float | None = None
    margin: float = 1.0
    unknown_decay: float | None = 2.0
    radius: float | None = None
    adaptive_radius: bool = True
    weighting: str = "visible"
    normalise: str = "sector_area"
    relative: bool = True
    d_max: float | None = None
    coverage: str = "known"
    target: str = "best_gain"

    def __post_init__(self) -> None:
        for name, value, allowed in (("e_mode", self.e_mode, tuple(E_MODES)),
                                     ("weighting", self.weighting, _WEIGHTINGS),
                                     ("normalise", self.normalise, _NORMALISE),
                                     ("coverage", self.coverage, _COVERAGE),
                                     ("target", self.target, _TARGETS)):
            check_choice(value, name, allowed)
        for name, v in (("radius", self.radius), ("d_max", self.d_max),
                        ("probe_step", self.probe_step), ("unknown_decay", self.unknown_decay)):
            if v is not None:
                check_positive(v, name)


@dataclass(frozen=True)
class Features:
    """The map features of one planning step.

    Attributes
    ----------
    e_E, e_N, e_W, e_S : float
        Unexplored fraction of the cardinal sectors, in ``[0, 1]``.
    e_NE, e_NW, e_SW, e_SE : float
        Unexplored fraction of the diagonal sectors, in ``[0, 1]``.
    d_obs : float
        Distance to the nearest known obstacle or the border [units].
    d_max : float
        Normalising distance [units].
    c : float
        Coverage estimated from the map, in ``[0, 1]``.
    rho : float
        Normalised density of unexplored cells around the robot, in ``[0, 1]``.
    D : float
        Angular dispersion of the unexplored cells, in ``[0, 1]``.
    target_angle : float
        Target heading [rad], in ``[-pi, pi)``.
    b : tuple of int
        Target-heading bits as ``+1`` (bit 1) / ``-1`` (bit 0), orientation qubit order.
    radius : float
        Feature radius actually used [units].
    n_unknown : int
        Number of counted unknown cells.
    frontier : bool
        Whether the map has a frontier cell, a known-free cell with an unknown 4-neighbour
        (:func:`hqcnbv.planners.geometry.has_frontier`).
    source : str
        What the ``e_k`` measure: ``"density"``, ``"view_gain"`` or ``"geodesic"``.
    anticipated : tuple of (x, y)
        Probe positions [units] per sector (E, N, W, S, NE, NW, SW, SE) in ``"reachable"``
        and ``"candidates"`` modes (the best candidate's position per sector); the pose's
        position for every sector otherwise.
    candidates : tuple of (x, y, gain, heading)
        ``"candidates"`` mode: every decodable move, ordered by (direction, adjustment value,
        distance value), with the position the robot would reach [units], its best view gain
        [weighted cells] and the heading of that gain [rad]; empty otherwise.
    """

    e_E: float
    e_N: float
    e_W: float
    e_S: float
    e_NE: float
    e_NW: float
    e_SW: float
    e_SE: float
    d_obs: float
    d_max: float
    c: float
    rho: float
    D: float
    target_angle: float
    b: tuple[int, ...]
    radius: float
    n_unknown: int
    frontier: bool
    source: str = "density"
    anticipated: tuple[tuple[float, float], ...] = ()
    candidates: tuple[Candidate, ...] = ()

    @property
    def proximity(self) -> float:
        """``min(d_obs / d_max, 1)``."""
        return min(self.d_obs / self.d_max, 1.0) if self.d_max > 0 else 1.0

    def e(self, name: str) -> float:
        """``e_<name>`` by sector name (``"E"``, ..., ``"SE"``)."""
        return float(getattr(self, f"e_{name}"))

    def to_dict(self) -> dict[str, Any]:
        # field by field: dataclasses.asdict deep-copies the candidate tuples (measured ~5 ms
        # a planning step); every field is a number, a bool, a string or a tuple of numbers
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d["b"] = list(self.b)
        d["anticipated"] = [list(p) for p in self.anticipated]
        d["candidates"] = [list(p) for p in self.candidates]
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Features:
        d = dict(d)
        d["b"] = tuple(int(v) for v in d["b"])
        d["anticipated"] = tuple(tuple(float(v) for v in p) for p in d.get("anticipated", ()))
        d["candidates"] = tuple(tuple(float(v) for v in p)  # type: ignore[misc]
                                for p in d.get("candidates", ()))
        return cls(**d)
