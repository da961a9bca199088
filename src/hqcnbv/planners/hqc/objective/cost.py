"""The paper's eq. 1 per code, ``J(x) = -E(x) + lambda_m M(x) + lambda_s S(x)``, on every basis
state of the ``position_bits + heading_bits`` qubits (:func:`build_cost`), with the code of
every basis-state index (:func:`code_maps`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.hqc.objective.candidates import Position
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.encoding import bits_of_index, group_value, index_of_bits
from hqcnbv.sensor.camera import Camera

__all__ = ["GAIN_NORMS", "code_maps", "code_of", "CostWeights", "CostTable",
           "build_cost", "wedge_cells"]

GAIN_NORMS: tuple[str, ...] = ("max", "wedge")


@lru_cache(maxsize=8)
def code_maps(position_bits: int, heading_bits: int
              ) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Position and heading code of every basis-state index, ``(2**n,)`` each (read-only):
    the :func:`~hqcnbv.quantum.encoding.group_value` of qubits ``0 .. position_bits - 1``
    and of the rest.

    Notes
    -----
    Qubits ``0 .. position_bits - 1`` hold the position code, qubits ``position_bits ..`` the
    heading code, the first qubit of each group its most significant bit (the convention of
    :mod:`hqcnbv.quantum.encoding`; with the paper's 10 qubits the position bits are the ansatz
    groups dir, dist, adj and the heading bits the orient group). Index ``k`` of every vector
    here has qubit ``i`` in bit ``i`` of ``k`` (Qiskit's order).
    """
    n = position_bits + heading_bits
    pos_q, head_q = tuple(range(position_bits)), tuple(range(position_bits, n))
    bits = [bits_of_index(k, n) for k in range(1 << n)]
    pos = np.array([group_value(b, pos_q) for b in bits], dtype=np.intp)
    head = np.array([group_value(b, head_q) for b in bits], dtype=np.intp)
    pos.setflags(write=False)
    head.setflags(write=False)
    return pos, head


def code_of(position: int, heading: int, position_bits: int, heading_bits: int) -> int:
    """Basis-state index of position code ``position`` and heading code ``heading`` (the
    inverse of :func:`code_maps`)."""
    msb_first = (*bits_of_index(position, position_bits)[::-1],
                 *bits_of_index(heading, heading_bits)[::-1])
    return index_of_bits(msb_first)


@dataclass(frozen=True)
class CostWeights:
    """The weights and normalisations of ``J`` (see :func:`build_cost`)."""

    lambda_m: float
    lambda_s: float
    gain_norm: str
    path_scale: float
    safe_distance: float
    penalty: float


@dataclass(frozen=True, eq=False)
class CostTable:
    """``J`` and its terms on every code.

    Attributes
    ----------
    diagonal : DiagonalCost
        ``J`` per basis-state index (its argmin, ranks and bitstrings serve the solvers).
    gain : ndarray of int64
        ``gains[h]`` of the code's position [cells] (0 for unused codes).
    path : ndarray of float
        The code's shortest-path length [units] (0 for unused codes).
    safety : ndarray of float
        ``S`` in ``[0, 1]`` (0 for unused codes).
    used : ndarray of bool
        The code names a kept position.
    position, heading : ndarray of int
        Position and heading code of every index.
    gain_scale, path_scale : float
        The normalisations [cells], [units].
    high, low : float
        ``J_high`` and ``J_low``, the largest and smallest ``J`` of the informative codes.
    weights : CostWeights
    """

    diagonal: DiagonalCost
    gain: NDArray[np.int64]
    path: NDArray[np.float64]
    safety: NDArray[np.float64]
    used: NDArray[np.bool_]
    position: NDArray[np.intp]
    heading: NDArray[np.intp]
    gain_scale: float
    path_scale: float
    high: float
    low: float
    weights: CostWeights

    @property
    def j(self) -> NDArray[np.float64]:
        """``J`` per basis-state index (read-only)."""
        return self.diagonal.values

    def used_codes(self) -> NDArray[np.intp]:
        """The codes that name a kept candidate (the random controls draw over these)."""
        return np.flatnonzero(self.used)

    @property
    def informative(self) -> NDArray[np.bool_]:
        """Codes with a positive gain."""
        return self.gain > 0

    def terms(self, code: int) -> dict[str, Any]:
        """The normalised terms and ``J`` of one code."""
        c = int(code)
        w = self.weights
        return {"code": c, "bitstring": self.diagonal.bitstring(c),
                "position": int(self.position[c]),
                "heading": int(self.heading[c]), "J": float(self.j[c]),
                "E": float(self.gain[c]) / self.gain_scale,
                "M": float(self.path[c]) / self.path_scale, "S": float(self.safety[c]),
                "gain": int(self.gain[c]), "distance": float(self.path[c]),
                "lambda_m": w.lambda_m, "lambda_s": w.lambda_s, "used": bool(self.used[c]),
                "rank": self.diagonal.rank(c)}


