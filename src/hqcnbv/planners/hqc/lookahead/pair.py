"""The pair cost of the ``lookahead`` formulation on every code of two registers,
``J(x1, x2) = -E(x1) - gamma E(x2 | x1) + lambda_m (M(x1) + M(x1 -> x2))
+ lambda_s (S(x1) + S(x2))``, ``x_r`` a (position, heading) code of register ``r`` over the
objective formulation's kept candidates (:func:`build_pair_cost`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.hqc.objective.candidates import Position
from hqcnbv.planners.hqc.objective.cost import CostWeights, code_maps, wedge_cells
from hqcnbv.planners.paths import distances_between
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.sensor.camera import Camera

__all__ = ["view_matrix", "conditional_gains", "pair_distances",
           "PairCost", "build_pair_cost"]



def view_matrix(cells: Sequence[tuple[NDArray[np.intp], NDArray[np.intp]]],
                positions: Sequence[Position], headings: NDArray[np.float64], camera: Camera,
                resolution: float, *, n_positions: int) -> NDArray[np.float32]:
    """``A``, shape ``(n_positions * H, C)``: row ``p * H + h`` the cells view ``(p, h)`` sees
    (0/1), over the union of the positions' 360-degree visible unknown cells ``cells[p]``
    (``(rows, cols)``); rows of tabu viewpoints (gain 0) and unused positions are 0."""
    n_h = headings.size
    keys = [r.astype(np.int64) * 1_000_003 + c for r, c in cells]
    union = np.unique(np.concatenate(keys)) if keys else np.zeros(0, dtype=np.int64)
    a = np.zeros((n_positions * n_h, union.size), dtype=np.float32)
    for i, ((rows, cols), p) in enumerate(zip(cells, positions, strict=True)):
        if rows.size == 0:
            continue
        dx = np.asarray((cols + 0.5) * resolution - p.x, dtype=np.float64)
        dy = np.asarray((rows + 0.5) * resolution - p.y, dtype=np.float64)
        member = camera.in_fov(dx, dy, headings)
        member &= (p.gains > 0)[:, None]
        a[i * n_h:(i + 1) * n_h, np.searchsorted(union, keys[i])] = member
    return a


def conditional_gains(a: NDArray[np.float32]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``(gain, cond)``: ``gain[v] = |V(v)|``, ``cond[v1, v2] = |V(v2) \\ V(v1)|``, from one
    product ``A A^T``.

    Notes
    -----
    ``|V(x2) \\ V(x1)| = |V(x2)| - (A A^T)[x1, x2]`` over all views at once, exact in float32
    (counts stay below ``2**24``).
    """
    overlap = np.rint(a @ a.T).astype(np.int64)
    gain = np.diag(overlap).copy()
    return gain, gain[None, :] - overlap


def pair_distances(m: NDArray[np.int8], positions: Sequence[Position],
                   motion: MotionModel) -> NDArray[np.float64]:
    """``D[i, j]``: shortest-path length [units] from position ``i`` to position ``j``'s cell
    through traversable cells (``inf`` if unreachable, 0 on the diagonal), from one grid
    graph (:func:`hqcnbv.planners.paths.distances_between`)."""
    n = len(positions)
    fields = distances_between(m, [(p.x, p.y) for p in positions], motion)
    d = np.zeros((n, n))
    for i in range(n):
        for j, q in enumerate(positions):
            if j != i:
                d[i, j] = fields[i][q.cell]
    return d


