"""Candidate viewpoints of the ``objective`` formulation, from the robot's map only: positions
(:func:`find_positions`), their view gains (:func:`score_positions`), the best kept
(:func:`keep_best`) and their executed paths (:func:`plan_path`)."""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hqcnbv.motion.model import MotionModel, Point, polyline_length
from hqcnbv.planners.base import PlanningContext
from hqcnbv.planners.frontier_clusters import Frontier, find_frontiers, frontier_approaches
from hqcnbv.planners.gain import even_headings
from hqcnbv.planners.geometry import cell_index
from hqcnbv.planners.hqc.objective.visibility import VisibilityCache, view_gains_at
from hqcnbv.planners.paths import DistanceField, reachable_distances, shortest_path
from hqcnbv.world.grid import OCCUPIED, UNKNOWN

__all__ = [
    "KINDS",
    "Position",
    "CandidateSet",
    "split_frontier",
    "CandidateRules",
    "ring_cells",
    "lattice_cells",
    "clearances",
    "find_positions",
    "score_positions",
    "keep_best",
    "plan_path",
    "plan_paths",
    "with_path",
    "candidate_set",
]

KINDS: tuple[str, ...] = ("current", "frontier", "ring", "lattice")
"""Position kinds, in merge and tie-break order."""

Cell = tuple[int, int]


@dataclass(frozen=True)
class CandidateRules:
    """Which positions are candidates (see :func:`find_positions`; lengths in [units]).

    Attributes
    ----------
    min_frontier_size, frontier_chunk, snap_distance
        Frontier clusters shorter than ``min_frontier_size`` give none; longer than
        ``frontier_chunk`` (``None``: never) are cut; ``snap_distance`` is the approach's
        largest distance to its frontier cell (``None``: the motion radius plus two cells).
    ring_radii, ring_bearings, ring_detour
        The ring positions.
    lattice_spacing, lattice_reach
        The lattice positions (``None`` spacing: none; ``None`` reach: any path length).
    """

    min_frontier_size: float = 0.75
    frontier_chunk: float | None = 4.0
    snap_distance: float | None = None
    ring_radii: tuple[float, ...] = (2.0, 4.5)
    ring_bearings: int = 12
    ring_detour: float = 2.0
    lattice_spacing: float | None = None
    lattice_reach: float | None = None


@dataclass(frozen=True, eq=False)
class Position:
    """One candidate position.

    Attributes
    ----------
    x, y : float
        Where the camera would stand [units].
    kind : str
        One of :data:`KINDS`.
    cell : tuple of int
        ``(row, col)`` of the cell holding the position.
    distance : float
        Shortest-path length from the robot through traversable cells [units]
        (:class:`~hqcnbv.planners.paths.DistanceField`; 0 for ``"current"``).
    gains : ndarray of int64, shape (n_headings,)
        Unknown cells the camera would see at each heading (0 where the heading is tabu).
    clearance : float
        Distance from the position's cell centre to the nearest known-occupied cell centre or
        to the area border, whichever is nearer [units].
    path : tuple of (x, y)
        The executed polyline from the robot to the position (``()`` until
        :func:`plan_paths`; ``((x, y),)`` for ``"current"``).
    """

    x: float
    y: float
    kind: str
    cell: Cell
    distance: float
    gains: NDArray[np.int64]
    clearance: float
    path: tuple[Point, ...] = ()

    @property
    def best_gain(self) -> int:
        """The largest gain over the headings [cells]."""
        return int(self.gains.max(initial=0))

    @property
    def path_length(self) -> float:
        """Length of :attr:`path` [units] (the grid distance until the path is planned)."""
        return polyline_length(self.path) if len(self.path) > 1 else (
            0.0 if self.path else self.distance)

    def to_dict(self) -> dict[str, object]:
        return {"x": self.x, "y": self.y, "kind": self.kind, "cell": list(self.cell),
                "distance": self.distance, "best_gain": self.best_gain,
                "clearance": self.clearance, "path_length": self.path_length}


