"""The sector scores ``e_k`` of the ``hqc`` features: :data:`E_MODES` maps each ``e_mode`` to
a function from the :class:`Scan` of one planning step to :class:`SectorScores`, whose Notes
define its ``e_k``."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.geometry import cell_index
from hqcnbv.planners.hqc.decode_tables import DecodeTables
from hqcnbv.planners.hqc.features.maps import frontier_distance
from hqcnbv.planners.hqc.features.sectors import (
    CARDINALS,
    DIAGONALS,
    SECTOR_ANGLES,
    sector_masks,
)
from hqcnbv.planners.hqc.moves import Candidate, candidate_moves, reachable_point
from hqcnbv.planners.hqc.views import best_view, unknown_weights
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

if TYPE_CHECKING:
    from hqcnbv.planners.hqc.features.records import FeatureOptions

__all__ = ["Scan", "SectorScores", "E_MODES", "density_scores", "reachable_scores",
           "candidate_scores"]


@dataclass(frozen=True)
class Scan:
    """What every feature step reads.

    Attributes
    ----------
    m : ndarray of int8
        The robot's map ``M``.
    pose : Pose
        The robot's pose.
    context : PlanningContext
        Area, resolution, camera and motion rules.
    options : FeatureOptions
        The feature definitions.
    layout, tables
        Qubit layout and decode tables.
    radius : float
        Feature radius ``R`` actually used [units].
    rows, cols : ndarray of intp
        The counted unknown cells.
    disc_r, disc_c : ndarray of intp
        Every in-area cell of the disc of radius ``R``.
    dx, dy, dist : ndarray of float
        Offsets and distances [units] of the counted cells from the pose (the pose's own cell
        left out).
    """

    m: NDArray[np.int8]
    pose: Pose
    context: PlanningContext
    options: FeatureOptions
    layout: QubitLayout
    tables: DecodeTables
    radius: float
    rows: NDArray[np.intp]
    cols: NDArray[np.intp]
    disc_r: NDArray[np.intp]
    disc_c: NDArray[np.intp]
    dx: NDArray[np.float64]
    dy: NDArray[np.float64]
    dist: NDArray[np.float64]

    @property
    def headings(self) -> tuple[float, ...]:
        """The table headings [rad]."""
        return self.tables.heading_table(self.layout)

    @property
    def probe(self) -> float:
        """The probe move length [units]: ``probe_step`` or the longest decode step."""
        o = self.options
        return float(o.probe_step if o.probe_step is not None
                     else max(self.tables.step_table(self.layout)))


@dataclass
class SectorScores:
    """What an ``e_mode`` function returns.

    Attributes
    ----------
    e : dict of str to float
        ``e_k`` per sector name, in ``[0, 1]``.
    source : {"density", "view_gain", "geodesic"}
        What the ``e_k`` measure.
    anticipated : dict of str to (x, y)
        Probe (or best candidate) position per sector [units].
    best_heading : dict of str to float
        Heading of the best view gain per cardinal sector [rad].
    candidates : tuple of Candidate
        Every decodable move (``"candidates"`` mode).
    """

    e: dict[str, float]
    source: str
    anticipated: dict[str, tuple[float, float]] = field(default_factory=dict)
    best_heading: dict[str, float] = field(default_factory=dict)
    candidates: tuple[Candidate, ...] = ()


def density_scores(s: Scan) -> SectorScores:
    """``e_k``: counted unknown cells of sector ``k`` over a full quarter-disc of radius ``R``
    (``normalise="sector_area"``) or over the sector's cells inside the area (``"in_area"``).

    Notes
    -----
    The paper's words. A full quarter-disc holds ``pi R^2 / 4 / res^2`` cells, so ``e_k`` is
    in ``[0, 1]``; ``"in_area"`` makes it a true density.
    """
    res = s.context.resolution
    masks = sector_masks(np.arctan2(s.dy, s.dx))
    counts = {k: float(np.count_nonzero(v)) for k, v in masks.items()}
    if s.options.normalise == "sector_area":
        denom = dict.fromkeys(counts, math.pi * s.radius * s.radius / 4.0 / (res * res))
    else:
        ddx = (s.disc_c + 0.5) * res - s.pose.x
        ddy = (s.disc_r + 0.5) * res - s.pose.y
        dk = np.hypot(ddx, ddy) > 1e-12
        dmask = sector_masks(np.arctan2(ddy[dk], ddx[dk]))
        denom = {k: float(max(int(np.count_nonzero(v)), 1)) for k, v in dmask.items()}
    return SectorScores({k: min(counts[k] / denom[k], 1.0) for k in counts}, "density")


def reachable_scores(s: Scan) -> SectorScores:
    """``e_k``: the best view gain at the position a probe move along sector ``k``'s centre
    direction reaches (:func:`~hqcnbv.planners.hqc.moves.reachable_point`).

    Notes
    -----
    The default ``e_mode``. The probe move (``probe_step``, default the longest decode step)
    follows the loop's own motion rules on ``M``, backed off by ``margin`` when cut short. Each
    visible unknown cell is weighted by ``exp(-max(depth - res, 0) / unknown_decay)``
    (``depth``: its distance to the nearest known-free cell); the best gain over the table
    headings is divided by the cell count of a full camera wedge. If no probe position sees
    anything unknown, ``e_k`` is the decrease of the geodesic distance to the nearest frontier
    per probe step instead, through the cells where the loop lets the robot stand
    (:func:`~.maps.frontier_distance`, on the rules of :mod:`hqcnbv.planners.geometry`).
    """
    o, pose, ctx = s.options, s.pose, s.context
    weights = unknown_weights(s.m, ctx.resolution, o.unknown_decay)
    blocking, unknown = s.m == OCCUPIED, s.m == UNKNOWN
    anticipated: dict[str, tuple[float, float]] = {}
    best_heading: dict[str, float] = {}
    gains: dict[str, float] = {}
    for k, a in SECTOR_ANGLES.items():
        px, py = reachable_point(s.m, pose, (pose.x + s.probe * math.cos(a),
                                             pose.y + s.probe * math.sin(a)), ctx.motion,
                                 margin=o.margin)
        anticipated[k] = (px, py)
        gains[k], best_heading[k] = best_view(s.m, Pose(px, py, pose.theta), ctx.camera,
                                              ctx.resolution, s.headings, weights,
                                              blocking=blocking, unknown=unknown)
    return _view_gain_scores(s, gains, anticipated, best_heading)


def candidate_scores(s: Scan) -> SectorScores:
    """``e_k``: the best view gain among the decodable moves of cardinal direction ``k``, or,
    for a diagonal sector, among the moves whose bearing lies in it
    (:func:`~hqcnbv.planners.hqc.moves.candidate_moves`).

    Notes
    -----
    The map-ranked decoding's mode: the gain is that of :func:`reachable_scores`, and every
    move's position and gain is recorded (``Features.candidates``).
    """
    o, pose, ctx = s.options, s.pose, s.context
    # the counted cells are the 360-degree view from the pose when R is the range
    here = ((s.rows, s.cols) if o.weighting == "visible" and s.radius == ctx.camera.range
            else None)
    cand = candidate_moves(s.m, pose, ctx, layout=s.layout, tables=s.tables, margin=o.margin,
                           weights=unknown_weights(s.m, ctx.resolution, o.unknown_decay),
                           here=here)
    anticipated: dict[str, tuple[float, float]] = {}
    best_heading: dict[str, float] = {}
    gains: dict[str, float] = {}
    n_per = len(cand) // 4
    for d_i, k in enumerate(CARDINALS):
        block = cand[d_i * n_per:(d_i + 1) * n_per]
        j = max(range(n_per), key=lambda i: (block[i][2], -i))
        gains[k], best_heading[k] = block[j][2], block[j][3]
        anticipated[k] = (block[j][0], block[j][1])
    offsets = s.tables.offset_table(s.layout)
    move_angles = [SECTOR_ANGLES[k] + off for k in CARDINALS for off in offsets]
    n_steps = len(s.tables.step_table(s.layout))
    for k in DIAGONALS:
        centre = SECTOR_ANGLES[k]
        best_g, best_i = 0.0, -1
        for i, (_px, _py, g, _h) in enumerate(cand):
            ang = move_angles[i // n_steps]
            if g > best_g and \
                    abs((ang - centre + math.pi) % (2 * math.pi) - math.pi) < math.pi / 4:
                best_g, best_i = g, i
        gains[k] = best_g
        anticipated[k] = (cand[best_i][0], cand[best_i][1]) if best_i >= 0 else (pose.x, pose.y)
    return _view_gain_scores(s, gains, anticipated, best_heading, cand)


def _view_gain_scores(s: Scan, gains: dict[str, float],
                      anticipated: dict[str, tuple[float, float]],
                      best_heading: dict[str, float],
                      candidates: tuple[Candidate, ...] = ()) -> SectorScores:
    """Gains over the cells of a full camera wedge; the geodesic descent when all are 0."""
    cam, res = s.context.camera, s.context.resolution
    wedge = cam.fov / 2.0 * cam.range ** 2 / (res * res)
    e = {k: min(gains[k] / wedge, 1.0) for k in gains}
    if any(e.values()):
        return SectorScores(e, "view_gain", anticipated, best_heading, candidates)
    e.update(_geodesic_progress(s, anticipated))
    return SectorScores(e, "geodesic", anticipated, best_heading, candidates)


def _geodesic_progress(s: Scan, anticipated: dict[str, tuple[float, float]]
                       ) -> dict[str, float]:
    """Nothing visible from any position: the decrease of the geodesic distance to the nearest
    frontier per probe step, in ``[0, 1]``, per sector."""
    m, res = s.m, s.context.resolution
    geo = frontier_distance(m, s.context.motion)
    here = geo[cell_index(s.pose.x, s.pose.y, res, m.shape)]
    out = {}
    for k, (px, py) in anticipated.items():
        there = geo[cell_index(px, py, res, m.shape)]
        gain = (here - there) if math.isfinite(there) else 0.0
        if not math.isfinite(here):
            gain = 0.0 if not math.isfinite(there) else 1.0
        out[k] = float(min(max(gain / (s.probe / res), 0.0), 1.0))
    return out


E_MODES: dict[str, Callable[[Scan], SectorScores]] = {
    "reachable": reachable_scores,
    "density": density_scores,
    "candidates": candidate_scores,
}
"""The ``e_k`` function of each ``FeatureOptions.e_mode``."""
