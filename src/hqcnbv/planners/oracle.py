"""The ``oracle`` bound: the fewest views that reach a coverage level, from the ground truth.

**This module reads the ground truth** (``scene.occupancy``). It is not an online planner and is
not registered as one; it gives a reference against which planners are judged.

Candidate viewpoints are a lattice of positions ``spacing`` apart that satisfy the loop's
clearance rule on the ground truth (:meth:`MotionModel.segment_is_valid` of a zero-length move on
the true map), times ``headings`` equally spaced headings. Each candidate covers the *free* cells
that the true sensor sees from it (:func:`hqcnbv.sensor.visible_cells` on ``scene.occupancy``).
The start view is free: the loop always observes at the start pose, so its cells count as
covered and it counts as one view.

The minimum number of further views whose union reaches ``level * n_free`` observed free cells
is an exact partial set cover, solved as a MILP with :func:`scipy.optimize.milp` (HiGHS)::

    min sum_j x_j   s.t.   y_e <= sum_{j covers e} x_j,   sum_e w_e y_e >= need,
                           x, y binary,

after three reductions that keep the optimum: cells seen by the start view are removed; cells
covered by exactly the same candidates are merged into one element of weight ``w_e`` (their
count); candidates whose element set is a subset of another's are dropped (equal sets keep the
first); then elements are merged again. Greedy set cover on the same reduced problem gives an
upper bound.

The result is a lower bound on the number of views any planner needs *on this discretisation*
(lattice positions and headings; connectivity and path length ignored). A planner free to use
any pose could in principle need fewer. ``time_limit`` is HiGHS's own wall-clock limit per
level (and ``node_limit`` its branch-and-bound node limit), not a test timing: when either
stops the solver, the best cover found and the solver's proven lower bound (the largest of
its MIP dual bound, a Lagrangian bound and a counting bound, rounded up) are both reported, and
which bound it is.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.optimize import Bounds, LinearConstraint, milp

from hqcnbv.errors import ConfigError
from hqcnbv.motion.model import MotionModel
from hqcnbv.sensor.camera import Camera, visible_cells
from hqcnbv.world.grid import FREE, OCCUPIED
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene

__all__ = [
    "OracleBound",
    "LevelBound",
    "CandidateViews",
    "oracle_bound",
    "candidate_views",
    "reduce_cover",
    "greedy_cover",
    "solve_cover_milp",
    "lagrangian_bound",
    "counting_bound",
    "GROUND_TRUTH_NOTE",
]

log = logging.getLogger(__name__)

GROUND_TRUTH_NOTE = ("oracle bound: reads the ground truth (scene.occupancy); a lower bound on "
                     "the views any planner needs on this lattice of viewpoints, ignoring "
                     "connectivity and path length; the start view is included as view 1")


# -- candidates -----------------------------------------------------------------------------
@dataclass(frozen=True)
class CandidateViews:
    """Candidate viewpoints and the free cells each covers.

    Attributes
    ----------
    poses : tuple of Pose
        The candidates, position-major (``headings`` consecutive poses per position).
    cover : scipy.sparse.csr_matrix of bool, shape (n_candidates, n_cells)
        ``cover[j, i]``: candidate ``j`` sees free cell ``i`` (flat ``row * n_cols + col``).
    start_cells : ndarray of int
        Flat indices of the free cells the start view sees.
    n_free : int
        Free ground-truth cells.
    n_positions : int
        Lattice positions that satisfy the clearance rule.
    """

    poses: tuple[Pose, ...]
    cover: sp.csr_matrix
    start_cells: NDArray[np.intp]
    n_free: int
    n_positions: int


def _lattice(scene: Scene, spacing: float, clearance: float) -> list[tuple[float, float]]:
    """Lattice positions ``k * spacing`` inside the area that satisfy the clearance rule."""
    gt = np.where(scene.occupancy, OCCUPIED, FREE).astype(np.int8)
    motion = MotionModel(scene.width, scene.height, scene.resolution, clearance)
    nx = int(math.floor(scene.width / spacing + 1e-9))
    ny = int(math.floor(scene.height / spacing + 1e-9))
    out = []
    for j in range(ny + 1):
        for i in range(nx + 1):
            p = (i * spacing, j * spacing)
            if motion.segment_is_valid(gt, p, p):
                out.append(p)
    return out


def _wedge_masks(scene: Scene, x: float, y: float, rows: NDArray[np.intp],
                 cols: NDArray[np.intp], thetas: NDArray[np.float64],
                 camera: Camera) -> NDArray[np.bool_]:
    """``(n_headings, n)`` field-of-view masks, with exactly the sensor's arithmetic."""
    res = scene.resolution
    dx = (cols + 0.5) * res - x
    dy = (rows + 0.5) * res - y
    if camera.fov >= 2.0 * math.pi - 1e-12:
        return np.ones((thetas.size, rows.size), dtype=bool)
    d2 = dx * dx + dy * dy
    base = np.arctan2(dy, dx)
    out = np.empty((thetas.size, rows.size), dtype=bool)
    for k, th in enumerate(thetas):
        ang = base - th
        ang = (ang + math.pi) % (2.0 * math.pi) - math.pi
        out[k] = (np.abs(ang) <= camera.fov / 2.0 + 1e-12) | (d2 < 1e-18)
    return out


