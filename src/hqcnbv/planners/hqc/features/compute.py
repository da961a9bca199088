"""``compute_features``: every Hamiltonian coefficient from the map and the pose, step by step
(the definitions are in its Notes)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.geometry import has_frontier
from hqcnbv.planners.hqc.decode_tables import DecodeTables, heading_bits
from hqcnbv.planners.hqc.features.modes import E_MODES, Scan, SectorScores
from hqcnbv.planners.hqc.features.records import FeatureOptions, Features
from hqcnbv.planners.hqc.features.sectors import CARDINALS, DIAGONALS
from hqcnbv.planners.hqc.views import best_gain_heading
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.sensor.camera import Camera, candidate_cells, visible_cells
from hqcnbv.world.grid import FREE, OCCUPIED, UNKNOWN, known_fraction
from hqcnbv.world.pose import Pose

__all__ = ["compute_features", "counted_unknown", "relative", "nearest_obstacle"]


def compute_features(
    m: NDArray[np.int8],
    pose: Pose,
    context: PlanningContext,
    *,
    options: FeatureOptions | None = None,
    layout: QubitLayout | None = None,
    tables: DecodeTables | None = None,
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

    Notes
    -----
    The steps: count the unknown cells around the robot (:func:`counted_unknown`), score the
    eight sectors (:func:`~.sectors.sector_masks`) with the ``e_mode``'s function
    (:data:`~.modes.E_MODES`, whose Notes define ``e_k``), scale them (:func:`relative`), then:

    - *counted unknown cells* ``U``: the unknown cells whose centre lies within the feature
      radius ``R`` of the robot and that a 360-degree view from its position sees,
      known-occupied cells blocking and unknown cells not (the optimistic gain model of
      :mod:`hqcnbv.planners.gain`), so unknown cells behind known walls do not count. If ``U``
      is empty ``R`` doubles (up to the area diagonal) until it is not, so the features always
      point at the nearest unexplored space there is;
    - ``rho`` = ``|U|`` over all cells of the disc of radius ``R`` inside the area;
    - ``D = 1 - |mean of the unit vectors from the robot to U|``: 0 when all unexplored space
      lies in one bearing, 1 when it surrounds the robot evenly (0 when ``U`` is empty);
    - target angle: by default the table heading of the largest view gain at the probe
      position of the best cardinal sector (``"reachable"``) or at the pose (``"density"``).
      Its bits ``b_i = 2 * bit_i - 1`` in ``{-1, +1}`` are the orientation bits of the nearest
      table heading (:func:`~hqcnbv.planners.hqc.decode_tables.heading_bits`); with this sign
      the Z terms ``alpha_i Z_i``, ``alpha_i`` proportional to ``b_i``, are minimised exactly by
      the target heading's bits (bit 1 <-> ``Z = -1``);
    - ``d_obs`` (:func:`nearest_obstacle`); the Hamiltonian uses ``min(d_obs / d_max, 1)``;
    - ``c``: known cells over all cells (:func:`hqcnbv.world.grid.known_fraction`), the
      coverage estimate the robot can compute;
    - ``frontier`` (the planner is done without one): the rule every planner uses
      (:func:`hqcnbv.planners.geometry.has_frontier`).
    """
    o = options or FeatureOptions()
    s = _scan(m, pose, context, o, layout if layout is not None else QubitLayout(),
              tables if tables is not None else DecodeTables())
    scores = E_MODES[o.e_mode](s)
    e = relative(scores.e) if o.relative else scores.e
    n_unknown = int(s.dist.size)
    rho = min(n_unknown / max(int(s.disc_r.size), 1), 1.0)
    dispersion, mean_bearing = _dispersion(s)
    target = _target_angle(s, scores, e, mean_bearing)
    target = (target + math.pi) % (2.0 * math.pi) - math.pi
    bits = heading_bits(target, layout=s.layout, tables=s.tables)
    camera = context.camera
    return Features(
        e_E=e["E"], e_N=e["N"], e_W=e["W"], e_S=e["S"],
        e_NE=e["NE"], e_NW=e["NW"], e_SW=e["SW"], e_SE=e["SE"],
        d_obs=nearest_obstacle(m == OCCUPIED, pose, context.width, context.height,
                               context.resolution),
        d_max=float(o.d_max if o.d_max is not None else camera.range),
        c=_coverage(m, o.coverage), rho=float(rho), D=dispersion,
        target_angle=float(target), b=tuple(1 if int(v) else -1 for v in bits),
        radius=s.radius, n_unknown=n_unknown, frontier=has_frontier(m), source=scores.source,
        anticipated=tuple(scores.anticipated.get(k, (pose.x, pose.y))
                          for k in (*CARDINALS, *DIAGONALS)),
        candidates=scores.candidates,
    )


