"""The open asymmetric travelling-salesman problem of the global tour, exact (:func:`held_karp`)
and heuristic (:func:`routing_tour`); :func:`solve_open_atsp` picks one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError

__all__ = ["TourSolution", "tour_cost", "held_karp", "routing_tour", "solve_open_atsp",
           "COST_SCALE"]

COST_SCALE = 1000.0
"""Integer costs for OR-Tools: ``round(COST_SCALE * cost)`` [1/1000 units]."""


@dataclass(frozen=True)
class TourSolution:
    """An open tour.

    Attributes
    ----------
    order : tuple of int
        The nodes ``1..n`` in visiting order.
    cost : float
        Its cost ``c[0, o_1] + c[o_1, o_2] + ...`` [units].
    solver : str
        ``"exact"``, ``"routing"`` or ``"trivial"`` (at most one node).
    """

    order: tuple[int, ...]
    cost: float
    solver: str


def _check(cost: NDArray[np.float64]) -> NDArray[np.float64]:
    c = np.asarray(cost, dtype=np.float64)
    if c.ndim != 2 or c.shape[0] != c.shape[1] or c.shape[0] < 1:
        raise ConfigError(f"need a square cost matrix, got shape {c.shape}", field="cost")
    if not np.all(np.isfinite(c)) or (c < 0).any():
        raise ConfigError("costs must be finite and non-negative", field="cost")
    return c


def tour_cost(cost: NDArray[np.float64], order: tuple[int, ...] | list[int]) -> float:
    """Cost of the open tour ``0 -> order[0] -> order[1] -> ...`` [units]."""
    total, prev = 0.0, 0
    for k in order:
        total += float(cost[prev, k])
        prev = k
    return total


def held_karp(cost: NDArray[np.float64]) -> TourSolution:
    """The optimal open tour by dynamic programming over subsets.

    Parameters
    ----------
    cost : ndarray, shape (n + 1, n + 1)
        ``cost[i, j]`` [units] of going from node ``i`` to node ``j`` (column 0 unused).

    Returns
    -------
    TourSolution
        Ties are broken towards lower node numbers, deterministically.

    Notes
    -----
    ``best[S, j]``: the cheapest path from node 0 through exactly the nodes of ``S`` (a bit
    set over ``1..n``) ending at ``j``; ``best[{j}, j] = cost[0, j]`` and ``best[S + {k}, k]
    = min_j best[S, j] + cost[j, k]``, computed for all subsets of one size at once, in
    increasing size, so that every subset is final before it is extended.
    """
    c = _check(cost)
    n = c.shape[0] - 1
    if n <= 1:
        return TourSolution(tuple(range(1, n + 1)), float(c[0, 1]) if n else 0.0, "trivial")
    inner_t = c[1:, 1:].T  # inner_t[k, j]: the cost of j -> k
    full = 1 << n
    best = np.full((full, n), np.inf)
    parent = np.full((full, n), -1, dtype=np.int64)
    for j in range(n):
        best[1 << j, j] = c[0, j + 1]
    ks = np.arange(n)
    masks = np.arange(full)
    pop = np.zeros(full, dtype=np.int64)
    for k in range(n):
        pop += (masks >> k) & 1
    for p in range(2, n + 1):  # all subsets of one size at once; smaller ones are final
        sub = masks[pop == p]
        has = ((sub[:, None] >> ks) & 1).astype(bool)
        prev = np.where(has, sub[:, None] ^ (1 << ks), 0)
        via = best[prev] + inner_t[None, :, :]  # via[s, k, j]: through S - {k}, ending at j
        j_best = np.argmin(via, axis=2)
        val = np.take_along_axis(via, j_best[:, :, None], axis=2)[:, :, 0]
        best[sub] = np.where(has, val, np.inf)
        parent[sub] = np.where(has, j_best, -1)
    last = int(np.argmin(best[full - 1]))
    value = float(best[full - 1, last])
    order: list[int] = []
    mask, j = full - 1, last
    while j >= 0:
        order.append(j + 1)
        pj = int(parent[mask, j])
        mask &= ~(1 << j)
        j = pj
    order.reverse()
    return TourSolution(tuple(order), value, "exact")


def routing_tour(cost: NDArray[np.float64], *, solution_limit: int) -> TourSolution:
    """An open tour from OR-Tools' routing solver with guided local search.

    Parameters
    ----------
    cost : ndarray, shape (n + 1, n + 1)
        As :func:`held_karp`.
    solution_limit : int
        Solutions the search may generate (OR-Tools' ``solution_limit``); no time limit is
        set, so the same problem gives the same tour on any machine.

    Returns
    -------
    TourSolution
        With its cost recomputed from ``cost`` (OR-Tools works on ``round(COST_SCALE *
        cost)``).
    """
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    c = _check(cost)
    n = c.shape[0] - 1
    if n <= 1:
        return held_karp(c)
    scaled = np.rint(c * COST_SCALE).astype(np.int64)
    scaled[:, 0] = 0  # the open tour: returning to the robot is free
    manager = pywrapcp.RoutingIndexManager(n + 1, 1, 0)
    routing = pywrapcp.RoutingModel(manager)
    arc = routing.RegisterTransitMatrix(scaled.tolist())
    routing.SetArcCostEvaluatorOfAllVehicles(arc)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH)
    params.solution_limit = int(solution_limit)
    params.log_search = False
    sol = routing.SolveWithParameters(params)
    if sol is None:  # cannot happen on a complete graph; keep a deterministic answer anyway
        order = _nearest_neighbour(c)
    else:
        order = []
        idx = routing.Start(0)
        idx = sol.Value(routing.NextVar(idx))
        while not routing.IsEnd(idx):
            order.append(int(manager.IndexToNode(idx)))
            idx = sol.Value(routing.NextVar(idx))
    return TourSolution(tuple(order), tour_cost(c, order), "routing")


def _nearest_neighbour(c: NDArray[np.float64]) -> list[int]:
    """The open tour that always goes to the cheapest unvisited node (ties: lowest number)."""
    left = set(range(1, c.shape[0]))
    order, prev = [], 0
    while left:
        nxt = min(left, key=lambda k: (c[prev, k], k))
        order.append(nxt)
        left.remove(nxt)
        prev = nxt
    return order


def solve_open_atsp(cost: NDArray[np.float64], *, exact_max: int,
                    solution_limit: int) -> TourSolution:
    """:func:`held_karp` for at most ``exact_max`` nodes besides the robot, else
    :func:`routing_tour`.

    Notes
    -----
    Node 0 is the robot; nodes ``1..n`` are the clusters' viewpoints. A tour starts at node 0,
    visits every other node once and ends anywhere (an *open* tour): the usual closed ATSP with
    every return edge ``i -> 0`` free, as FUEL poses it. :func:`held_karp` is the exact optimum by
    the Held-Karp dynamic programme (``n 2^n`` states), for few clusters; :func:`routing_tour` is
    OR-Tools' routing solver, cheapest-arc first solution improved by guided local search, with a
    budget of a number of solutions (a count, so the result does not depend on the machine's
    speed).
    """
    n = int(np.asarray(cost).shape[0]) - 1
    if n <= exact_max:
        return held_karp(cost)
    return routing_tour(cost, solution_limit=solution_limit)