def _free_visible(scene: Scene, pose: Pose, camera: Camera) -> NDArray[np.intp]:
    rows, cols = visible_cells(scene.occupancy, pose, camera, scene.resolution)
    free = ~scene.occupancy[rows, cols]
    return (rows[free] * scene.shape[1] + cols[free]).astype(np.intp)


def candidate_views(scene: Scene, *, spacing: float = 0.5, headings: int = 16,
                    camera: Camera | None = None, clearance: float = 0.25) -> CandidateViews:
    """Build the candidate viewpoints and their covered free cells (reads the ground truth).

    Occlusion does not depend on the heading, so each position's line of sight is computed once
    with a full-circle camera of the same range and cut into the ``headings`` wedges with the
    sensor's own field-of-view test; the result equals :func:`visible_cells` per pose.

    Parameters
    ----------
    scene : Scene
        The scene (its ground truth is read).
    spacing : float
        Lattice spacing [units].
    headings : int
        Headings per position, ``2*pi*k/headings`` [rad] wrapped to ``[-pi, pi)``.
    camera : Camera, optional
        The sensor (default: the loop's camera).
    clearance : float
        Robot clearance radius [units] (the loop's rule).
    """
    camera = camera or Camera()
    res = scene.resolution
    thetas = np.array([(2.0 * math.pi * k / headings + math.pi) % (2.0 * math.pi) - math.pi
                       for k in range(headings)])
    full = Camera(fov=2.0 * math.pi, range=camera.range)
    occ = scene.occupancy
    n_cols = scene.shape[1]
    positions = _lattice(scene, spacing, clearance)
    poses: list[Pose] = []
    indptr = [0]
    indices: list[NDArray[np.intp]] = []
    for x, y in positions:
        rows, cols = visible_cells(occ, Pose(x, y, 0.0), full, res)
        free = ~occ[rows, cols]
        rows, cols = rows[free], cols[free]
        flat = (rows * n_cols + cols).astype(np.intp)
        masks = _wedge_masks(scene, x, y, rows, cols, thetas, camera)
        for k, th in enumerate(thetas):
            sel = np.sort(flat[masks[k]])
            indices.append(sel)
            indptr.append(indptr[-1] + sel.size)
            poses.append(Pose(float(x), float(y), float(th)))
    idx = np.concatenate(indices) if indices else np.zeros(0, dtype=np.intp)
    cover = sp.csr_matrix((np.ones(idx.size, dtype=bool), idx, np.array(indptr)),
                          shape=(len(poses), occ.size))
    start_cells = np.unique(_free_visible(scene, scene.start, camera))
    return CandidateViews(tuple(poses), cover, start_cells, scene.n_free, len(positions))