def _scan(m: NDArray[np.int8], pose: Pose, context: PlanningContext, o: FeatureOptions,
          layout: QubitLayout, tables: DecodeTables) -> Scan:
    """The counted unknown cells, the radius doubled (up to the area diagonal) while none
    count and ``adaptive_radius`` is on."""
    diag = math.hypot(context.width, context.height)
    radius = float(o.radius if o.radius is not None else context.camera.range)
    while True:
        rows, cols, disc_r, disc_c = counted_unknown(m, pose, radius, context.resolution,
                                                     weighting=o.weighting)
        if rows.size or not o.adaptive_radius or radius >= diag:
            break
        radius = min(2.0 * radius, diag)
    dx = (cols + 0.5) * context.resolution - pose.x
    dy = (rows + 0.5) * context.resolution - pose.y
    dist = np.hypot(dx, dy)
    keep = dist > 1e-12
    return Scan(m, pose, context, o, layout, tables, radius, rows, cols, disc_r, disc_c,
                dx[keep], dy[keep], dist[keep])


def counted_unknown(m: NDArray[np.int8], pose: Pose, radius: float, resolution: float, *,
                    weighting: str = "visible",
                    ) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp],
                               NDArray[np.intp]]:
    """The counted unknown cells within ``radius`` [units] of the pose and every in-area cell
    of that disc, as ``(rows, cols, disc_rows, disc_cols)``.

    ``weighting="visible"`` counts the unknown cells a 360-degree camera at the pose sees
    (known-occupied cells blocking); ``"all"`` every unknown cell of the disc.
    """
    cam = Camera(fov=2.0 * math.pi, range=radius)
    disc_r, disc_c = candidate_cells(m.shape, pose, cam, resolution)
    unknown = m == UNKNOWN
    if weighting == "visible":
        return (*visible_cells(m == OCCUPIED, pose, cam, resolution, among=unknown),
                disc_r, disc_c)
    unk = unknown[disc_r, disc_c]
    return disc_r[unk], disc_c[unk], disc_r, disc_c


def relative(e: dict[str, float]) -> dict[str, float]:
    """The cardinal and, separately, the diagonal ``e_k`` divided by their maximum (unchanged
    where the maximum is 0)."""
    out = dict(e)
    for group in (CARDINALS, DIAGONALS):
        top = max(out[k] for k in group)
        if top > 0:
            for k in group:
                out[k] = out[k] / top
    return out


def _dispersion(s: Scan) -> tuple[float, float]:
    """``D = 1 - |mean unit vector to the counted cells|`` and the mean bearing [rad] (0 and
    the pose's heading when nothing counts)."""
    if not s.dist.size:
        return 0.0, s.pose.theta
    mx, my = float((s.dx / s.dist).mean()), float((s.dy / s.dist).mean())
    r_len = math.hypot(mx, my)
    return (float(min(max(1.0 - r_len, 0.0), 1.0)),
            math.atan2(my, mx) if r_len > 1e-12 else s.pose.theta)


def _target_angle(s: Scan, scores: SectorScores, e: dict[str, float],
                  mean_bearing: float) -> float:
    """The target heading [rad] by ``options.target`` (see :class:`FeatureOptions`)."""
    if s.options.target == "mean_bearing" or not s.dist.size:
        return mean_bearing
    if s.options.target == "centroid":
        return math.atan2(float(s.dy.mean()), float(s.dx.mean()))
    if scores.source == "view_gain":
        top = max(CARDINALS, key=lambda k: (e[k], -CARDINALS.index(k)))
        return scores.best_heading[top]
    if scores.source == "geodesic":
        return mean_bearing
    return best_gain_heading(s.m, s.pose, s.context.camera, s.context.resolution, s.headings)


def nearest_obstacle(blocking: NDArray[np.bool_], pose: Pose, width: float, height: float,
                     resolution: float) -> float:
    """Distance [units] from the pose to the nearest known-occupied cell centre or the area
    border, whichever is nearer."""
    border = min(pose.x, width - pose.x, pose.y, height - pose.y)
    rr, cc = np.nonzero(blocking)
    if rr.size == 0:
        return float(max(border, 0.0))
    d = np.hypot((cc + 0.5) * resolution - pose.x, (rr + 0.5) * resolution - pose.y)
    return float(max(min(border, float(d.min())), 0.0))


def _coverage(m: NDArray[np.int8], how: str) -> float:
    """The coverage estimate ``c``: known over all cells (``"known"``) or known free over all
    cells not known to be occupied (``"known_free"``)."""
    if how == "known":
        return float(known_fraction(m))
    not_occ = int(np.count_nonzero(m != OCCUPIED))
    return float(np.count_nonzero(m == FREE)) / float(not_occ) if not_occ else 1.0