@dataclass(frozen=True, eq=False)
class PairCost:
    """``J`` and its terms on every pair code (as the objective formulation's ``CostTable``).

    Attributes
    ----------
    diagonal : DiagonalCost
        ``J`` per pair code, shape ``(2**(n1 + n2),)``.
    matrix : ndarray, shape (2**n1, 2**n2)
        ``J`` by local codes ``(c1, c2)``; ``j[c1 + (c2 << n1)] = matrix[c1, c2]``.
    gain, cond : ndarray of int64
        ``|V(v)|`` per view and ``|V(v2) \\ V(v1)|`` per view pair [cells].
    start, between : ndarray of float
        Path lengths from the robot per position and between positions [units].
    safety : ndarray of float
        ``S`` per position.
    position, heading : ndarray of int
        A register's local code -> position (index into the positions given; ``n_positions``
        for an unused code) and heading (index into the headings of the view matrix).
    n_positions, register_bits, n_headings : int
        Kept positions; qubits per register; headings per position in the view matrix.
    gain_scale, path_scale, gamma : float
    weights : CostWeights
    """

    diagonal: DiagonalCost
    matrix: NDArray[np.float64]
    gain: NDArray[np.int64]
    cond: NDArray[np.int64]
    start: NDArray[np.float64]
    between: NDArray[np.float64]
    safety: NDArray[np.float64]
    position: NDArray[np.intp]
    heading: NDArray[np.intp]
    n_positions: int
    register_bits: int
    n_headings: int
    gain_scale: float
    path_scale: float
    gamma: float
    weights: CostWeights

    @property
    def j(self) -> NDArray[np.float64]:
        """``J`` per pair code (read-only)."""
        return self.diagonal.values

    def split(self, code: int) -> tuple[int, int]:
        """Local codes ``(c1, c2)`` of pair code ``code``."""
        mask = (1 << self.register_bits) - 1
        return int(code) & mask, int(code) >> self.register_bits

    def used(self, local: int) -> bool:
        return int(self.position[local]) < self.n_positions

    def used_codes(self) -> NDArray[np.intp]:
        """Pair codes whose two registers both name a kept position (the random controls
        draw over these)."""
        ok = self.position < self.n_positions
        return np.flatnonzero((ok[:, None] & ok[None, :]).ravel(order="F"))

    def view(self, local: int) -> int:
        return int(self.position[local]) * self.n_headings + int(self.heading[local])

    def terms(self, code: int) -> dict[str, Any]:
        """The normalised terms and ``J`` of one pair code."""
        c1, c2 = self.split(code)
        out: dict[str, Any] = {"code": int(code), "bitstring": self.diagonal.bitstring(code),
                               "J": float(self.j[int(code)]),
                               "rank": self.diagonal.rank(code)}
        for name, c in (("x1", c1), ("x2", c2)):
            out[name] = {"position": int(self.position[c]), "heading": int(self.heading[c]),
                         "used": self.used(c)}
        if self.used(c1) and self.used(c2):
            v1, v2 = self.view(c1), self.view(c2)
            p1, p2 = int(self.position[c1]), int(self.position[c2])
            out.update(E1=float(self.gain[v1]) / self.gain_scale,
                       E2_given_1=float(self.cond[v1, v2]) / self.gain_scale,
                       M1=float(self.start[p1]) / self.path_scale,
                       M12=float(self.between[p1, p2]) / self.path_scale,
                       S1=float(self.safety[p1]), S2=float(self.safety[p2]))
        return out


