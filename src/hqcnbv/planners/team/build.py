"""The team cost of one round from what the planners see: the shared
map, the ``K`` poses and the objective formulation's candidate machinery
(:func:`build_team_cost`), with the makespan-aware travel terms (:func:`travel_spread`)."""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.gain import visible_unknown
from hqcnbv.planners.hqc.objective.candidates import CandidateSet, candidate_set
from hqcnbv.planners.hqc.objective.cost import CostTable, CostWeights, build_cost
from hqcnbv.planners.hqc.objective.options import ObjectiveOptions
from hqcnbv.planners.hqc.objective.visibility import VisibilityCache
from hqcnbv.planners.team.cost import TeamCost
from hqcnbv.planners.team.terms import team_cost_of_views
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["TeamProblem", "build_team_cost", "common_scale", "robot_candidates", "TRAVEL",
           "travel_spread", "code_cells"]

TRAVEL: tuple[str, ...] = ("sum", "pairmax")
"""How the team cost counts the robots' travel (:func:`travel_spread`): ``"sum"`` (every
robot's own eq.-1 travel term, the default) or ``"pairmax"`` (makespan-aware)."""


@dataclass(frozen=True, eq=False)
class TeamProblem:
    """One round's team cost with the per-robot pieces it was built from.

    Attributes
    ----------
    cost : TeamCost
    candidates : tuple of CandidateSet
        Robot ``i``'s positions (position code ``p`` is ``candidates[i].positions[p]``).
    tables : tuple of CostTable
        Robot ``i``'s eq.-1 cost (``u_i = tables[i].j``).
    separation : float
        Two clearances [units].
    """

    cost: TeamCost
    candidates: tuple[CandidateSet, ...]
    tables: tuple[CostTable, ...]
    separation: float


def robot_candidates(m: NDArray[np.int8], pose: Pose, context: PlanningContext,
                     options: ObjectiveOptions | None = None, *, position_bits: int = 4,
                     heading_bits: int = 2,
                     tabu: Collection[tuple[int, int, int]] = (),
                     cache: VisibilityCache | None = None) -> CandidateSet:
    """One robot's candidates on the shared map (possibly none), as :func:`build_team_cost`
    takes them; ``cache`` (the same results, :class:`VisibilityCache`) lets the robots of a
    team and the rounds of an episode share their positions' traces."""
    o = options or ObjectiveOptions()
    return candidate_set(m, (pose.x, pose.y), context, o.rules, n_keep=1 << position_bits,
                         n_headings=1 << heading_bits, tabu=tabu, cache=cache)


