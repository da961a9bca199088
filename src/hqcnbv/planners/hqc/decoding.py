"""DecodeParameters(q, v_t, M) of the ``hqc`` planner: from the measured bitstring to a view,
by the fixed decode tables (:func:`decode`, the move optionally clipped to where the robot can
validly go in ``M`` by :func:`clip_move`) or map-ranked (:func:`ranked_move`, the default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.planners.hqc.decode_tables import DIRECTION_ANGLES, DIRECTIONS, DecodeTables
from hqcnbv.planners.hqc.moves import Candidate, reachable_point
from hqcnbv.quantum.encoding import QubitLayout, bits_of, group_value
from hqcnbv.world.pose import Pose, wrap_angle

__all__ = ["Decoded", "decode", "move_code_order", "ranked_move", "clip_move"]


@dataclass(frozen=True)
class Decoded:
    """A decoded measurement outcome.

    Attributes
    ----------
    bitstring : str
        The Qiskit bitstring decoded.
    direction : int
        Main direction value (index into :data:`DIRECTIONS`).
    direction_name : str
        ``"E"``, ``"N"``, ``"W"`` or ``"S"``.
    distance_index, adjust_index, orient_index : int
        Group values.
    step : float
        Step length [units].
    offset : float
        Angular offset added to the main direction [rad].
    move_angle : float
        ``direction angle + offset``, wrapped [rad].
    heading : float
        New absolute camera heading [rad].
    target : Pose
        ``(x + step*cos(move_angle), y + step*sin(move_angle), heading)``.
    """

    bitstring: str
    direction: int
    direction_name: str
    distance_index: int
    adjust_index: int
    orient_index: int
    step: float
    offset: float
    move_angle: float
    heading: float
    target: Pose

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "bitstring": self.bitstring, "direction": self.direction,
            "direction_name": self.direction_name, "distance_index": self.distance_index,
            "adjust_index": self.adjust_index, "orient_index": self.orient_index,
            "step": self.step, "offset": self.offset, "move_angle": self.move_angle,
            "heading": self.heading, "target": list(self.target),
        }


def decode(bitstring: str, pose: Pose, *, layout: QubitLayout | None = None,
           tables: DecodeTables | None = None) -> Decoded:
    """Decode a measured bitstring into the next viewpoint.

    Parameters
    ----------
    bitstring : str
        Qiskit bitstring (qubit 0 rightmost) of ``layout.n_qubits`` characters.
    pose : Pose
        The current pose ``(x [units], y [units], theta [rad])``.
    layout : QubitLayout, optional
        Default ``QubitLayout()`` (10 qubits).
    tables : DecodeTables, optional
        Default ``DecodeTables()`` (the planner passes its own).

    Returns
    -------
    Decoded
        The decoded move; ``target`` may be invalid (the caller validates it).

    Notes
    -----
    The move is ``target = pose + step * (cos, sin)(direction_angle + offset)`` and the new
    camera heading is the absolute table heading of the orientation value. The main direction
    is read from ``(q0, q1)`` as the value ``2*q0 + q1``: ``(0,0) = E``, ``(0,1) = N``,
    ``(1,0) = W``, ``(1,1) = S``; qubit 0 set means W or S and qubit 1 set means N or S. This
    follows the signs of the paper's ``H_dir``: with ``alpha_Z1 = lambda_dir *
    tanh(e_W + e_S - e_E - e_N)`` a positive coefficient (W/S more unexplored) lowers the energy
    of ``Z_0 = -1``, i.e. of qubit 0 = 1; likewise ``alpha_Z2`` and qubit 1 for N/S.
    """
    layout = layout or QubitLayout()
    tables = tables or DecodeTables()
    bits = bits_of(bitstring, layout)
    d = group_value(bits, layout.dir)
    k_dist = group_value(bits, layout.dist)
    k_adj = group_value(bits, layout.adj)
    k_or = group_value(bits, layout.orient)
    step = tables.step_table(layout)[k_dist]
    offset = tables.offset_table(layout)[k_adj]
    heading = tables.heading_table(layout)[k_or]
    move = wrap_angle(DIRECTION_ANGLES[d] + offset)
    x, y, _ = pose
    target = Pose(float(x + step * math.cos(move)), float(y + step * math.sin(move)), heading)
    return Decoded(bitstring=bitstring, direction=d, direction_name=DIRECTIONS[d],
                   distance_index=k_dist, adjust_index=k_adj, orient_index=k_or, step=step,
                   offset=offset, move_angle=move, heading=heading, target=target)


def move_code_order(h: SparsePauliOp, layout: QubitLayout) -> list[int]:
    """Move codes ``a * n_dist + s`` (adjustment value ``a``, distance value ``s``) sorted by
    their energy under the Z terms of ``h`` on the distance and adjustment qubits (cheapest
    first; ties by code)."""
    n_dist, n_adj = 1 << len(layout.dist), 1 << len(layout.adj)
    n = layout.n_qubits
    qubits = set(layout.dist) | set(layout.adj)
    terms = []
    for label, coeff in zip(h.paulis.to_labels(), h.coeffs, strict=True):
        on = [q for q in range(n) if label[n - 1 - q] != "I"]
        if on and set(on) <= qubits and all(label[n - 1 - q] == "Z" for q in on):
            terms.append((on, float(np.real(coeff))))

    def energy(code: int) -> float:
        a, s = divmod(code, n_dist)
        bits: dict[int, int] = {}
        for i, q in enumerate(layout.dist):
            bits[q] = (s >> (len(layout.dist) - 1 - i)) & 1
        for i, q in enumerate(layout.adj):
            bits[q] = (a >> (len(layout.adj) - 1 - i)) & 1
        return sum(c * math.prod(1 - 2 * bits[q] for q in on) for on, c in terms)

    return sorted(range(n_dist * n_adj), key=lambda code: (energy(code), code))


def ranked_move(dec: Decoded, candidates: tuple[Candidate, ...], order: list[int],
                layout: QubitLayout) -> tuple[Pose, dict[str, Any]]:
    """Map-ranked DecodeParameters: the measured move code's rank in ``order``
    (:func:`move_code_order`) picks the move of the same rank, by view gain (ties by index),
    among the decoded direction's candidates; the heading is the decoded one.

    Notes
    -----
    The code that ``H_dist + H_adj`` makes cheapest decodes to the best move, the next
    cheapest to the second best, and so on. The candidates are already reachable points, so
    nothing is clipped.

    Returns
    -------
    target : Pose
        The chosen candidate's position with the decoded heading.
    info : dict
        ``code``, ``rank``, ``candidate`` (index in the direction's block), ``gain`` and
        ``best_heading`` of the chosen candidate.
    """
    n_per = len(candidates) // 4
    code = dec.adjust_index * (1 << len(layout.dist)) + dec.distance_index
    rank = order.index(code)
    block = candidates[dec.direction * n_per:(dec.direction + 1) * n_per]
    j = sorted(range(n_per), key=lambda i: (-block[i][2], i))[rank]
    x, y, gain, best_heading = block[j]
    info = {"code": code, "rank": rank, "candidate": j, "gain": gain,
            "best_heading": best_heading}
    return Pose(float(x), float(y), dec.heading), info


def clip_move(m: NDArray[np.int8], pose: Pose, target: Pose, motion: Any, *,
              margin: float) -> tuple[Pose, bool]:
    """Shorten a decoded move to the point the robot can validly reach along it in ``M``,
    backed off by ``margin`` [units] (:func:`~hqcnbv.planners.hqc.moves.reachable_point`);
    also whether it was shortened."""
    end = reachable_point(m, pose, (target.x, target.y), motion, margin=margin)
    if end == (target.x, target.y):
        return target, False
    return Pose(float(end[0]), float(end[1]), target.theta), True
