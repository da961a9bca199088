"""Map features: every coefficient of the HQC-NBV Hamiltonian from the map ``M`` and the pose.

The paper (section 4.2.1) names the quantities its Hamiltonian is built from -- the unexplored
density ``e_E, e_N, e_W, e_S`` in each cardinal direction and ``e_NE, e_NW, e_SW, e_SE`` along
the diagonals, the observed obstacle proximity ``d_obs / d_max``, the coverage ``c``, the
normalised point density ``rho``, the angular dispersion ``D`` and the target angle with its
bits ``b_i`` -- but does not define them. This module defines each one precisely, computes them
from the robot's map and pose only (never the ground truth), and records every choice as an
option of :class:`FeatureOptions` (see ``docs/paper-mapping.md``).

Definitions (defaults)
----------------------
*Counted unknown cells* ``U``: the unknown cells of ``M`` whose centre lies within the feature
radius ``R`` of the robot (``R`` = the camera range unless set) and that are visible from the
robot's position with a 360-degree view, known-occupied cells blocking the rays and unknown
cells not blocking (the optimistic gain model of :mod:`hqcnbv.planners.gain`). Unknown cells
behind known walls therefore do not count. If ``U`` is empty the radius doubles (up to the
area diagonal) until it is not (``adaptive_radius``), so the features always point at the
nearest unexplored space there is.

*Sectors*: the four cardinal sectors are 90 degrees wide and centred on the axes (E covers
bearings ``[-45, 45)`` degrees, N ``[45, 135)``, W ``[135, 225)``, S ``[225, 315)``); the four
diagonal sectors are 90 degrees wide and centred on the diagonals (NE covers ``[0, 90)``, NW
``[90, 180)``, SW ``[180, 270)``, SE ``[270, 360)``). Every cell lies in exactly one cardinal and
one diagonal sector; bearings are measured from the robot's position to the cell centre.

``e_k`` (default ``e_mode="reachable"``): the best camera view gain, over the table headings,
at the position the robot would actually reach by moving ``probe_step`` (default: the longest
decode step) along sector ``k``'s centre direction under the loop's own motion rules on ``M``
(:func:`reachable_point`, backed off by ``margin`` when cut short), each visible unknown cell
weighted by ``exp(-max(depth - res, 0) / unknown_decay)`` (``depth``: its distance to the
nearest known-free cell), over the cell count of a full camera wedge. If no probe position
sees anything unknown, ``e_k`` is the decrease of the geodesic distance to the nearest
frontier per probe step instead (:func:`geodesic_to_frontier`). The cardinal and the diagonal
four are then divided by their maximum (``relative``).

``e_k`` (``e_mode="density"``, the paper's words): (number of counted unknown cells in sector
``k``) / (number of cells a full quarter-disc of radius ``R`` holds, ``pi R^2 / 4 / res^2``),
in ``[0, 1]`` (``normalise="sector_area"``; ``"in_area"`` divides by the sector's cells inside
the area instead, a true density).

``d_obs`` = distance [units] from the robot to the nearest known-occupied cell centre or to the
area border, whichever is nearer; ``d_max`` = the camera range unless set; the Hamiltonian uses
``min(d_obs / d_max, 1)``.

``c`` = known cells of ``M`` over all cells (:func:`hqcnbv.world.grid.known_fraction`), the
coverage estimate the robot can compute (``coverage="known_free"`` gives known-free cells over
all cells not known to be occupied instead).

``rho`` = counted unknown cells over all cells of the disc of radius ``R`` inside the area:
the normalised density of unexplored points around the robot, in ``[0, 1]``.

``D`` = ``1 - |mean of the unit vectors from the robot to the counted unknown cells|``, in
``[0, 1]``: 0 when all unexplored space lies in one bearing, 1 when it surrounds the robot
evenly (0 by convention when ``U`` is empty).

Target angle (default ``target="best_gain"``): the table heading of the largest view gain at
the probe position of the best cardinal sector (``e_mode="reachable"``) or at the pose
(``"density"``); ``"mean_bearing"`` is the circular mean bearing of the unit vectors to ``U``,
``"centroid"`` the bearing of the centroid of ``U``. Its bits ``b_i = 2 * bit_i - 1`` in
``{-1, +1}`` come from the orientation bits of the nearest table heading
(:func:`hqcnbv.quantum.encoding.heading_bits`); with this sign, the Z terms
``alpha_i Z_i`` with ``alpha_i`` proportional to ``b_i`` are minimised exactly by the
target heading's bits (bit 1 <-> ``Z = -1``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.planners.base import PlanningContext
from hqcnbv.sensor.camera import Camera, candidate_cells, visible_cells
from hqcnbv.world.grid import FREE, OCCUPIED, UNKNOWN, known_fraction
from hqcnbv.world.pose import Pose

__all__ = [
    "FeatureOptions",
    "Features",
    "compute_features",
    "sector_masks",
    "has_frontier",
    "reachable_point",
    "standable",
    "geodesic_to_frontier",
    "CARDINALS",
    "DIAGONALS",
]

CARDINALS: tuple[str, ...] = ("E", "N", "W", "S")
DIAGONALS: tuple[str, ...] = ("NE", "NW", "SW", "SE")

_E_MODES = ("reachable", "density", "candidates")
_WEIGHTINGS = ("visible", "all")
_NORMALISE = ("sector_area", "in_area")
_COVERAGE = ("known", "known_free")
_TARGETS = ("mean_bearing", "centroid", "best_gain")


@dataclass(frozen=True)
class FeatureOptions(OptionsMixin):
    """How the map features are computed (see the module docstring for the definitions).

    Parameters
    ----------
    e_mode : {"reachable", "density"}
        What ``e_k`` measures: ``"density"`` the unexplored fraction of sector ``k`` around
        the robot (the paper's words); ``"reachable"`` (default) the best camera view gain,
        over the table headings, at the position the robot would actually reach moving
        ``probe_step`` along sector ``k``'s centre direction (the loop's own motion rules and
        fallback, on ``M``), over the cells of a full camera wedge; with a geodesic
        descent towards the nearest frontier when no probe position sees anything unknown.
    probe_step : float, optional
        Probe move length [units]; ``None`` uses the longest decode step.
    margin : float
        Back-off [units] of a probe move that the motion rules cut short (see
        :func:`reachable_point`); the planner's map-aware decoding uses the same margin.
    unknown_decay : float, optional
        In ``"reachable"`` mode each unknown cell's gain is weighted by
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
        for name, value, allowed in (("e_mode", self.e_mode, _E_MODES),
                                     ("weighting", self.weighting, _WEIGHTINGS),
                                     ("normalise", self.normalise, _NORMALISE),
                                     ("coverage", self.coverage, _COVERAGE),
                                     ("target", self.target, _TARGETS)):
            if value not in allowed:
                raise ConfigError(f"must be one of {', '.join(allowed)}, got {value!r}",
                                  field=name)
        for name, v in (("radius", self.radius), ("d_max", self.d_max),
                        ("probe_step", self.probe_step), ("unknown_decay", self.unknown_decay)):
            if v is not None and not (isinstance(v, int | float) and not isinstance(v, bool)
                                      and math.isfinite(v) and v > 0):
                raise ConfigError(f"must be a positive number or null, got {v!r}", field=name)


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
        Whether any unknown cell of the map touches a known-free cell (8-neighbourhood).
    source : str
        What the ``e_k`` measure: ``"density"``, ``"view_gain"`` or ``"geodesic"``.
    anticipated : tuple of (x, y)
        Probe positions [units] per sector (E, N, W, S, NE, NW, SW, SE) in ``"reachable"``
        and ``"candidates"`` modes (the best candidate's position per sector); empty otherwise.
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
    candidates: tuple[tuple[float, float, float, float], ...] = ()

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


def sector_masks(bearing: NDArray[np.float64]) -> dict[str, NDArray[np.bool_]]:
    """Sector membership of bearings [rad]: 90-degree cardinal sectors centred on the axes and
    90-degree diagonal sectors centred on the diagonals, all half-open ``[lo, hi)``.

    Examples
    --------
    >>> m = sector_masks(np.array([0.0, math.pi / 4]))
    >>> [k for k in m if m[k][1]]
    ['N', 'NE']
    """
    a = np.mod(bearing, 2.0 * math.pi)
    q = np.floor(np.mod(a + math.pi / 4.0, 2.0 * math.pi) / (math.pi / 2.0)).astype(np.intp)
    q = np.minimum(q, 3)
    d = np.minimum(np.floor(a / (math.pi / 2.0)).astype(np.intp), 3)
    out = {k: q == i for i, k in enumerate(CARDINALS)}
    out.update({k: d == i for i, k in enumerate(DIAGONALS)})
    return out


def has_frontier(m: NDArray[np.int8]) -> bool:
    """Whether any unknown cell is 8-adjacent to a known-free cell.

    Without such a frontier no ray from known-free space can reach an unknown cell, so no view
    the robot can take observes anything new.
    """
    free = m == FREE
    grown = free.copy()
    grown[1:, :] |= free[:-1, :]
    grown[:-1, :] |= free[1:, :]
    g2 = grown.copy()
    g2[:, 1:] |= grown[:, :-1]
    g2[:, :-1] |= grown[:, 1:]
    return bool(np.any(g2 & (m == UNKNOWN)))


def _counted_unknown(m: NDArray[np.int8], blocking: NDArray[np.bool_], unknown: NDArray[np.bool_],
                     pose: Pose, radius: float, resolution: float, weighting: str
                     ) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp],
                                NDArray[np.intp]]:
    """Counted unknown cells and all in-area disc cells (rows, cols each)."""
    cam = Camera(fov=2.0 * math.pi, range=radius)
    disc_r, disc_c = candidate_cells(m.shape, pose, cam, resolution)
    if weighting == "visible":
        return (*visible_cells(blocking, pose, cam, resolution, among=unknown), disc_r, disc_c)
    unk = unknown[disc_r, disc_c]
    return disc_r[unk], disc_c[unk], disc_r, disc_c