def wedge_cells(camera: Camera, resolution: float) -> float:
    """Cells of a full camera wedge, ``(fov / 2) range**2 / res**2``."""
    return 0.5 * min(camera.fov, 2.0 * math.pi) * camera.range ** 2 / resolution ** 2


def build_cost(positions: tuple[Position, ...], weights: CostWeights, *, position_bits: int,
               heading_bits: int, camera: Camera, resolution: float) -> CostTable:
    """``J`` on all ``2**(position_bits + heading_bits)`` codes.

    Parameters
    ----------
    positions : tuple of Position
        Position code ``i`` is ``positions[i]``; each with ``2**heading_bits`` gains.
    weights : CostWeights
    position_bits, heading_bits : int
    camera : Camera
        For ``gain_norm="wedge"``.
    resolution : float
        Cell size [units/cell].

    Notes
    -----
    For position ``p`` (:class:`~hqcnbv.planners.hqc.objective.candidates.Position`) and
    heading ``h``:

    - ``E = gains[h] / gain_scale``: unknown cells seen through the known map, over
      ``gain_scale`` = the largest gain of this step's codes (``gain_norm="max"``, so the best
      view has ``E = 1``) or the cells of a full camera wedge (``gain_norm="wedge"``, an
      absolute scale, :func:`wedge_cells`);
    - ``M = distance / path_scale``: the shortest path's length through the traversable cells
      (the baselines' :class:`~hqcnbv.planners.paths.DistanceField`, as ``greedy`` scores it)
      over ``path_scale`` [units] (default: the camera range); the executed polyline is that
      path string-pulled (:func:`~hqcnbv.planners.paths.shortest_path`), never longer;
    - ``S = max(0, 1 - clearance / safe_distance)``: 0 at least ``safe_distance`` [units] from
      every known-occupied cell centre and from the area border, rising linearly to 1 on them.

    Codes whose view sees nothing (``gains[h] = 0``) get ``J_high + penalty * span`` and codes
    that name no position (fewer positions than ``2**position_bits``) ``J_high + 2 penalty *
    span``, with ``J_high`` and ``J_low`` the largest and smallest ``J`` of the informative
    codes and ``span = J_high - J_low`` (1 when it is 0): every informative code is below every
    uninformative one, every real code below every unused one, and the penalties scale with
    the informative codes' spread.

    The circuit minimises the same costs affinely rescaled to ``[0, 1]``,
    ``(J - min J) / (max J - min J)`` (:meth:`~hqcnbv.quantum.diagonal.DiagonalCost.unit`):
    the order of the codes, the argmin and every CVaR tail are unchanged, and the optimizer
    sees one scale at every step whatever the map's gains are.
    """
    n_pos = 1 << position_bits
    n_head = 1 << heading_bits
    if len(positions) > n_pos:
        raise ValueError(f"{len(positions)} positions do not fit {position_bits} bits")
    pos, head = code_maps(position_bits, heading_bits)
    gains = np.zeros((n_pos, n_head), dtype=np.int64)
    path = np.zeros(n_pos)
    safety = np.zeros(n_pos)
    for i, p in enumerate(positions):
        if p.gains.size != n_head:
            raise ValueError(f"position {i} has {p.gains.size} gains, need {n_head}")
        gains[i] = p.gains
        path[i] = p.distance
        safety[i] = max(0.0, 1.0 - p.clearance / weights.safe_distance)
    used_pos = np.arange(n_pos) < len(positions)
    g = gains[pos, head]
    used = used_pos[pos]
    gain_scale = (float(max(int(gains.max(initial=0)), 1)) if weights.gain_norm == "max"
                  else wedge_cells(camera, resolution))
    path_scale = float(weights.path_scale)
    j = (-g / gain_scale + weights.lambda_m * path[pos] / path_scale
         + weights.lambda_s * safety[pos])
    good = g > 0
    high = float(j[good].max()) if good.any() else 0.0
    low = float(j[good].min()) if good.any() else 0.0
    step = weights.penalty * (high - low if high > low else 1.0)
    j = np.where(good, j, np.where(used, high + step, high + 2.0 * step))
    return CostTable(diagonal=DiagonalCost(np.asarray(j, dtype=np.float64)),
                     gain=np.where(used, g, 0),
                     path=np.where(used, path[pos], 0.0),
                     safety=np.where(used, safety[pos], 0.0), used=used, position=pos,
                     heading=head, gain_scale=gain_scale, path_scale=path_scale, high=high,
                     low=low, weights=weights)