def build_pair_cost(positions: Sequence[Position], views: NDArray[np.float32],
                    between: NDArray[np.float64], weights: CostWeights, *, gamma: float,
                    position_bits: int, heading_bits: int, camera: Camera,
                    resolution: float,
                    codes: tuple[NDArray[np.intp], NDArray[np.intp]] | None = None,
                    n_headings: int | None = None) -> PairCost:
    """``J`` on all ``2**(2 (position_bits + heading_bits))`` pair codes.

    Parameters
    ----------
    positions : sequence of Position
        Position code ``i`` is ``positions[i]`` (at most ``2**position_bits``, or any number
        with ``codes``).
    views : ndarray
        :func:`view_matrix` of the positions (``n_positions`` at least ``len(positions)``,
        or ``len(positions) + 1`` with ``codes``).
    between : ndarray
        :func:`pair_distances` of the positions [units].
    weights : CostWeights
    gamma : float
        Weight of the second view's new cells.
    position_bits, heading_bits : int
        One register's code.
    camera : Camera
    resolution : float
    codes : (ndarray, ndarray), optional
        Position (``len(positions)``: unused) and heading index of every local code; default
        the grid of :func:`~hqcnbv.planners.hqc.objective.cost.code_maps`.
    n_headings : int, optional
        Headings per position in ``views`` (default ``2**heading_bits``).

    Notes
    -----
    - ``E(x) = gain(x) / gain_scale`` and ``S``, ``M(x1) = distance(x1) / path_scale``,
      ``gain_scale`` and ``path_scale``: exactly the objective formulation's terms
      (:func:`~hqcnbv.planners.hqc.objective.cost.build_cost`).
    - ``E(x2 | x1) = |V(x2) \\ V(x1)| / gain_scale`` (:func:`conditional_gains`), ``V(x)`` the
      unknown cells view ``x`` sees through the current map
      (:meth:`~hqcnbv.sensor.camera.Camera.in_fov` applied to the position's 360-degree visible
      unknown cells; empty for a tabu viewpoint).
      The second view is scored on the current map: what ``x1`` will reveal (and may then
      occlude) is unknown at planning time, the same optimistic model as the gains.
    - ``M(x1 -> x2) = D[p1, p2] / path_scale`` (:func:`pair_distances`).
    - Penalties as in the objective formulation, over the pair codes: ``J_high``/``J_low`` the
      extremes over the informative pairs (``gain(x1) > 0`` and ``x2`` reachable from ``x1``),
      ``span = J_high - J_low`` (1 when 0); uninformative pairs get ``J_high + penalty span``,
      pairs naming an unused position in either register ``J_high + 2 penalty span``.
    - Index ``k`` of the ``2**(n1 + n2)`` vector: register 1 on qubits ``0 .. n1 - 1``,
      register 2 on ``n1 ..``; within a register the objective formulation's code order
      (:func:`~hqcnbv.planners.hqc.objective.cost.code_maps`).
    """
    n = len(positions)
    n_h = (1 << heading_bits) if n_headings is None else int(n_headings)
    n_pos = (1 << position_bits) if codes is None else n + 1
    if n > n_pos:
        raise ValueError(f"{n} positions do not fit {position_bits} bits")
    gain, cond = conditional_gains(views)
    start = np.zeros(n_pos)
    safety = np.zeros(n_pos)
    dist = np.full((n_pos, n_pos), np.inf)
    for i, p in enumerate(positions):
        start[i] = p.distance
        safety[i] = max(0.0, 1.0 - p.clearance / weights.safe_distance)
    dist[:n, :n] = between
    gain_scale = (float(max(int(gain.max(initial=0)), 1)) if weights.gain_norm == "max"
                  else wedge_cells(camera, resolution))
    ps = float(weights.path_scale)
    pos, head = code_maps(position_bits, heading_bits) if codes is None else codes
    v = pos * n_h + head  # a local code's view index
    p1, p2 = pos[:, None], pos[None, :]
    jm = (-gain[v][:, None] / gain_scale - gamma * cond[v][:, v] / gain_scale
          + weights.lambda_m * (start[p1] + np.where(np.isfinite(dist[p1, p2]),
                                                     dist[p1, p2], 0.0)) / ps
          + weights.lambda_s * (safety[p1] + safety[p2]))
    used = (pos < n)[:, None] & (pos < n)[None, :]
    good = used & (gain[v] > 0)[:, None] & np.isfinite(dist[p1, p2])
    high = float(jm[good].max()) if good.any() else 0.0
    low = float(jm[good].min()) if good.any() else 0.0
    step = weights.penalty * (high - low if high > low else 1.0)
    jm = np.where(good, jm, np.where(used, high + step, high + 2.0 * step))
    j = np.ascontiguousarray(jm.ravel(order="F"), dtype=np.float64)
    return PairCost(diagonal=DiagonalCost(j), matrix=jm, gain=gain, cond=cond, start=start,
                    between=dist,
                    safety=safety, position=pos, heading=head, n_positions=n,
                    register_bits=position_bits + heading_bits, n_headings=n_h,
                    gain_scale=gain_scale,
                    path_scale=ps, gamma=float(gamma), weights=weights)