def _nearest_obstacle(blocking: NDArray[np.bool_], pose: Pose, width: float, height: float,
                      resolution: float) -> float:
    border = min(pose.x, width - pose.x, pose.y, height - pose.y)
    rr, cc = np.nonzero(blocking)
    if rr.size == 0:
        return float(max(border, 0.0))
    d = np.hypot((cc + 0.5) * resolution - pose.x, (rr + 0.5) * resolution - pose.y)
    return float(max(min(border, float(d.min())), 0.0))


def reachable_point(m: NDArray[np.int8], pose: Pose, goal: tuple[float, float],
                    motion: Any, *, margin: float = 0.0) -> tuple[float, float]:
    """Where a straight move from ``pose`` towards ``goal`` ends under the loop's motion rules
    (:meth:`MotionModel.execute`: the furthest valid point, or staying if that is less than
    the stay threshold), backed off by ``margin`` [units] along the move when it was cut
    short, so that the robot does not stop flush against unexplored space."""
    ex = motion.execute(m, pose, Pose(goal[0], goal[1], pose.theta))
    end = (ex.pose.x, ex.pose.y)
    if not ex.fallback or margin <= 0.0:
        return end
    moved = math.hypot(end[0] - pose.x, end[1] - pose.y)
    keep = max(moved - margin, 0.0)
    if keep < motion.stay_threshold:
        return (pose.x, pose.y)
    f = keep / moved
    return (pose.x + f * (end[0] - pose.x), pose.y + f * (end[1] - pose.y))