# -- reductions -----------------------------------------------------------------------------
def _merge_columns(mat: sp.csr_matrix, weights: NDArray[np.int64]
                   ) -> tuple[sp.csr_matrix, NDArray[np.int64], NDArray[np.intp]]:
    """Merge identical columns (same set of rows) summing their weights; drop empty columns.

    Returns the merged matrix, the weights and, for each kept original column, its element.
    """
    csc = mat.tocsc()
    csc.sort_indices()
    groups: dict[bytes, int] = {}
    element = np.full(csc.shape[1], -1, dtype=np.intp)
    reps: list[int] = []
    w: list[int] = []
    for c in range(csc.shape[1]):
        lo, hi = csc.indptr[c], csc.indptr[c + 1]
        if hi == lo:
            continue
        key = csc.indices[lo:hi].tobytes()
        e = groups.get(key)
        if e is None:
            e = len(reps)
            groups[key] = e
            reps.append(c)
            w.append(0)
        w[e] += int(weights[c])
        element[c] = e
    merged = csc[:, reps].tocsr() if reps else sp.csr_matrix((mat.shape[0], 0), dtype=bool)
    return merged, np.array(w, dtype=np.int64), element


def _dominated(mat: sp.csr_matrix, *, chunk: int = 1 << 24) -> NDArray[np.bool_]:
    """Rows whose set is a subset of another row's (equal sets: all but the first).

    Any dominator of a row must contain the row's rarest column, so rows are grouped by their
    rarest column and compared only with the rows containing it, as packed bit sets restricted
    to the words the group's rows occupy (``A`` is in ``B`` iff ``A & ~B == 0``).
    """
    n, k = mat.shape
    a = mat.tocsr()
    a.sort_indices()
    size = np.diff(a.indptr)
    out = size == 0
    nonempty = np.flatnonzero(size > 0)
    if nonempty.size == 0:
        return out
    words = (k + 63) // 64
    bits = np.zeros(n * words, dtype=np.uint64)
    owner = np.repeat(np.arange(n), size)
    np.bitwise_or.at(bits, owner * words + a.indices // 64,
                     np.left_shift(np.uint64(1), (a.indices % 64).astype(np.uint64)))
    bits = bits.reshape(n, words)
    first_word = np.zeros(n, dtype=np.intp)
    last_word = np.zeros(n, dtype=np.intp)
    first_word[nonempty] = a.indices[a.indptr[:-1][nonempty]] // 64
    last_word[nonempty] = a.indices[a.indptr[1:][nonempty] - 1] // 64
    csc = a.tocsc()
    cnt = np.diff(csc.indptr)
    key = cnt[a.indices].astype(np.int64) * (k + 1) + a.indices
    rare = np.minimum.reduceat(key, a.indptr[:-1][nonempty]) % (k + 1)
    order = np.argsort(rare, kind="stable")
    rows_sorted = nonempty[order]
    rare_sorted = rare[order]
    starts = np.flatnonzero(np.r_[True, rare_sorted[1:] != rare_sorted[:-1]])
    ends = np.r_[starts[1:], rare_sorted.size]
    for s, e in zip(starts, ends, strict=True):
        col = int(rare_sorted[s])
        pool = csc.indices[csc.indptr[col]:csc.indptr[col + 1]]
        grp_all = rows_sorted[s:e]
        w0 = int(first_word[grp_all].min())
        w1 = int(last_word[grp_all].max()) + 1
        notp = ~bits[pool, w0:w1]
        sp_pool = size[pool][None, :]
        step = max(1, chunk // max(1, pool.size * (w1 - w0)))
        for b0 in range(0, grp_all.size, step):
            grp = grp_all[b0:b0 + step]
            inside = ~np.any(bits[grp, None, w0:w1] & notp[None, :, :], axis=2)
            sg = size[grp][:, None]
            wins = (sp_pool > sg) | ((sp_pool == sg) & (pool[None, :] < grp[:, None]))
            out[grp] = (inside & wins).any(axis=1)
    return out


def lagrangian_bound(mat: sp.csr_matrix, weights: NDArray[np.int64], need: int, *,
                     iterations: int = 300) -> float:
    """A valid lower bound on the fewest rows covering ``need`` weight (subgradient method).

    Relaxing ``y_e <= sum_j x_j`` with multipliers ``u >= 0`` gives
    ``L(u) = sum_j min(0, 1 - sum_{e in j} u_e) + min {u.y : w.y >= need, 0 <= y <= 1}``, a
    lower bound for every ``u`` (the second term is a fractional knapsack, solved exactly by
    sorting). Returns the best ``L(u)`` over ``iterations`` Polyak subgradient steps.
    """
    if need <= 0:
        return 0.0
    a = mat.astype(np.float64).tocsr()
    at = a.T.tocsr()
    w = weights.astype(np.float64)
    n, k = a.shape
    sizes = np.asarray(a @ w).ravel()
    u = np.full(k, 1.0 / max(float(sizes.max()), 1.0))
    best = 0.0
    target_ub = float(n)
    g = greedy_cover(mat, weights, need)
    if g is not None:
        target_ub = float(len(g))
    step_scale = 2.0
    since = 0
    for _ in range(iterations):
        red = 1.0 - a @ u
        x = red < 0.0
        ratio = np.argsort(u / w, kind="stable")
        cum = np.cumsum(w[ratio])
        m = int(np.searchsorted(cum, need - 1e-9))
        y = np.zeros(k)
        y[ratio[:m]] = 1.0
        if m < k:
            y[ratio[m]] = (need - (cum[m - 1] if m > 0 else 0.0)) / w[ratio[m]]
        val = float(red[x].sum() + u @ y)
        if val > best + 1e-9:
            best, since = val, 0
        else:
            since += 1
            if since >= 20:
                step_scale, since = step_scale / 2.0, 0
        sub = y - at @ x.astype(np.float64)
        nrm = float(sub @ sub)
        if nrm <= 1e-18 or step_scale < 1e-6:
            break
        u = np.maximum(0.0, u + step_scale * (target_ub - val) / nrm * sub)
    return best


def counting_bound(mat: sp.csr_matrix, weights: NDArray[np.int64], need: int) -> int:
    """Fewest rows whose sizes (largest first) add up to ``need``: a valid lower bound."""
    if need <= 0:
        return 0
    sizes = np.sort(np.asarray(mat.astype(np.float64) @ weights.astype(np.float64)).ravel())
    cum = np.cumsum(sizes[::-1])
    return int(np.searchsorted(cum, need - 1e-9)) + 1


@dataclass(frozen=True)
class _Reduced:
    mat: sp.csr_matrix  # kept candidates x elements
    weights: NDArray[np.int64]
    kept: NDArray[np.intp]  # candidate indices
    n_nonempty: int


def reduce_cover(cover: sp.csr_matrix, covered: NDArray[np.intp], *, prune: bool = True,
                 merge: bool = True) -> _Reduced:
    """Residual problem after the covered cells: merge cells, prune dominated candidates, merge.

    Parameters
    ----------
    cover : csr_matrix of bool, shape (n_candidates, n_cells)
        Candidate cover sets.
    covered : ndarray of int
        Cells already covered (the start view's); they are removed.
    prune, merge : bool
        Apply dominance pruning / element merging (both keep the optimum).
    """
    n_cand, n_cells = cover.shape
    keep_col = np.ones(n_cells, dtype=bool)
    keep_col[covered] = False
    mat = cover[:, np.flatnonzero(keep_col)].tocsr()
    weights = np.ones(mat.shape[1], dtype=np.int64)
    colnnz = np.diff(mat.tocsc().indptr)
    mat = mat[:, np.flatnonzero(colnnz > 0)].tocsr()
    weights = weights[colnnz > 0]
    rows = np.flatnonzero(np.diff(mat.indptr) > 0)
    n_nonempty = int(rows.size)
    mat = mat[rows].tocsr()
    kept = rows.astype(np.intp)
    if merge:
        mat, weights, _ = _merge_columns(mat, weights)
    if prune and mat.shape[0] > 1:
        dom = _dominated(mat)
        kept = kept[~dom]
        mat = mat[np.flatnonzero(~dom)].tocsr()
        if merge:
            mat, weights, _ = _merge_columns(mat, weights)
    return _Reduced(mat, weights, kept, n_nonempty)


def greedy_cover(mat: sp.csr_matrix, weights: NDArray[np.int64], need: int) -> list[int] | None:
    """Greedy partial set cover: repeatedly take the row covering the most uncovered weight.

    Returns the chosen rows (first best on ties), or ``None`` if ``need`` is out of reach.
    """
    if need <= 0:
        return []
    a = mat.astype(np.float64).tocsr()
    u = weights.astype(np.float64).copy()
    chosen: list[int] = []
    got = 0.0
    while got < need - 1e-9:
        g = a @ u
        j = int(np.argmax(g))
        if g[j] <= 0.0:
            return None
        chosen.append(j)
        got += float(g[j])
        u[a.indices[a.indptr[j]:a.indptr[j + 1]]] = 0.0
    return chosen


@dataclass(frozen=True)
class _MilpResult:
    chosen: list[int] | None
    dual_bound: float | None
    status: str
    message: str
    gap: float | None
    nodes: int | None


def solve_cover_milp(mat: sp.csr_matrix, weights: NDArray[np.int64], need: int, *,
                     time_limit: float | None = 60.0, node_limit: int | None = None
                     ) -> _MilpResult:
    """Exact partial set cover ``min sum x`` with HiGHS (:func:`scipy.optimize.milp`).

    ``time_limit`` [s] and ``node_limit`` are HiGHS's own limits.
    """
    n, k = mat.shape
    if need <= 0:
        return _MilpResult([], 0.0, "optimal", "nothing to cover", 0.0, 0)
    c = np.r_[np.ones(n), np.zeros(k)]
    link = sp.hstack([-mat.T.astype(np.float64), sp.identity(k, format="csr")], format="csr")
    total = sp.csr_matrix(np.r_[np.zeros(n), weights.astype(np.float64)][None, :])
    cons = [LinearConstraint(link, -np.inf, 0.0), LinearConstraint(total, float(need), np.inf)]
    opts: dict[str, Any] = {"disp": False, "presolve": True}
    if time_limit is not None:
        opts["time_limit"] = float(time_limit)
    if node_limit is not None:
        opts["node_limit"] = int(node_limit)
    res = milp(c, constraints=cons, integrality=np.ones(n + k), bounds=Bounds(0.0, 1.0),
               options=opts)
    status = {0: "optimal", 1: "limit", 2: "infeasible", 3: "unbounded"}.get(res.status, "error")
    chosen = None
    if res.x is not None:
        chosen = [int(j) for j in np.flatnonzero(res.x[:n] > 0.5)]
    dual = getattr(res, "mip_dual_bound", None)
    gap = getattr(res, "mip_gap", None)
    nodes = getattr(res, "mip_node_count", None)
    return _MilpResult(chosen, None if dual is None else float(dual), status, str(res.message),
                       None if gap is None else float(gap), None if nodes is None else int(nodes))


# -- results --------------------------------------------------------------------------------
@dataclass(frozen=True)
class LevelBound:
    """The bound at one coverage level. View counts include the start view.

    Attributes
    ----------
    level : float
        Coverage level (observed free / all free cells).
    need_cells : int
        Free cells that must be observed, ``ceil(level * n_free)``.
    best_views : int or None
        Size of the best cover found (``None``: the level is out of reach of the candidates).
    lower_bound : int or None
        Proven lower bound, the start view included: the largest of HiGHS's MIP dual bound, the
        Lagrangian bound and the counting bound, each rounded up.
    optimal : bool
        ``best_views == lower_bound``.
    greedy_views : int or None
        Size of the greedy cover (an upper bound).
    viewpoints : tuple of (x, y, theta)
        The best cover, the start pose first [units, units, rad].
    covered_cells : int
        Free cells the best cover observes.
    status : str
        ``optimal``, ``limit`` (time or node limit hit), ``infeasible``, ``trivial`` (the start
        view suffices) or ``error``.
    source : str
        Where ``best_views`` comes from: ``milp``, ``greedy`` or ``start``.
    solver_message : str
        HiGHS's message.
    solve_time_s : float
        Wall time of the MILP [s].
    nodes : int or None
        Branch-and-bound nodes HiGHS explored.
    lower_bound_source : str
        Which bound gave ``lower_bound``: ``milp`` (HiGHS's dual bound, or its optimum),
        ``lagrangian`` (:func:`lagrangian_bound`) or ``counting`` (:func:`counting_bound`).
    lower_bounds : Mapping
        Every lower bound computed, each including the start view.
    """

    level: float
    need_cells: int
    best_views: int | None
    lower_bound: int | None
    optimal: bool
    greedy_views: int | None
    viewpoints: tuple[tuple[float, float, float], ...]
    covered_cells: int
    status: str
    source: str
    solver_message: str = ""
    solve_time_s: float = 0.0
    nodes: int | None = None
    lower_bound_source: str = "milp"
    lower_bounds: Mapping[str, int] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"level": self.level, "need_cells": self.need_cells,
                "best_views": self.best_views, "lower_bound": self.lower_bound,
                "optimal": self.optimal, "greedy_views": self.greedy_views,
                "viewpoints": [list(v) for v in self.viewpoints],
                "covered_cells": self.covered_cells, "status": self.status,
                "source": self.source, "solver_message": self.solver_message,
                "solve_time_s": self.solve_time_s, "nodes": self.nodes,
                "lower_bound_source": self.lower_bound_source,
                "lower_bounds": dict(self.lower_bounds)}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> LevelBound:
        d = dict(d)
        d["viewpoints"] = tuple(tuple(float(x) for x in v) for v in d.get("viewpoints", ()))
        return cls(**d)


