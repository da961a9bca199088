"""The team cost without its table: ``J`` as terms on one or two registers
(:func:`phase_terms`), its mean and spread (:func:`team_moments`), QAOA's cost layer as one
diagonal gate per term (:func:`team_qaoa`) and ``J`` of sampled outcomes
(:class:`TeamOutcomeCost`), for Aer's MPS method and the device compilation."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from qiskit.circuit import QuantumCircuit

from hqcnbv.foundation.validation import check_int, check_positive
from hqcnbv.planners.team.cost import TeamCost, index_assignment

__all__ = ["phase_terms", "team_moments", "TeamQAOA", "team_qaoa", "TeamOutcomeCost"]


def phase_terms(cost: TeamCost) -> tuple[tuple[tuple[int, ...], NDArray[np.float64]], ...]:
    """``J`` as a sum of terms on one or two registers: ``((robots, values), ..)`` with
    ``J(x) = sum_t values_t[k_t(x)]`` exactly.

    Notes
    -----
    One term per robot pair of ``w`` (pairs named twice summed), each robot's ``u_i`` added
    to the first pair holding it; a robot in no pair (``K = 1``) is a term of its own. A
    pair term's index is ``k = x_i + 2^b x_j`` (robot ``i < j`` in the low bits), a single
    robot's ``k = x_i``: the basis-state order of the registers' qubits ``i b .. i b + b - 1``
    then ``j b .. j b + b - 1`` (Qiskit's little-endian order, as
    :meth:`~hqcnbv.planners.team.cost.TeamCost.diagonal`).
    """
    pair_w: dict[tuple[int, int], NDArray[np.float64]] = {}
    for pair, wp in zip(cost.pairs, cost.w, strict=True):
        pair_w[pair] = pair_w.get(pair, 0.0) + wp
    owned: set[int] = set()
    out: list[tuple[tuple[int, ...], NDArray[np.float64]]] = []
    for (i, j), wp in pair_w.items():
        f = np.array(wp, dtype=np.float64)
        for r, shape in ((i, (-1, 1)), (j, (1, -1))):
            if r not in owned:
                f = f + cost.u[r].reshape(shape)
                owned.add(r)
        out.append(((i, j), np.ascontiguousarray(f.T).reshape(-1)))
    for r in range(cost.n_robots):
        if r not in owned:
            out.append(((r,), np.array(cost.u[r], dtype=np.float64)))
    return tuple(out)


def team_moments(cost: TeamCost) -> tuple[float, float]:
    """The mean and standard deviation of ``J`` over all ``2^(K b)`` assignments (the joint
    table's ``mean`` and ``std``) from ``u`` and ``w``, without the table.

    Notes
    -----
    The ANOVA decomposition of ``J`` under uniform independent codes: every pair term ``w``
    splits into its mean, its row and column effects (added to the robots' main effects) and
    the doubly centred rest; the parts are orthogonal, so the variance is the sum of the main
    effects' and the rests' mean squares.
    """
    main = [np.array(ui, dtype=np.float64) - float(np.mean(ui)) for ui in cost.u]
    mean = float(sum(float(np.mean(ui)) for ui in cost.u))
    pair_w: dict[tuple[int, int], NDArray[np.float64]] = {}
    for pair, wp in zip(cost.pairs, cost.w, strict=True):
        pair_w[pair] = pair_w.get(pair, 0.0) + wp
    var = 0.0
    for (i, j), wp in pair_w.items():
        m = float(wp.mean())
        rows, cols = wp.mean(axis=1) - m, wp.mean(axis=0) - m
        mean += m
        main[i] = main[i] + rows
        main[j] = main[j] + cols
        var += float(np.mean((wp - m - rows[:, None] - cols[None, :]) ** 2))
    var += sum(float(np.mean(a * a)) for a in main)
    return mean, math.sqrt(max(var, 0.0))


@dataclass(frozen=True, eq=False)
class TeamQAOA:
    r"""QAOA on the team cost without its table: the cost layer ``exp(-i gamma tilde J)`` as
    one diagonal gate per term of :func:`phase_terms` (on ``b`` or ``2 b`` qubits), the mixer
    ``R_x(2 beta)`` on every qubit (:func:`team_qaoa`).

    Attributes
    ----------
    n_robots, bits, layers : int
        ``K``, ``b`` and ``p``.
    terms : tuple of (tuple of int, ndarray)
        The robots of each term and its phase values ``(f_t - mean f_t) / std J``.

    Notes
    -----
    ``tilde J = (J - mean J) / std J`` (:func:`team_moments`), the normalised cost of
    :func:`~hqcnbv.quantum.qaoa.build_qaoa`, so the state of parameters
    ``(gamma_1, beta_1, .., gamma_p, beta_p)`` is the statevector engine's QAOA state of the
    same parameters: the terms' means add up to ``mean J``, so their centred phases multiply
    to exactly ``exp(-i gamma tilde J)``. ``bind`` builds the circuit of one parameter set
    (the gates' entries are numbers: Qiskit's ``DiagonalGate`` takes no parameter), which
    Aer's MPS method applies as ``diagonal`` instructions.
    """

    n_robots: int
    bits: int
    layers: int
    terms: tuple[tuple[tuple[int, ...], NDArray[np.float64]], ...]

    variant = "QAOA"

    @property
    def n_qubits(self) -> int:
        return self.n_robots * self.bits

    @property
    def n_params(self) -> int:
        return 2 * self.layers

    def qubits_of(self, robots: tuple[int, ...]) -> list[int]:
        """The qubits of ``robots``' registers, in order."""
        return [r * self.bits + q for r in robots for q in range(self.bits)]

    def bind(self, theta: NDArray[np.float64]) -> QuantumCircuit:
        """The circuit of ``theta = (gamma_1, beta_1, ..)`` (no measurement)."""
        from qiskit.circuit.library import DiagonalGate

        t = np.asarray(theta, dtype=np.float64)
        qc = QuantumCircuit(self.n_qubits, name=f"team-QAOA-p{self.layers}")
        qc.h(range(self.n_qubits))
        for layer in range(self.layers):
            gamma, beta = float(t[2 * layer]), float(t[2 * layer + 1])
            for robots, phase in self.terms:
                qc.append(DiagonalGate(list(np.exp(-1j * gamma * phase))),
                          self.qubits_of(robots))
            for q in range(self.n_qubits):
                qc.rx(2.0 * beta, q)
        return qc


def team_qaoa(cost: TeamCost, layers: int) -> TeamQAOA:
    """The :class:`TeamQAOA` of ``cost`` with ``p = layers``."""
    check_int(layers, "layers", minimum=1)
    _, std = team_moments(cost)
    scale = std if std > 0 else 1.0
    terms = tuple((robots, (f - float(f.mean())) / scale) for robots, f in phase_terms(cost))
    return TeamQAOA(cost.n_robots, cost.bits, layers, terms)


class TeamOutcomeCost:
    """``(J - offset) / scale`` of sampled basis-state indices, ``J`` computed from ``u`` and
    ``w`` per outcome (:meth:`~hqcnbv.planners.team.cost.TeamCost.evaluate`; an
    :class:`~hqcnbv.quantum.engines.aer_mps.OutcomeCost`).

    Parameters
    ----------
    cost : TeamCost
    offset, scale : float
        [cost units]; ``scale > 0``.
    """

    def __init__(self, cost: TeamCost, offset: float, scale: float) -> None:
        check_positive(scale, "scale")
        self.team = cost
        self.offset = float(offset)
        self.scale = float(scale)
        self.n_qubits = cost.n_qubits

    def of_outcomes(self, outcomes: NDArray[np.int64]) -> NDArray[np.float64]:
        o = np.asarray(outcomes, dtype=np.int64)
        a = index_assignment(o.reshape(-1), self.team.n_robots, self.team.bits)
        j = np.asarray(self.team.evaluate(a), dtype=np.float64)
        return ((j - self.offset) / self.scale).reshape(o.shape)