@dataclass(frozen=True, eq=False)
class CandidateSet:
    """The kept positions and how they were found.

    Attributes
    ----------
    positions : tuple of Position
        At most ``2**position_bits``, ranked (best gain first); position code ``i`` is
        ``positions[i]``.
    headings : ndarray of float, shape (2**heading_bits,)
        Heading ``h`` of every code [rad] (:func:`~hqcnbv.planners.gain.even_headings`).
    field : DistanceField
        Shortest-path distances from the robot.
    n_found : dict
        Positions found per kind, before ranking.
    n_scored : int
        Positions whose gains were traced (the rest had no unknown cell in range).
    n_frontiers : int
        Frontier clusters at least ``min_frontier_size`` long.
    n_reachable_frontiers : int
        Of those, the ones with a reachable approach for at least one piece.
    """

    positions: tuple[Position, ...]
    headings: NDArray[np.float64]
    field: DistanceField
    n_found: dict[str, int]
    n_scored: int
    n_frontiers: int
    n_reachable_frontiers: int


def split_frontier(f: Frontier, chunk: float | None, resolution: float) -> list[Frontier]:
    """``f`` cut into pieces: its cells grouped by square blocks of side ``chunk`` [units].

    ``chunk=None`` or a frontier no longer than ``chunk`` gives ``[f]``. Blocks are aligned on
    the frontier's lowest row and column; pieces come in block row-major order, each a
    :class:`Frontier` with its own size, length, centroid and middle cell.
    """
    if chunk is None or f.length <= chunk + 1e-9:
        return [f]
    k = max(1, int(math.floor(chunk / resolution + 1e-9)))
    rows, cols = f.rows, f.cols
    key = ((rows - rows.min()) // k) * (int(cols.max() - cols.min()) // k + 1) + (
        (cols - cols.min()) // k)
    out: list[Frontier] = []
    for b in np.unique(key):
        sel = np.flatnonzero(key == b)
        r, c = rows[sel], cols[sel]
        cx, cy = (c + 0.5) * resolution, (r + 0.5) * resolution
        mx, my = float(cx.mean()), float(cy.mean())
        j = int(np.argmin((cx - mx) ** 2 + (cy - my) ** 2))
        out.append(Frontier(cells=tuple(zip(r.tolist(), c.tolist(), strict=True)),
                            size=int(sel.size), length=float(sel.size * resolution),
                            centroid=(mx, my), middle=(int(r[j]), int(c[j]))))
    return out


def ring_cells(field: DistanceField, here: Point, radii: Sequence[float], n_bearings: int,
               *, detour: float) -> list[Cell]:
    """The reachable cells of the ring positions (see :func:`find_positions`), radius by radius,
    bearing by bearing (bearing ``2 pi j / n_bearings`` from +x); duplicates kept."""
    reach = field.reachable
    if not radii or n_bearings == 0 or not reach.any():
        return []
    res = field.resolution
    rr, cc = np.nonzero(reach)
    cx, cy = (cc + 0.5) * res, (rr + 0.5) * res
    dist = field.distance[rr, cc]
    out: list[Cell] = []
    bearings = 2.0 * math.pi * np.arange(n_bearings) / n_bearings
    for r in radii:
        tol = r * math.sin(math.pi / n_bearings) + res
        ok = dist <= detour * r + 1e-9
        if not ok.any():
            continue
        px, py, rows, cols = cx[ok], cy[ok], rr[ok], cc[ok]
        tx = here[0] + r * np.cos(bearings)
        ty = here[1] + r * np.sin(bearings)
        d2 = (px[None, :] - tx[:, None]) ** 2 + (py[None, :] - ty[:, None]) ** 2
        best = np.argmin(d2, axis=1)
        for j, i in enumerate(best.tolist()):
            if d2[j, i] <= tol * tol + 1e-12:
                out.append((int(rows[i]), int(cols[i])))
    return out


def clearances(m: NDArray[np.int8], resolution: float, width: float,
               height: float) -> NDArray[np.float64]:
    """Per cell, the distance from its centre to the nearest known-occupied cell centre or to
    the area border, whichever is nearer [units]."""
    occupied = m == OCCUPIED
    n_rows, n_cols = m.shape
    rows = (np.arange(n_rows) + 0.5) * resolution
    cols = (np.arange(n_cols) + 0.5) * resolution
    border = np.minimum(np.minimum(rows, height - rows)[:, None],
                        np.minimum(cols, width - cols)[None, :])
    if not occupied.any():
        return np.asarray(border, dtype=np.float64)
    edt = np.asarray(ndimage.distance_transform_edt(~occupied), dtype=np.float64) * resolution
    return np.minimum(edt, border)


def lattice_cells(field: DistanceField, spacing: float | None,
                  reach: float | None) -> list[Cell]:
    """The reachable lattice cells (see :func:`find_positions`), in row-major order."""
    if spacing is None:
        return []
    k = max(1, int(round(spacing / field.resolution)))
    sub = np.zeros(field.shape, dtype=bool)
    sub[k // 2::k, k // 2::k] = True
    ok = sub & field.reachable
    if reach is not None:
        ok &= field.distance <= reach + 1e-9
    rows, cols = np.nonzero(ok)
    return list(zip(rows.tolist(), cols.tolist(), strict=True))


def find_positions(m: NDArray[np.int8], here: Point, field: DistanceField, rules: CandidateRules,
                   *, resolution: float, snap_distance: float
                   ) -> tuple[list[tuple[str, Point, Cell, float]], dict[str, int], int, int]:
    """Candidate positions before scoring: ``[(kind, (x, y), cell, distance), ...]`` merged by
    cell, with the counts per kind found, the number of frontiers and of reachable ones.

    Notes
    -----
    Each position is reached by a shortest path through known free space (the baselines' own
    :mod:`hqcnbv.planners.paths` and :mod:`hqcnbv.planners.frontier_clusters`):

    - ``"current"``: the robot's position (turn in place, no path);
    - ``"frontier"``: the approach point
      (:func:`~hqcnbv.planners.frontier_clusters.frontier_approaches`) of every frontier
      cluster at least ``min_frontier_size`` long; a cluster longer than ``frontier_chunk`` is
      first cut into pieces (:func:`split_frontier`), one approach per piece;
    - ``"ring"``: for every radius ``r`` of ``ring_radii`` and every one of ``ring_bearings``
      evenly spaced bearings ``b``, the reachable cell whose centre is nearest the point
      ``here + r (cos b, sin b)``, if it lies within ``r sin(pi / ring_bearings) + resolution``
      of that point and its path length is at most ``ring_detour * r``;
    - ``"lattice"``: the reachable cells on a fixed lattice of the map (every ``k`` cells in
      rows and columns, ``k = round(lattice_spacing / resolution)``, starting at ``k // 2``)
      whose path length is at most ``lattice_reach``. The lattice does not move with the
      robot, so its positions recur from step to step (:class:`VisibilityCache`).

    Positions falling in one cell are merged (the first kind in the order above wins).
    """
    reach = field.reachable
    found: dict[str, int] = dict.fromkeys(KINDS, 0)
    out: list[tuple[str, Point, Cell, float]] = []
    seen: set[Cell] = set()

    def add(kind: str, p: Point, cell: Cell, d: float) -> None:
        found[kind] += 1
        if cell not in seen:
            seen.add(cell)
            out.append((kind, p, cell, d))

    add("current", here, cell_index(here[0], here[1], resolution, m.shape), 0.0)
    frontiers = find_frontiers(m, resolution, min_size=rules.min_frontier_size)
    n_reachable = 0
    for f in frontiers:
        pieces = split_frontier(f, rules.frontier_chunk, resolution)
        any_ok = False
        for a in frontier_approaches(pieces, field, m, snap_distance=snap_distance):
            if a is None or not reach[a.goal]:
                continue
            any_ok = True
            add("frontier", a.point, a.goal, a.distance)
        n_reachable += any_ok
    for r, c in ring_cells(field, here, rules.ring_radii, rules.ring_bearings,
                           detour=rules.ring_detour):
        add("ring", field.centre(r, c), (r, c), float(field.distance[r, c]))
    for r, c in lattice_cells(field, rules.lattice_spacing, rules.lattice_reach):
        add("lattice", field.centre(r, c), (r, c), float(field.distance[r, c]))
    return out, found, len(frontiers), n_reachable


def score_positions(m: NDArray[np.int8], raw: list[tuple[str, Point, Cell, float]],
                    headings: NDArray[np.float64], context: PlanningContext, *,
                    tabu: Collection[tuple[int, int, int]] = (),
                    cache: VisibilityCache | None = None,
                    shadow: NDArray[np.bool_] | None = None) -> tuple[list[Position], int]:
    """:class:`Position` records with their view gains and clearances, and the number of
    positions whose visibility was needed (traced or taken from ``cache``); ``shadow``: see
    :func:`view_gains_at`.

    Notes
    -----
    Each position's gains come from one visibility computation (through
    :class:`VisibilityCache`, exact across steps), as :func:`hqcnbv.planners.gain.heading_gains`
    does it: the unknown cells a 360-degree camera sees through the known map, unknown cells
    not occluding, split into the camera's wedges (:func:`~hqcnbv.planners.gain.wedge_sums`).
    Positions with no unknown cell within the camera's range skip it (all gains 0).
    """
    res, camera = context.resolution, context.camera
    blocking, unknown = m == OCCUPIED, m == UNKNOWN
    near = (np.asarray(ndimage.distance_transform_edt(~unknown), dtype=np.float64) * res
            if unknown.any() else np.full(m.shape, np.inf))
    clear = clearances(m, res, context.width, context.height)
    reach = camera.range + res
    out: list[Position] = []
    n_scored = 0
    for kind, (x, y), cell, d in raw:
        if near[cell] <= reach:
            gains = view_gains_at(m, x, y, headings, camera, res, blocking=blocking,
                                  unknown=unknown, cache=cache, shadow=shadow)
            n_scored += 1
        else:
            gains = np.zeros(headings.size, dtype=np.int64)
        for k in range(headings.size):
            if (cell[0], cell[1], k) in tabu:
                gains[k] = 0
        gains.setflags(write=False)
        out.append(Position(float(x), float(y), kind, cell, float(d), gains,
                            float(clear[cell])))
    return out, n_scored


def keep_best(positions: list[Position], n_keep: int) -> tuple[Position, ...]:
    """The positions with a positive best gain, ranked by best gain (ties: shorter path, then
    kind order, then found order), at most ``n_keep`` of them."""
    kind_rank = {k: i for i, k in enumerate(KINDS)}
    idx = [i for i, p in enumerate(positions) if p.best_gain > 0]
    idx.sort(key=lambda i: (-positions[i].best_gain, positions[i].distance,
                            kind_rank[positions[i].kind], i))
    return tuple(positions[i] for i in idx[:n_keep])


def plan_path(m: NDArray[np.int8], p: Position, field: DistanceField,
              motion: MotionModel) -> tuple[Point, ...]:
    """The executed polyline to ``p``: ``((x, y),)`` for the current position, the straight
    move when valid, else the smoothed shortest path to its cell
    (:func:`~hqcnbv.planners.paths.shortest_path`); either passes the loop's
    :meth:`~hqcnbv.motion.model.MotionModel.path_is_valid`."""
    here = field.start
    if p.kind == "current":
        return (here,)
    if motion.segment_is_valid(m, here, (p.x, p.y)):
        return (here, (p.x, p.y))
    return tuple(shortest_path(m, field, p.cell[0], p.cell[1], motion))


def plan_paths(m: NDArray[np.int8], positions: Sequence[Position], field: DistanceField,
               motion: MotionModel) -> tuple[Position, ...]:
    """The positions with their executed paths (:func:`plan_path`)."""
    return tuple(with_path(p, plan_path(m, p, field, motion)) for p in positions)


def with_path(p: Position, path: tuple[Point, ...]) -> Position:
    """``p`` with its executed path set."""
    return Position(p.x, p.y, p.kind, p.cell, p.distance, p.gains, p.clearance, path)


def candidate_set(m: NDArray[np.int8], here: Point, context: PlanningContext,
                  rules: CandidateRules, *, n_keep: int, n_headings: int,
                  tabu: Collection[tuple[int, int, int]] = (),
                  cache: VisibilityCache | None = None,
                  shadow: NDArray[np.bool_] | None = None) -> CandidateSet:
    """Every step but the paths: field, positions (:func:`find_positions`), gains
    (:func:`score_positions`), ranking (:func:`keep_best`) (``shadow``: see
    :func:`view_gains_at`)."""
    motion = context.motion
    field = reachable_distances(m, here, motion)
    snap = (motion.radius + 2.0 * context.resolution if rules.snap_distance is None
            else rules.snap_distance)
    raw, found, n_frontiers, n_reach = find_positions(m, here, field, rules,
                                                      resolution=context.resolution,
                                                      snap_distance=snap)
    headings = even_headings(n_headings)
    if cache is not None:
        cache.update(m, context.resolution)
    scored, n_scored = score_positions(m, raw, headings, context, tabu=tabu, cache=cache,
                                       shadow=shadow)
    return CandidateSet(keep_best(scored, n_keep), headings, field, found, n_scored,
                        n_frontiers, n_reach)