@dataclass(frozen=True)
class OracleBound:
    """The oracle bound of a scene (computed from the ground truth; see the module docstring).

    Attributes
    ----------
    scene, scene_hash : str
        Scene name and geometry hash.
    levels : tuple of LevelBound
        One result per coverage level.
    settings : Mapping
        ``spacing`` [units], ``headings``, ``camera``, ``clearance`` [units], ``time_limit``
        [s, HiGHS's limit per level], ``node_limit``, ``prune``, ``merge``.
    stats : Mapping
        ``n_free``, ``start_cells``, ``positions``, ``candidates``, ``candidates_nonempty``
        (seeing a cell the start view does not), ``candidates_after_pruning`` (after dominance
        pruning), ``cells_residual``, ``elements`` (after merging), ``build_time_s``,
        ``reduce_time_s``.
    uses_ground_truth : bool
        Always ``True``: this bound reads ``scene.occupancy``.
    note : str
        What the bound means.
    """

    scene: str
    scene_hash: str
    levels: tuple[LevelBound, ...]
    settings: Mapping[str, Any] = field(default_factory=dict)
    stats: Mapping[str, Any] = field(default_factory=dict)
    uses_ground_truth: bool = True
    note: str = GROUND_TRUTH_NOTE

    def level(self, level: float) -> LevelBound:
        """The result at ``level``."""
        for lb in self.levels:
            if abs(lb.level - level) < 1e-12:
                return lb
        raise KeyError(level)

    def to_dict(self) -> dict[str, Any]:
        return {"scene": self.scene, "scene_hash": self.scene_hash,
                "uses_ground_truth": self.uses_ground_truth, "note": self.note,
                "settings": dict(self.settings), "stats": dict(self.stats),
                "levels": [lb.to_dict() for lb in self.levels]}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> OracleBound:
        return cls(scene=d["scene"], scene_hash=d["scene_hash"],
                   levels=tuple(LevelBound.from_dict(x) for x in d["levels"]),
                   settings=dict(d.get("settings", {})), stats=dict(d.get("stats", {})),
                   uses_ground_truth=bool(d.get("uses_ground_truth", True)),
                   note=str(d.get("note", GROUND_TRUTH_NOTE)))