def build_team_cost(m: NDArray[np.int8], poses: Sequence[Pose], context: PlanningContext,
                    options: ObjectiveOptions | None = None, *, position_bits: int = 4,
                    heading_bits: int = 2, tabu: Collection[tuple[int, int, int]] = (),
                    blockers: Sequence[Pose] = (),
                    candidates: Sequence[CandidateSet] | None = None,
                    travel: str = "sum",
                    cache: VisibilityCache | None = None) -> TeamProblem | None:
    """The round's :class:`TeamProblem`; ``None`` when some robot has no
    candidate with a positive gain.

    Parameters
    ----------
    m : ndarray of int8
        The shared map.
    poses : sequence of Pose
        The robots' current poses [units, rad].
    context : PlanningContext
    options : ObjectiveOptions, optional
        Candidate rules and cost weights (default: the objective formulation's).
    position_bits, heading_bits : int
        Each robot's code: ``b = position_bits + heading_bits`` qubits.
    tabu : collection of (row, col, heading)
        Viewpoints no robot proposes (their gains are 0, as the objective formulation's tabu).
    blockers : sequence of Pose
        Positions of robots outside the problem (they stay): they block goals as the
        planned robots' current poses do.
    candidates : sequence of CandidateSet, optional
        The robots' candidates if already built (:func:`robot_candidates`, same options).
    travel : {"sum", "pairmax"}
        ``"pairmax"`` adds :func:`travel_spread` to the pair terms.
    cache : VisibilityCache, optional
        Positions' 360-degree traces shared with the candidates (:func:`code_cells`; the
        same cells with or without it).

    Notes
    -----
    Robot ``i``'s codes are exactly the objective formulation's (``position_bits +
    heading_bits`` qubits, :mod:`hqcnbv.planners.hqc.objective.cost`): its candidates
    (:func:`~hqcnbv.planners.hqc.objective.candidates.candidate_set` from its own pose on the
    shared map) and its eq.-1 cost ``u_i = J_i`` with the same padding of uninformative and
    unused codes. A view's cells are the unknown cells its camera sees at the code's heading
    (:func:`~hqcnbv.planners.gain.visible_unknown`, the cells its gain counts, before the
    objective's tabu and shadow discounts); the pair terms use them over the same
    ``gain_scale`` as ``E`` (:func:`~hqcnbv.planners.team.terms.team_cost_of_views`), with
    ``separation`` = two clearance radii of the motion model. With ``gain_norm="max"`` every
    robot's ``E`` is put over the team's largest gain (one unit for all robots and the
    overlaps; :func:`common_scale`). Centralised planning with perfect communication is
    assumed (one map).
    """
    o = options or ObjectiveOptions()
    cam, res = context.camera, context.resolution
    weights = CostWeights(o.lambda_m, o.lambda_s, o.gain_norm,
                          cam.range if o.path_scale is None else o.path_scale,
                          o.safe_distance, o.penalty)
    cands, tables = [], []
    for r, pose in enumerate(poses):
        cs = (candidates[r] if candidates is not None else robot_candidates(
            m, pose, context, o, position_bits=position_bits, heading_bits=heading_bits,
            tabu=tabu, cache=cache))
        if not cs.positions:
            return None
        cands.append(cs)
        tables.append(build_cost(cs.positions, weights, position_bits=position_bits,
                                 heading_bits=heading_bits, camera=cam, resolution=res))
    blocking, unknown = m == OCCUPIED, m == UNKNOWN
    if cache is not None:
        cache.update(m, res)
    k, n = len(poses), 1 << (position_bits + heading_bits)
    goals = np.zeros((k, n, 2))
    cells: list[list[NDArray[np.int64]]] = []
    for i, (cs, t) in enumerate(zip(cands, tables, strict=True)):
        for c in range(n):
            if t.used[c] and t.gain[c] > 0:
                p = cs.positions[int(t.position[c])]
                goals[i, c] = (p.x, p.y)
        cells.append(code_cells(m, cs, t, cam, res, blocking=blocking, unknown=unknown,
                                cache=cache))
    used = np.stack([t.used for t in tables])
    gains = np.stack([t.gain for t in tables])
    separation = 2.0 * context.motion.radius
    scale = max(t.gain_scale for t in tables)
    u = np.stack([common_scale(t, scale, o.penalty) for t in tables])
    here = np.array([(p.x, p.y) for p in poses], dtype=np.float64)
    others = np.array([(p.x, p.y) for p in blockers], dtype=np.float64).reshape(-1, 2)
    spread = None
    if travel == "pairmax" and k > 1:
        own = np.stack([np.where(tb.gain > 0, tb.weights.lambda_m * tb.path / tb.path_scale,
                                 0.0) for tb in tables])
        spread = travel_spread(own, gains > 0)
    elif travel not in TRAVEL:
        raise ValueError(f"unknown travel {travel!r}")
    cost = team_cost_of_views(u, cells, goals, here, n_cells=m.size, gain_scale=scale,
                              separation=separation, used=used, gains=gains, blockers=others,
                              extra=spread)
    return TeamProblem(cost, tuple(cands), tuple(tables), separation)