def standable(m: NDArray[np.int8], radius: float, resolution: float) -> NDArray[np.bool_]:
    """Cells where the robot can stand: every cell whose centre is within ``radius`` [units] of
    the cell's centre is known free (the motion model's clearance rule at one point)."""
    free = m == FREE
    k = int(math.floor(radius / resolution + 1e-9))
    out = free.copy()
    n_rows, n_cols = m.shape
    for dr in range(-k, k + 1):
        for dc in range(-k, k + 1):
            if (dr * dr + dc * dc) * resolution * resolution > radius * radius + 1e-9:
                continue
            if dr == 0 and dc == 0:
                continue
            shifted = np.zeros_like(free)  # outside the grid counts as not free
            r0, r1 = max(0, -dr), min(n_rows, n_rows - dr)
            c0, c1 = max(0, -dc), min(n_cols, n_cols - dc)
            shifted[r0:r1, c0:c1] = free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
            out &= shifted
    return out


def _dilate8(mask: NDArray[np.bool_]) -> NDArray[np.bool_]:
    grown = mask.copy()
    grown[1:, :] |= mask[:-1, :]
    grown[:-1, :] |= mask[1:, :]
    out = grown.copy()
    out[:, 1:] |= grown[:, :-1]
    out[:, :-1] |= grown[:, 1:]
    return out


