"""The ``objective`` formulation's planning step, the plan skeleton it shares with
``lookahead``, and the state kept across steps (tabu viewpoints, shadowed cells, the
visibility cache, the warm start)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.motion.model import Point, polyline_length
from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.gain import visible_unknown
from hqcnbv.planners.hqc.circuit import Circuit
from hqcnbv.planners.hqc.objective.candidates import (
    CandidateSet,
    candidate_set,
    plan_path,
)
from hqcnbv.planners.hqc.objective.controls import step_controls
from hqcnbv.planners.hqc.objective.cost import CostTable, CostWeights, build_cost
from hqcnbv.planners.hqc.objective.options import EXACT_ARGMIN, RANDOM_SHOTS, VQE
from hqcnbv.planners.hqc.objective.solve import Solution, solve_exact, solve_random_shots
from hqcnbv.planners.hqc.objective.visibility import VisibilityCache, shadow_bin
from hqcnbv.planners.hqc.objective.vqe import CircuitSolver
from hqcnbv.planners.hqc.options import HQCOptions, record_of
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.optimizers.base import evaluation_budget
from hqcnbv.world.grid import UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["ObjectiveStep", "TIMING_KEYS", "solve_diagnostics"]

TIMING_KEYS: tuple[str, ...] = ("features_time_s", "paths_time_s", "cost_time_s",
                                "optimisation_time_s", "readout_time_s")
"""The timed parts of a step, in order (the diagnostics' ``timings``)."""


def solve_diagnostics(sol: Solution) -> dict[str, Any]:
    """A solution's diagnostics as a step records them: ``solve``, and ``engine_info`` (what
    a device engine ran on) beside it, where the surrogate formulation records it."""
    solve = dict(sol.diagnostics)
    info = solve.pop("engine_info", None)
    return {"solve": solve} if info is None else {"solve": solve, "engine_info": info}


class ObjectiveStep:
    """The objective formulation's planning step (the candidate formulations' skeleton).

    Parameters
    ----------
    options : HQCOptions
        The planner's options (``formulation="objective"``); the formulation's own are its
        ``objective`` record (:attr:`spec`).
    circuit : Circuit, optional
        The planner's circuit; needed only with ``objective.solver="vqe"``.

    Attributes
    ----------
    last_cost : CostTable or None
        ``J`` of the last step that built one (benchmarks compare controls on it).

    Notes
    -----
    :meth:`plan` is the skeleton: what the last view taught (:meth:`begin`) -> candidates
    from the map -> the cost (:meth:`build_cost`, the hook a formulation overrides) -> the
    solver (the circuit of :mod:`.vqe`, or a control of :mod:`.solve`) -> the decision as
    the loop executes it (:meth:`decide`, the other hook) -> a :class:`Proposal` with the
    shared diagnostics and timings. The planner is done when no candidate has a positive
    gain.
    """

    name = "objective"

    def __init__(self, options: HQCOptions, circuit: Circuit | None = None):
        self.options = options
        self.spec = record_of(options.objective, "objective")
        self.solver = (CircuitSolver(circuit, options)
                       if circuit is not None and self.spec.solver == VQE else None)
        # the circuit's evaluations per step, for the controls' budgets of the arms that run
        # no circuit
        self._budget = (evaluation_budget(circuit.optimizer) or 0) if circuit is not None else 0
        self._rng = np.random.default_rng(0)
        self._tabu: set[tuple[int, int, int]] = set()
        self._last: tuple[int, int, int] | None = None
        self._last_known = -1
        self._theta: NDArray[np.float64] | None = None
        self.cache = VisibilityCache()
        self.last_cost: CostTable | None = None
        self._prev_map: NDArray[np.int8] | None = None
        self._misses: NDArray[np.int16] | None = None  # (shadow_bins, n_rows, n_cols)

    @property
    def tabu(self) -> frozenset[tuple[int, int, int]]:
        """Viewpoints whose gain is 0 from now on: ``(row, col, heading code)``."""
        return frozenset(self._tabu)

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        """Forget the tabu viewpoints, the cache and the warm start (a new episode)."""
        self._rng = rng
        self.cache.clear()
        self.last_cost = None
        self._prev_map = None
        self._misses = None
        self._tabu = set()
        self._last = None
        self._last_known = -1
        self._theta = None

    @property
    def position_bits(self) -> int:
        return 2 + 2 * (self.options.q_p - 2)

    @property
    def heading_bits(self) -> int:
        return self.options.q_p

    def weights(self, obs: Observation) -> CostWeights:
        """The cost weights, ``path_scale`` resolved to the camera range when unset."""
        o = self.spec
        return CostWeights(o.lambda_m, o.lambda_s, o.gain_norm,
                           obs.context.camera.range if o.path_scale is None else o.path_scale,
                           o.safe_distance, o.penalty)

    @property
    def n_shadowed(self) -> int:
        """(Cell, direction) pairs no longer counted (``shadow_after`` misses)."""
        s = self.shadow()
        return 0 if s is None else int(np.count_nonzero(s))

    def shadow(self) -> NDArray[np.bool_] | None:
        """``(shadow_bins, n_rows, n_cols)``: the cells not counted from each direction."""
        k = self.spec.shadow_after
        if self._misses is None or k is None:
            return None
        return np.asarray(self._misses >= k, dtype=np.bool_)

    def _note_misses(self, obs: Observation) -> None:
        """Count the misses of the view just taken.

        Notes
        -----
        *Shadowed cells.* The gain model is optimistic (unknown cells do not occlude), so a
        view can predict unknown cells that unknown occupied cells hide, and stay wrong: e.g.
        the inside of an obstacle seen past the corner of its known surface. After every view
        the step traces, on the map before it, the unknown cells the executed view was
        predicted to see; each one still unknown after it has a *miss* in the direction bin
        (``shadow_bins`` equal sectors) of the executed position as seen from the cell. A
        cell with ``shadow_after`` misses in a bin is no longer counted in the gain of any
        position in that bin; from other directions it still counts. ``shadow_after=None``:
        always counted.
        """
        o = self.spec
        m = np.asarray(obs.map)
        prev, self._prev_map = self._prev_map, np.array(m, copy=True)
        if o.shadow_after is None:
            return
        if self._misses is None or self._misses.shape[1:] != m.shape:
            self._misses = np.zeros((o.shadow_bins, *m.shape), dtype=np.int16)
        if prev is None or prev.shape != m.shape or bool(
                np.any((prev != UNKNOWN) & (m != prev))):
            return  # not the map after a view of the previous one
        res = obs.context.resolution
        rows, cols = visible_unknown(prev, obs.pose, obs.context.camera, res)
        still = m[rows, cols] == UNKNOWN
        rows, cols = rows[still], cols[still]
        k = shadow_bin(obs.pose.x - (cols + 0.5) * res, obs.pose.y - (rows + 0.5) * res,
                       o.shadow_bins)
        np.add.at(self._misses, (k, rows, cols), 1)

    def candidates(self, obs: Observation) -> CandidateSet:
        """The ranked candidate positions with their gains (no paths yet)."""
        o = self.spec
        m = np.asarray(obs.map)
        return candidate_set(m, (obs.pose.x, obs.pose.y), obs.context,
                             o.rules, n_keep=1 << self.position_bits,
                             n_headings=1 << self.heading_bits,
                             tabu=self._tabu if o.tabu else (), cache=self.cache,
                             shadow=self.shadow())

    def cost(self, obs: Observation) -> tuple[CandidateSet, CostTable | None]:
        """Candidates and ``J`` (``None`` when no candidate has a positive gain)."""
        cands = self.candidates(obs)
        if not cands.positions:
            return cands, None
        return cands, self.one_view_cost(obs, cands)

    def one_view_cost(self, obs: Observation, cands: CandidateSet) -> CostTable:
        """``J`` of one view on every code of these candidates (:func:`.cost.build_cost`)."""
        return build_cost(cands.positions, self.weights(obs), position_bits=self.position_bits,
                          heading_bits=self.heading_bits, camera=obs.context.camera,
                          resolution=obs.context.resolution)

    def _update_tabu(self, m: NDArray[np.int8]) -> None:
        known = int(np.count_nonzero(m != UNKNOWN))
        if self.spec.tabu and self._last is not None and known <= self._last_known:
            self._tabu.add(self._last)
        self._last = None
        self._last_known = known

    def _solve(self, cost: DiagonalCost, used: NDArray[np.intp]
               ) -> tuple[Solution, float, float]:
        """The solution on ``cost`` (``used``: the codes that name kept candidates), the
        optimisation time and the readout time [s]."""
        rng = self._rng
        solver = self.spec.solver
        t0 = time.perf_counter()
        if solver == EXACT_ARGMIN:
            return solve_exact(cost), time.perf_counter() - t0, 0.0
        if solver == RANDOM_SHOTS:
            sol = solve_random_shots(cost, self.options.shots, rng, codes=used)
            return sol, 0.0, time.perf_counter() - t0
        if self.solver is None:
            raise RuntimeError("the vqe solver needs a circuit")
        theta0 = self._theta if self.spec.warm_start else None
        sol, t_read = self.solver.solve(cost, theta0, rng)
        if sol.theta is not None:
            self._theta = sol.theta
        return sol, time.perf_counter() - t0 - t_read, t_read

    def begin(self, obs: Observation) -> None:
        """What a step learns from the view just taken, before its candidates: the tabu rule
        and the misses (:meth:`_note_misses`)."""
        self._update_tabu(np.asarray(obs.map))
        self._note_misses(obs)

    def header(self, cands: CandidateSet) -> dict[str, Any]:
        """The diagnostics every step of this formulation starts with."""
        return {
            "formulation": self.options.formulation, "solver": self.spec.solver,
            "n_found": dict(cands.n_found), "n_scored": cands.n_scored,
            "n_frontiers": cands.n_frontiers,
            "n_reachable_frontiers": cands.n_reachable_frontiers, "n_tabu": len(self._tabu),
            "n_shadowed": self.n_shadowed,
            "n_positions": len(cands.positions),
        }

    @staticmethod
    def done(obs: Observation, diag: dict[str, Any], features_s: float) -> Proposal:
        """The step's answer when no candidate has a positive gain: done."""
        diag["reason"] = "no candidate has a positive gain"
        diag["timings"] = {"features_time_s": features_s}
        return Proposal(obs.pose, done=True, diagnostics=diag)

    def target(self, obs: Observation, cands: CandidateSet, position: int | None,
               heading: int) -> tuple[Pose, tuple[Point, ...], str, float]:
        """The decided view as the loop executes it: the target pose, the executed path's
        interior points, the position's kind and the path length [units]. ``position=None``
        (an unused code) turns in place, and the loop records the wasted view."""
        theta = float(cands.headings[heading])
        if position is None:
            return Pose(obs.pose.x, obs.pose.y, theta), (), "unused", 0.0
        p = cands.positions[position]
        path = plan_path(np.asarray(obs.map), p, cands.field, obs.context.motion)
        self._last = (p.cell[0], p.cell[1], heading)
        return (Pose(p.x, p.y, theta), tuple(path[1:-1]), p.kind,
                polyline_length(path) if len(path) > 1 else 0.0)

    def build_cost(self, obs: Observation, cands: CandidateSet) -> Any:
        """The hook of the skeleton: this formulation's cost of the candidates (a table with
        a ``diagonal``, ``gain_scale`` and ``path_scale``)."""
        cost = self.last_cost = self.one_view_cost(obs, cands)
        return cost

    def decide(self, obs: Observation, cands: CandidateSet, cost: Any, sol: Solution
               ) -> tuple[Pose, tuple[Point, ...], dict[str, Any]]:
        """The hook of the skeleton: the target, the executed path's interior points and
        the decision's diagnostics."""
        code, best = sol.code, cost.diagonal.argmin
        target, via, kind, length = self.target(
            obs, cands, int(cost.position[code]) if cost.used[code] else None,
            int(cost.heading[code]))
        rank = cost.diagonal.rank(code)
        return target, via, {
            "decision": {**cost.terms(code), "kind": kind, "path_length": length},
            "argmin": cost.terms(best), "rank": rank, "decision_is_argmin": rank == 0,
            "p_argmin": float(sol.p_argmin),
            "n_informative": int(np.count_nonzero(cost.informative)),
            "n_used": int(np.count_nonzero(cost.used))}

    def controls(self, j: NDArray[np.float64], used: NDArray[np.intp], sol: Solution,
                 view: int) -> dict[str, Any]:
        """The random controls at three budgets beside the decision
        (:func:`~hqcnbv.planners.hqc.objective.controls.step_controls`): the circuit's
        evaluations of this step, or its budget for the arms that run none."""
        n_eval = int(sol.diagnostics.get("n_evaluations") or 0) or self._budget
        return step_controls(j, used, sol.code, evaluations=n_eval, shots=self.options.shots,
                             draws_per_evaluation_time=(
                                 self.spec.draws_per_evaluation_time),
                             rng=self._rng, view=view)

    def plan(self, obs: Observation) -> Proposal:
        """Propose the next viewpoint (the skeleton of the class notes)."""
        t0 = time.perf_counter()
        self.begin(obs)
        cands = self.candidates(obs)
        t1 = time.perf_counter()
        diag = self.header(cands)
        if not cands.positions:
            return self.done(obs, diag, t1 - t0)
        t2 = time.perf_counter()
        cost = self.build_cost(obs, cands)
        t3 = time.perf_counter()
        used = cost.used_codes()
        sol, t_opt, t_read = self._solve(cost.diagonal, used)
        t4 = time.perf_counter()
        target, via, decided = self.decide(obs, cands, cost, sol)
        t5 = time.perf_counter()
        diag.update(
            decided, gain_scale=cost.gain_scale, path_scale=cost.path_scale,
            **solve_diagnostics(sol), controls=self.controls(cost.j, used, sol, obs.view),
            cache={"hits": self.cache.hits, "updates": self.cache.updates,
                   "misses": self.cache.misses},
            timings=dict(zip(TIMING_KEYS, (t1 - t0, t5 - t4 + t2 - t1, t3 - t2, t_opt, t_read),
                             strict=True)),
        )
        return Proposal(target, via=via, diagnostics=diag)
