"""Local refinement: one viewpoint per cluster at the head of the tour, chosen jointly as FUEL's
local stage does, by the cheapest path through a layered graph of their candidates.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from hqcnbv.planners.tour.costs import turn

__all__ = ["Candidate", "refine"]


@dataclass(frozen=True)
class Candidate:
    """A viewpoint: a cell, a heading and its predicted gain.

    Attributes
    ----------
    cell : tuple of int
        ``(row, col)``; the robot stands on its centre.
    heading : int
        Index of the heading among the planner's evenly spaced headings.
    theta : float
        The heading [rad].
    gain : int
        Predicted visible unknown cells.
    """

    cell: tuple[int, int]
    heading: int
    theta: float
    gain: int


def refine(layers: Sequence[Sequence[Candidate]], closing: Candidate | None, *,
           from_robot: Callable[[Candidate], float], robot_theta: float,
           between: Callable[[Candidate, Candidate], float], turn_weight: float,
           gain_weight: float) -> tuple[list[int], float]:
    """The cheapest choice of one candidate per layer.

    Parameters
    ----------
    layers : sequence of sequences of Candidate
        The candidates of the first clusters of the tour, in tour order (none empty).
    closing : Candidate, optional
        The tour's next viewpoint after the last layer.
    from_robot : callable
        Path distance from the robot to a candidate [units].
    robot_theta : float
        The robot's heading [rad].
    between : callable
        Path distance between two candidates [units].
    turn_weight, gain_weight : float
        Edge weights (Notes).

    Returns
    -------
    choice : list of int
        The chosen candidate's index in each layer.
    cost : float
        The path's cost [units].

    Notes
    -----
    The candidates of the first clusters of the global tour form a layered graph (layer ``l``: the
    candidates of the ``l``-th cluster), closed by the tour's next viewpoint when there is one; the
    cheapest path through it, from the robot, chooses one viewpoint per layer, and the first is
    executed.

    Edge ``a -> b`` costs ``d(a, b) + turn_weight * |wrap(theta_b - theta_a)| - gain_weight *
    gain_b`` (``gain_b`` 0 for the closing viewpoint), with ``d`` the path length of
    :mod:`hqcnbv.planners.tour.costs` (from the robot: its own distance field). The graph is a
    DAG, so the shortest path is a dynamic programme over the layers, exact; ties go to the
    earlier candidate.
    """
    cost = [from_robot(c) + turn_weight * turn(robot_theta, c.theta) - gain_weight * c.gain
            for c in layers[0]]
    back: list[list[int]] = []
    for prev, layer in zip(layers[:-1], layers[1:], strict=True):
        nxt: list[float] = []
        arg: list[int] = []
        for b in layer:
            best, at = math.inf, 0
            for i, a in enumerate(prev):
                v = cost[i] + between(a, b) + turn_weight * turn(a.theta, b.theta)
                if v < best:
                    best, at = v, i
            nxt.append(best - gain_weight * b.gain)
            arg.append(at)
        cost, back = nxt, [*back, arg]
    if closing is not None:
        last = layers[-1]
        cost = [cost[i] + between(a, closing) + turn_weight * turn(a.theta, closing.theta)
                for i, a in enumerate(last)]
    end = min(range(len(cost)), key=lambda i: (cost[i], i))
    total = cost[end]
    choice = [end]
    for arg in reversed(back):
        choice.append(arg[choice[-1]])
    choice.reverse()
    return choice, float(total)