def code_cells(m: NDArray[np.int8], cs: CandidateSet, table: CostTable, camera: Camera,
               resolution: float, *, blocking: NDArray[np.bool_], unknown: NDArray[np.bool_],
               cache: VisibilityCache | None = None) -> list[NDArray[np.int64]]:
    """Per code of ``table``, the flat indices of the unknown cells its view sees (empty for
    unused codes and codes without gain).

    Notes
    -----
    The cells of code ``c`` are ``visible_unknown(m, Pose(x, y, theta_c), camera, ...)``
    (:func:`~hqcnbv.planners.gain.visible_unknown`) cell for cell and in the same order, found
    with one trace per position instead of one per code: occlusion does not depend on the
    heading, so the cells a camera sees at heading ``theta`` are those a 360-degree camera of
    the same range sees (row-major, through ``cache`` when given, which returns the same
    cells) that pass the camera's own wedge test :meth:`~hqcnbv.sensor.camera.Camera.in_fov`
    on the same offsets ``(col + 0.5) res - x``, ``(row + 0.5) res - y`` that
    :func:`~hqcnbv.sensor.camera.candidate_cells` tests (the range test of the two traces is
    the same too).
    """
    n_cols = m.shape[1]
    full = Camera(fov=2.0 * math.pi, range=camera.range)
    traced: dict[int, tuple[NDArray[np.int64], NDArray[np.bool_]]] = {}
    views: list[NDArray[np.int64]] = []
    for c in range(table.used.size):
        if not table.used[c] or table.gain[c] <= 0:
            views.append(np.zeros(0, dtype=np.int64))
            continue
        q = int(table.position[c])
        if q not in traced:
            p = cs.positions[q]
            if cache is not None:
                rows, cols = cache.visible(m, p.x, p.y, camera, resolution, blocking=blocking,
                                           unknown=unknown)
            else:
                rows, cols = visible_unknown(m, Pose(p.x, p.y, 0.0), full, resolution,
                                             blocking=blocking, unknown=unknown)
            # the wedge test of every heading at once: elementwise the single heading's
            inside = camera.in_fov((cols + 0.5) * resolution - p.x,
                                   (rows + 0.5) * resolution - p.y, cs.headings)
            traced[q] = ((rows * n_cols + cols).astype(np.int64), inside)
        flat, inside = traced[q]
        views.append(flat[inside[int(table.heading[c])]])
    return views


def travel_spread(t: NDArray[np.float64], good: NDArray[np.bool_]
                  ) -> list[NDArray[np.float64]]:
    """The makespan-aware pair terms ``|t_i(a) - t_j(b)| / (K - 1)``, pairs ``i < j`` in
    lexicographic order.

    Parameters
    ----------
    t : ndarray, shape (K, 2^b)
        Every code's own travel term ``lambda_m M / path_scale`` [cost units] (0 for codes
        without gain).
    good : ndarray of bool, shape (K, 2^b)
        Codes with a positive gain (the others get no spread term: their ``u`` puts them last).

    Notes
    -----
    With ``max(a, b) = (a + b) / 2 + |a - b| / 2``, the robots' own travel terms plus these
    pair terms are ``2 / (K - 1) sum_{i<j} max(t_i, t_j)``: for ``K = 2`` twice the round's
    longest move (the round's time, at the weight the sum gives two equal moves), for
    ``K > 2`` a rank-weighted sum that weights the ``r``-th shortest move by ``2 (r - 1) /
    (K - 1)`` (the longest by 2, the shortest by 0). A move shorter than another robot's is
    then free up to that length, as it is in the round's time. The sum counts every robot's
    move alike; the makespan counts only the longest.
    """
    k = t.shape[0]
    out = []
    for i in range(k):
        for j in range(i + 1, k):
            d = np.abs(t[i][:, None] - t[j][None, :]) / (k - 1)
            out.append(np.where(good[i][:, None] & good[j][None, :], d, 0.0))
    return out


def common_scale(table: CostTable, scale: float, penalty: float) -> NDArray[np.float64]:
    """``J`` of ``table`` with ``E`` over ``scale`` [cells] instead of its own gain scale,
    padded again by the rule of :func:`~hqcnbv.planners.hqc.objective.cost.build_cost`."""
    good = table.gain > 0
    j = table.j + table.gain * (1.0 / table.gain_scale - 1.0 / scale)
    if not good.any():
        return np.asarray(table.j, dtype=np.float64)
    high, low = float(j[good].max()), float(j[good].min())
    step = penalty * (high - low if high > low else 1.0)
    return np.asarray(np.where(good, j, np.where(table.used, high + step, high + 2.0 * step)),
                      dtype=np.float64)