def geodesic_to_frontier(m: NDArray[np.int8], stand: NDArray[np.bool_], *,
                         reach: int = 2) -> NDArray[np.float64]:
    """Geodesic distance [cells] over standable cells (8-connected, unit steps) to the nearest
    standable cell within ``reach`` cells (8-neighbourhood) of an unknown cell; ``inf`` where
    unreachable. ``reach`` must exceed the clearance in cells, since a cell whose neighbour is
    unknown is never standable."""
    near = m == UNKNOWN
    for _ in range(max(int(reach), 1)):
        near = _dilate8(near)
    dist = np.full(m.shape, np.inf)
    front = stand & near
    dist[front] = 0.0
    level = 0
    while front.any():
        level += 1
        front = _dilate8(front) & stand & np.isinf(dist)
        dist[front] = float(level)
    return dist


_SECTOR_ANGLES: dict[str, float] = {
    "E": 0.0, "N": math.pi / 2, "W": math.pi, "S": -math.pi / 2,
    "NE": math.pi / 4, "NW": 3 * math.pi / 4, "SW": -3 * math.pi / 4, "SE": -math.pi / 4,
}


def _fov_gains(dx: NDArray[np.floating[Any]], dy: NDArray[np.floating[Any]],
               headings: tuple[float, ...], camera: Camera,
               weight: NDArray[np.float64]) -> NDArray[np.float64]:
    """Summed ``weight`` of the given unknown cells (offsets [units]) inside the camera wedge
    of each heading (the cells are already known to be visible and within range).

    A cell is inside the wedge of heading ``h`` when its bearing is within ``fov / 2 + 1e-12``
    [rad] of ``h`` (modulo ``2 pi``); a cell at zero distance is inside every wedge. The
    bearings are sorted once and each wedge summed from a cumulative sum of the weights by
    binary search, on the unwrapped interval and its two ``2 pi`` shifts (O((N + H) log N)
    instead of an H x N membership matrix).
    """
    n_h = len(headings)
    if dx.size == 0:
        return np.zeros(n_h, dtype=np.float64)
    weight = np.asarray(weight, dtype=np.float64)
    half = camera.fov / 2.0 + 1e-12
    if half >= math.pi:  # the wedge is the whole circle
        return np.full(n_h, float(weight.sum()), dtype=np.float64)
    at_pose = np.hypot(dx, dy) < 1e-12
    everywhere = 0.0
    if at_pose.any():
        everywhere = float(weight[at_pose].sum())
        dx, dy, weight = dx[~at_pose], dy[~at_pose], weight[~at_pose]
    bearing = np.arctan2(dy, dx)
    order = np.argsort(bearing, kind="stable")
    b = bearing[order]
    cum = np.concatenate(([0.0], np.cumsum(weight[order])))
    h = np.asarray(headings, dtype=np.float64)
    two_pi = 2.0 * math.pi
    h = np.where(np.abs(h) > math.pi, (h + math.pi) % two_pi - math.pi, h)
    lo = np.concatenate((h - half, h - half - two_pi, h - half + two_pi))
    hi = np.concatenate((h + half, h + half - two_pi, h + half + two_pi))
    total = cum[np.searchsorted(b, hi, side="right")] - cum[np.searchsorted(b, lo, side="left")]
    return np.asarray(total.reshape(3, n_h).sum(axis=0) + everywhere, dtype=np.float64)