def _check_options(levels: Sequence[float], spacing: float, headings: int,
                   time_limit: float | None, node_limit: int | None) -> None:
    if not levels:
        raise ConfigError("give at least one level", field="levels")
    for lv in levels:
        if not (isinstance(lv, int | float) and 0.0 < lv <= 1.0):
            raise ConfigError(f"must be in (0, 1], got {lv!r}", field="levels")
    if not (isinstance(spacing, int | float) and math.isfinite(spacing) and spacing > 0):
        raise ConfigError(f"must be a positive number, got {spacing!r}", field="spacing")
    if isinstance(headings, bool) or not isinstance(headings, int) or headings < 1:
        raise ConfigError(f"must be a positive integer, got {headings!r}", field="headings")
    if time_limit is not None and not (isinstance(time_limit, int | float) and time_limit > 0):
        raise ConfigError(f"must be a positive number, got {time_limit!r}", field="time_limit")
    if node_limit is not None and (isinstance(node_limit, bool)
                                   or not isinstance(node_limit, int) or node_limit < 1):
        raise ConfigError(f"must be a positive integer, got {node_limit!r}", field="node_limit")


def oracle_bound(
    scene: Scene,
    *,
    levels: Sequence[float] = (0.9, 0.95),
    spacing: float = 0.5,
    headings: int = 16,
    camera: Camera | None = None,
    clearance: float = 0.25,
    time_limit: float | None = 60.0,
    node_limit: int | None = None,
    prune: bool = True,
    merge: bool = True,
    lagrange_iterations: int = 300,
    milp: bool = True,
) -> OracleBound:
    """The fewest views reaching each coverage level (reads the ground truth).

    Parameters
    ----------
    scene : Scene
        The scene; its ground truth ``scene.occupancy`` is read.
    levels : sequence of float
        Coverage levels in ``(0, 1]``.
    spacing : float
        Lattice spacing of candidate positions [units].
    headings : int
        Candidate headings per position.
    camera : Camera, optional
        The sensor (default: the loop's camera, FOV 2*pi/3, range 8 units).
    clearance : float
        Robot clearance radius [units]; positions must satisfy the loop's clearance rule.
    time_limit : float, optional
        HiGHS's wall-clock limit per level [s] (the solver's own option, not a test timing).
    node_limit : int, optional
        HiGHS's branch-and-bound node limit per level (a work budget).
    prune, merge : bool
        Dominance pruning of candidates and merging of equivalent cells (both exact).
    milp : bool
        Solve the exact MILP (default). ``False`` keeps only the greedy cover (upper bound)
        and the counting and Lagrangian lower bounds: minutes faster on S1-S4, where HiGHS
        proves nothing within its limit anyway.
    lagrange_iterations : int
        Subgradient steps of the Lagrangian lower bound (0: skip it); a lower bound that holds
        when the MILP stops at its limit before its own bound is useful.

    Returns
    -------
    OracleBound
        Per level: best cover size, proven lower bound, optimality, greedy size, viewpoints.
    """
    levels = tuple(float(lv) for lv in levels)
    _check_options(levels, spacing, headings, time_limit, node_limit)
    camera = camera or Camera()
    t0 = time.perf_counter()
    cands = candidate_views(scene, spacing=spacing, headings=headings, camera=camera,
                            clearance=clearance)
    t1 = time.perf_counter()
    red = reduce_cover(cands.cover, cands.start_cells, prune=prune, merge=merge)
    t2 = time.perf_counter()
    n_free = cands.n_free
    n_start = int(cands.start_cells.size)
    start = (float(scene.start.x), float(scene.start.y), float(scene.start.theta))
    coverable = int(red.weights.sum())
    results = []
    for lv in levels:
        need_total = int(math.ceil(lv * n_free - 1e-9))
        need = need_total - n_start
        if need <= 0:
            results.append(LevelBound(lv, need_total, 1, 1, True, 1, (start,), n_start,
                                      "trivial", "start"))
            continue
        if coverable < need:
            results.append(LevelBound(lv, need_total, None, None, False, None, (), 0,
                                      "infeasible", "none",
                                      f"candidates cover at most {n_start + coverable} cells"))
            continue
        greedy = greedy_cover(red.mat, red.weights, need)
        ts = time.perf_counter()
        if milp:
            mr = solve_cover_milp(red.mat, red.weights, need, time_limit=time_limit,
                                  node_limit=node_limit)
        else:
            mr = _MilpResult(None, None, "skipped", "MILP skipped (milp=False)", None, 0)
        solve_time = time.perf_counter() - ts
        best, source = mr.chosen, "milp"
        if greedy is not None and (best is None or len(greedy) < len(best)):
            best, source = greedy, "greedy"
        bounds = {"counting": 1 + counting_bound(red.mat, red.weights, need)}
        if lagrange_iterations > 0:
            lag = lagrangian_bound(red.mat, red.weights, need, iterations=lagrange_iterations)
            bounds["lagrangian"] = 1 + int(math.ceil(lag - 1e-6))
        if mr.dual_bound is not None and math.isfinite(mr.dual_bound):
            bounds["milp"] = 1 + int(math.ceil(mr.dual_bound - 1e-6))
        if mr.status == "optimal" and mr.chosen is not None:
            bounds["milp"] = 1 + len(mr.chosen)
        lower_source = max(bounds, key=lambda name: (bounds[name], name == "milp"))
        lower = bounds[lower_source]
        best_views = None if best is None else 1 + len(best)
        covered = n_start
        vps: tuple[tuple[float, float, float], ...] = ()
        if best is not None:
            sel = red.mat[best]
            covered += int(red.weights[np.unique(sel.indices)].sum())
            chosen_poses = [cands.poses[int(red.kept[j])] for j in best]
            vps = (start, *((p.x, p.y, p.theta) for p in chosen_poses))
        optimal = best_views is not None and lower is not None and best_views <= lower
        results.append(LevelBound(lv, need_total, best_views, lower, bool(optimal),
                                  None if greedy is None else 1 + len(greedy), vps, covered,
                                  mr.status, source, mr.message, solve_time, mr.nodes,
                                  lower_source, bounds))
        log.info("oracle %s level %.3f: best %s, lower bound %s, greedy %s (%s)", scene.name, lv,
                 best_views, lower, results[-1].greedy_views, mr.status)
    settings = {"spacing": spacing, "headings": headings, "camera": camera.to_dict(),
                "clearance": clearance, "time_limit": time_limit, "node_limit": node_limit,
                "prune": prune, "merge": merge,
                "lagrange_iterations": lagrange_iterations, "milp": milp}
    stats = {"n_free": n_free, "start_cells": n_start, "positions": cands.n_positions,
             "candidates": len(cands.poses), "candidates_nonempty": red.n_nonempty,
             "candidates_after_pruning": int(red.kept.size), "cells_residual": coverable,
             "elements": int(red.mat.shape[1]), "build_time_s": t1 - t0,
             "reduce_time_s": t2 - t1}
    return OracleBound(scene.name, scene.geometry_hash, tuple(results), settings, stats)