def compute_features(
    m: NDArray[np.int8],
    pose: Pose,
    context: PlanningContext,
    *,
    options: FeatureOptions | None = None,
    layout: Any = None,
    tables: Any = None,
) -> Features:
    """Compute the Hamiltonian features from the robot's map and pose.

    Parameters
    ----------
    m : ndarray of int8, shape (n_rows, n_cols)
        The robot's map ``M``.
    pose : Pose
        The robot's pose ``(x [units], y [units], theta [rad])``.
    context : PlanningContext
        Area size, resolution, camera and motion rules.
    options : FeatureOptions, optional
        How each feature is defined.
    layout : QubitLayout, optional
        Qubit layout for the target bits (default ``QubitLayout()``).
    tables : DecodeTables, optional
        Decode tables: their headings are the candidate target headings and their longest
        step the probe move of ``e_mode="reachable"`` (default ``DecodeTables()``).

    Returns
    -------
    Features
    """
    from hqcnbv.quantum.encoding import DecodeTables, QubitLayout, heading_bits

    o = options or FeatureOptions()
    layout = layout if layout is not None else QubitLayout()
    tables = tables if tables is not None else DecodeTables()
    headings = tables.heading_table(layout)
    res = context.resolution
    camera = context.camera
    blocking = m == OCCUPIED
    unknown = m == UNKNOWN
    diag = math.hypot(context.width, context.height)
    radius = float(o.radius if o.radius is not None else camera.range)
    while True:
        rows, cols, disc_r, disc_c = _counted_unknown(m, blocking, unknown, pose, radius, res,
                                                      o.weighting)
        if rows.size or not o.adaptive_radius or radius >= diag:
            break
        radius = min(2.0 * radius, diag)

    dx = (cols + 0.5) * res - pose.x
    dy = (rows + 0.5) * res - pose.y
    dist = np.hypot(dx, dy)
    keep = dist > 1e-12
    dx, dy, dist = dx[keep], dy[keep], dist[keep]

    anticipated: dict[str, tuple[float, float]] = {}
    best_heading: dict[str, float] = {}
    candidates: tuple[tuple[float, float, float, float], ...] = ()
    source = "density"
    if o.e_mode == "density":
        masks = sector_masks(np.arctan2(dy, dx))
        counts = {k: float(np.count_nonzero(v)) for k, v in masks.items()}
        if o.normalise == "sector_area":
            full = math.pi * radius * radius / 4.0 / (res * res)
            denom = dict.fromkeys(counts, full)
        else:
            ddx = (disc_c + 0.5) * res - pose.x
            ddy = (disc_r + 0.5) * res - pose.y
            dk = np.hypot(ddx, ddy) > 1e-12
            dmask = sector_masks(np.arctan2(ddy[dk], ddx[dk]))
            denom = {k: float(max(int(np.count_nonzero(v)), 1)) for k, v in dmask.items()}
        e = {k: min(counts[k] / denom[k], 1.0) for k in counts}
    else:
        source = "view_gain"
        probe = float(o.probe_step if o.probe_step is not None
                      else max(tables.step_table(layout)))
        motion = context.motion
        cam360 = Camera(fov=2.0 * math.pi, range=camera.range)
        wedge = camera.fov / 2.0 * camera.range ** 2 / (res * res)
        if o.unknown_decay is not None:
            from scipy.ndimage import distance_transform_edt

            depth = np.asarray(distance_transform_edt(m != FREE), dtype=np.float64) * res
            cell_w = np.exp(-np.maximum(depth - res, 0.0) / o.unknown_decay)
        else:
            cell_w = np.ones(m.shape)
        gains: dict[str, float] = {}
        if o.e_mode == "candidates":
            # the counted cells are the 360-degree view from the pose when R is the range
            here = (rows, cols) if o.weighting == "visible" and radius == camera.range else None
            cand = _candidate_moves(m, blocking, unknown, pose, context, layout, tables,
                                    o.margin, cell_w, headings, here)
            candidates = cand
            n_per = len(cand) // 4
            move_angles = []
            for d_i, k in enumerate(CARDINALS):
                block = cand[d_i * n_per:(d_i + 1) * n_per]
                j = max(range(n_per), key=lambda i: (block[i][2], -i))
                gains[k] = block[j][2]
                best_heading[k] = block[j][3]
                anticipated[k] = (block[j][0], block[j][1])
            offsets = tables.offset_table(layout)
            for d_i in range(4):
                for a_i in range(len(offsets)):
                    move_angles.append(_SECTOR_ANGLES[CARDINALS[d_i]] + offsets[a_i])
            n_steps = len(tables.step_table(layout))
            for k in DIAGONALS:  # best candidate whose move bearing lies in the sector
                centre = _SECTOR_ANGLES[k]
                best_g, best_i = 0.0, -1
                for i, (_px, _py, g, _h) in enumerate(cand):
                    ang = move_angles[i // n_steps]
                    if g > best_g and \
                            abs((ang - centre + math.pi) % (2 * math.pi) - math.pi) < math.pi / 4:
                        best_g, best_i = g, i
                gains[k] = best_g
                anticipated[k] = (cand[best_i][0], cand[best_i][1]) if best_i >= 0 \
                    else (pose.x, pose.y)
        for k, a in (() if o.e_mode == "candidates" else _SECTOR_ANGLES.items()):
            px, py = reachable_point(m, pose, (pose.x + probe * math.cos(a),
                                               pose.y + probe * math.sin(a)), motion,
                                     margin=o.margin)
            p = Pose(px, py, pose.theta)
            anticipated[k] = (px, py)
            vr, vc = visible_cells(blocking, p, cam360, res, among=unknown)
            gk = _fov_gains((vc + 0.5) * res - p.x, (vr + 0.5) * res - p.y, headings, camera,
                            cell_w[vr, vc])
            best = int(np.argmax(gk))
            gains[k] = float(gk[best])
            best_heading[k] = float(headings[best])
        e = {k: min(gains[k] / wedge, 1.0) for k in gains}
        if not any(e.values()):
            # nothing visible from any probe position: descend the geodesic distance to the
            # nearest frontier instead (progress [cells] per probe step)
            source = "geodesic"
            geo = geodesic_to_frontier(m, standable(m, motion.radius, res),
                                       reach=int(math.floor(motion.radius / res + 1e-9)) + 1)
            here = geo[_cell(pose.x, pose.y, res, m.shape)]
            for k, (px, py) in anticipated.items():
                there = geo[_cell(px, py, res, m.shape)]
                gain = (here - there) if math.isfinite(there) else 0.0
                if not math.isfinite(here):
                    gain = 0.0 if not math.isfinite(there) else 1.0
                e[k] = float(min(max(gain / (probe / res), 0.0), 1.0))
    if o.relative:
        for group in (CARDINALS, DIAGONALS):
            top = max(e[k] for k in group)
            if top > 0:
                for k in group:
                    e[k] = e[k] / top

    n_unknown = int(dist.size)
    n_disc = max(int(disc_r.size), 1)
    rho = min(n_unknown / n_disc, 1.0)
    if n_unknown:
        ux, uy = dx / dist, dy / dist
        mx, my = float(ux.mean()), float(uy.mean())
        r_len = math.hypot(mx, my)
        dispersion = float(min(max(1.0 - r_len, 0.0), 1.0))
        mean_bearing = math.atan2(my, mx) if r_len > 1e-12 else pose.theta
    else:
        dispersion = 0.0
        mean_bearing = pose.theta
    if o.target == "mean_bearing" or not n_unknown:
        target = mean_bearing
    elif o.target == "centroid":
        target = math.atan2(float(dy.mean()), float(dx.mean()))
    elif source == "view_gain":
        top_dir = max(CARDINALS, key=lambda k: (e[k], -CARDINALS.index(k)))
        target = best_heading[top_dir]
    elif source == "geodesic":
        target = mean_bearing
    else:
        target = _best_gain_heading(blocking, unknown, pose, context, headings)
    target = (target + math.pi) % (2.0 * math.pi) - math.pi

    bits = heading_bits(target, layout=layout, tables=tables)
    b = tuple(1 if int(v) else -1 for v in bits)
    d_max = float(o.d_max if o.d_max is not None else camera.range)
    d_obs = _nearest_obstacle(blocking, pose, context.width, context.height, res)
    if o.coverage == "known":
        c = known_fraction(m)
    else:
        not_occ = int(np.count_nonzero(~blocking))
        c = float(np.count_nonzero(m == FREE)) / float(not_occ) if not_occ else 1.0
    return Features(
        e_E=e["E"], e_N=e["N"], e_W=e["W"], e_S=e["S"],
        e_NE=e["NE"], e_NW=e["NW"], e_SW=e["SW"], e_SE=e["SE"],
        d_obs=d_obs, d_max=d_max, c=float(c), rho=float(rho), D=dispersion,
        target_angle=float(target), b=b, radius=radius, n_unknown=n_unknown,
        frontier=has_frontier(m), source=source,
        anticipated=tuple(anticipated.get(k, (pose.x, pose.y)) for k in (*CARDINALS, *DIAGONALS)),
        candidates=candidates,
    )


def _candidate_moves(m: NDArray[np.int8], blocking: NDArray[np.bool_],
                     unknown: NDArray[np.bool_], pose: Pose, context: PlanningContext,
                     layout: Any, tables: Any, margin: float, cell_w: NDArray[np.float64],
                     headings: tuple[float, ...],
                     here: tuple[NDArray[np.intp], NDArray[np.intp]] | None = None,
                     ) -> tuple[tuple[float, float, float, float], ...]:
    """Every decodable move ``(direction, adjustment, distance)`` in that order: the position
    the robot would reach under the loop's motion rules (:func:`reachable_point`, backed off by
    ``margin`` when cut short), the best weighted view gain over the table headings there,
    and that heading. Positions reached by several moves are evaluated once; ``here``, when
    given, are the visible unknown cells of the 360-degree view from the pose itself.

    The reach of each bearing is exact (:meth:`MotionModel.ray_reach`: a prefix of a valid
    move is valid, so the longest valid move towards the longest step answers every step on
    that bearing). :func:`reachable_point` uses the fallback's bisection instead, which stops
    up to ``resolution / 8`` short of the boundary; a cut-short candidate therefore lies up to
    that much further along its bearing than :func:`reachable_point` would put it, and a step
    that ends within that distance of the boundary counts as valid here.
    """
    from hqcnbv.quantum.encoding import DIRECTION_ANGLES

    res = context.resolution
    motion = context.motion
    cam360 = Camera(fov=2.0 * math.pi, range=context.camera.range)
    steps = [float(v) for v in tables.step_table(layout)]
    longest = max(steps)
    angles = [base + off for base in DIRECTION_ANGLES for off in tables.offset_table(layout)]
    reaches = motion.ray_reach(m, (pose.x, pose.y), angles, longest).tolist()
    stay, x0, y0 = motion.stay_threshold, pose.x, pose.y
    cache: dict[tuple[float, float], tuple[float, float]] = {}
    out: list[tuple[float, float, float, float]] = []
    for ang, reach in zip(angles, reaches, strict=True):
        ux, uy = math.cos(ang), math.sin(ang)
        # cut short: back off by the margin, or stay when too little is left
        short = reach - margin if margin > 0.0 else reach
        if reach < stay or short < stay:
            short = 0.0
        for step in steps:
            dist = step if step <= reach + 1e-12 else short
            px, py = x0 + dist * ux, y0 + dist * uy
            key = (round(px, 9), round(py, 9))
            hit = cache.get(key)
            if hit is None:
                if here is not None and px == x0 and py == y0:
                    vr, vc = here
                else:
                    vr, vc = visible_cells(blocking, Pose(px, py, pose.theta), cam360, res,
                                           among=unknown)
                g = _fov_gains((vc + 0.5) * res - px, (vr + 0.5) * res - py, headings,
                               context.camera, cell_w[vr, vc])
                best = int(np.argmax(g))
                hit = cache[key] = (float(g[best]), float(headings[best]))
            out.append((float(px), float(py), hit[0], hit[1]))
    return tuple(out)


def _cell(x: float, y: float, res: float, shape: tuple[int, ...]) -> tuple[int, int]:
    r = min(max(int(math.floor(y / res)), 0), shape[0] - 1)
    c = min(max(int(math.floor(x / res)), 0), shape[1] - 1)
    return r, c


def _best_gain_heading(blocking: NDArray[np.bool_], unknown: NDArray[np.bool_], pose: Pose,
                       context: PlanningContext, headings: tuple[float, ...]) -> float:
    """The table heading whose camera view from ``pose`` sees the most unknown cells."""
    best, best_gain = pose.theta, -1
    for h in headings:
        rows, _cols = visible_cells(blocking, Pose(pose.x, pose.y, float(h)), context.camera,
                                    context.resolution, among=unknown)
        g = int(rows.size)
        if g > best_gain:
            best, best_gain = float(h), g
    return best
