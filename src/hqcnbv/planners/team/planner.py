"""The joint team planners' common round (:class:`JointPlanner`):
candidates, the team cost, a solver's assignment, the reference optimum
(:func:`round_reference`), the proposals and the round's diagnostics."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_bool, check_choice, check_int
from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.hqc.objective.candidates import CandidateSet, plan_path
from hqcnbv.planners.hqc.objective.options import ObjectiveOptions
from hqcnbv.planners.hqc.objective.visibility import VisibilityCache
from hqcnbv.planners.team.anneal import solve_anneal
from hqcnbv.planners.team.build import TRAVEL, TeamProblem, build_team_cost, robot_candidates
from hqcnbv.planners.team.cost import TeamCost
from hqcnbv.planners.team.exact import solve_exact
from hqcnbv.planners.team.result import TeamSolution, relative_gap
from hqcnbv.planners.teamplan import TeamObservation, TeamPlan, single_proposal
from hqcnbv.world.grid import UNKNOWN
from hqcnbv.world.pose import Pose

__all__ = ["JointOptions", "JointPlanner", "round_reference"]


@dataclass(frozen=True)
class JointOptions(OptionsMixin):
    """Options every joint team planner has.

    Parameters
    ----------
    position_bits, heading_bits : int
        Each robot's register: ``2**position_bits`` positions times ``2**heading_bits``
        headings, ``b = position_bits + heading_bits`` qubits.
    reference_qubits : int
        Largest ``K b`` whose exact optimum is computed every round as the reference (above:
        the best known).
    tabu : bool
        Keep the team's tabu list of viewpoints (:meth:`JointPlanner.plan_team`).
    travel : {"sum", "pairmax"}
        How ``J`` counts the robots' travel: ``"sum"`` (default) every robot's own eq.-1
        term; ``"pairmax"`` also the makespan-aware pair terms of
        :func:`~hqcnbv.planners.team.build.travel_spread` (``J``'s travel is then twice the
        longest move at ``K = 2``).
    """

    position_bits: int = 3
    heading_bits: int = 2
    reference_qubits: int = 20
    tabu: bool = True
    travel: str = "sum"

    def __post_init__(self) -> None:
        check_int(self.position_bits, "position_bits", minimum=1, maximum=8)
        check_int(self.heading_bits, "heading_bits", minimum=0, maximum=4)
        check_int(self.reference_qubits, "reference_qubits", minimum=0, maximum=24)
        check_bool(self.tabu, "tabu")
        check_choice(self.travel, "travel", TRAVEL)


def round_reference(cost: TeamCost, chosen: TeamSolution, rng: np.random.Generator, *,
                    max_qubits: int) -> dict[str, Any]:
    """The round's reference: ``{"reference": "exact" | "best-known",
    "reference_cost", "gap", "reference_time_s"}``.

    Notes
    -----
    The exact optimum (brute force, :func:`~hqcnbv.planners.team.exact.solve_exact`) while
    ``K b <= max_qubits``, else the best known: the lower of the chosen cost and an
    annealing run on ``rng`` (the reference's own generator, so that the reference never
    changes the decision).
    """
    t0 = time.perf_counter()
    if chosen.optimal:
        kind, value = "exact", chosen.cost
    elif cost.n_qubits <= max_qubits:
        kind, value = "exact", solve_exact(cost).cost
    else:
        kind, value = "best-known", min(chosen.cost, solve_anneal(cost, rng).cost)
    return {"reference": kind, "reference_cost": value,
            "gap": max(0.0, relative_gap(chosen.cost, value)),
            "reference_time_s": time.perf_counter() - t0}


class JointPlanner:
    """A team planner deciding the round jointly on the team cost (:meth:`plan_team`).

    Subclasses set ``name``, ``Options`` and :meth:`solve`.

    Parameters
    ----------
    options : JointOptions, optional
    objective : ObjectiveOptions, optional
        Candidate rules and the weights of every robot's ``u_i`` (default: the objective
        formulation's).
    """

    name: ClassVar[str] = ""
    Options: ClassVar[type[JointOptions]] = JointOptions

    def __init__(self, options: JointOptions | None = None, *,
                 objective: ObjectiveOptions | None = None):
        self.options = options or self.Options()
        self.objective = objective
        self._context: PlanningContext | None = None
        self._rng = np.random.default_rng(0)
        self._ref_rng = np.random.default_rng(0)
        self._tabu: set[tuple[int, int, int]] = set()
        self._pending: list[tuple[tuple[int, int, int], NDArray[np.int64]]] = []
        self._cache = VisibilityCache()
        self.last_problem: TeamProblem | None = None

    # -- the planner protocols --------------------------------------------------------------
    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        """Start a single-robot episode (a team of one)."""
        self.reset_team(context, rng, 1)

    def plan(self, obs: Observation) -> Proposal:
        """The single robot's proposal (a team of one)."""
        team = TeamObservation(obs.map, (obs.pose,), obs.view, 0, obs.context)
        return single_proposal(self.plan_team(team))

    def reset_team(self, context: PlanningContext, rng: np.random.Generator,
                   n_robots: int) -> None:
        """Start a team episode; the reference's generator is spawned from ``rng``."""
        self._context = context
        self._rng = rng
        self._ref_rng = rng.spawn(1)[0]
        self._tabu = set()
        self._pending = []
        self._cache.clear()

    def solve(self, cost: TeamCost, rng: np.random.Generator) -> TeamSolution:
        """The round's assignment."""
        raise NotImplementedError

    def plan_team(self, obs: TeamObservation) -> TeamPlan:
        """Every robot's next view.

        Notes
        -----
        Every robot's candidates come from its own pose on the shared map
        (:func:`~hqcnbv.planners.team.build.robot_candidates`, the objective formulation's
        rules); robots with no candidate of positive gain stay (their proposal is ``done``) and
        block goals as the others' poses do. The planned robots'
        :class:`~hqcnbv.planners.team.cost.TeamCost` is built
        (:func:`~hqcnbv.planners.team.build.build_team_cost`) and handed to the planner's solver
        (:meth:`solve`). A robot's code names a position and a heading; it goes there by the
        objective formulation's executed path (the straight move when valid, else the smoothed
        shortest path), and an unused code (a solver may pick one) turns in place. The team is
        done when no robot has a candidate.

        Every round records (``diagnostics``) the chosen joint cost ``J``, the reference
        (:func:`round_reference`), the gap to it, the times, and the chosen views' true union
        gain beside the pairwise estimate ``J`` is built on.

        A viewpoint ``(row, col, heading)`` goes on the team's tabu list (option ``tabu``) when
        none of the unknown cells its view was predicted to see became known in the round it
        was taken; no robot proposes it again (the gain model is optimistic: unknown cells do
        not occlude).

        The positions' 360-degree traces are shared by the robots of a round and kept across
        the rounds of an episode (the objective formulation's exact
        :class:`~hqcnbv.planners.hqc.objective.visibility.VisibilityCache`: the same gains and
        cells as fresh traces).
        """
        o = self.options
        t0 = time.perf_counter()
        m = np.asarray(obs.map)
        self._update_tabu(m)
        cands = [robot_candidates(m, p, obs.context, self.objective,
                                  position_bits=o.position_bits,
                                  heading_bits=o.heading_bits, tabu=self._tabu,
                                  cache=self._cache)
                 for p in obs.poses]
        active = [i for i, c in enumerate(cands) if c.positions]
        if not active:
            return TeamPlan(tuple(Proposal(p, done=True) for p in obs.poses),
                            {"reason": "no robot has a candidate with a positive gain",
                             "n_tabu": len(self._tabu)})
        idle = [obs.poses[i] for i in range(obs.n_robots) if i not in active]
        problem = build_team_cost(m, [obs.poses[i] for i in active], obs.context,
                                  self.objective, position_bits=o.position_bits,
                                  heading_bits=o.heading_bits,
                                  blockers=idle, candidates=[cands[i] for i in active],
                                  travel=o.travel, cache=self._cache)
        assert problem is not None
        self.last_problem = problem
        t1 = time.perf_counter()
        sol = self.solve(problem.cost, self._rng)
        t2 = time.perf_counter()
        ref = round_reference(problem.cost, sol, self._ref_rng, max_qubits=o.reference_qubits)
        proposals: list[Proposal] = [Proposal(p, done=True) for p in obs.poses]
        for r, i in enumerate(active):
            proposals[i] = self._proposal(m, obs, i, cands[i], problem, r, sol.assignment[r])
        cost = problem.cost
        diag = {
            "solver": sol.solver, "robots_planned": active, "n_qubits": cost.n_qubits,
            "assignment": list(sol.assignment), "cost": sol.cost, **ref,
            "optimal": sol.optimal or ref["gap"] <= 1e-12 and ref["reference"] == "exact",
            "bound": sol.bound, "solver_gap": sol.gap, "n_evaluations": sol.n_evaluations,
            "union_gain": cost.union_gain(sol.assignment),
            "pairwise_gain": cost.pairwise_gain(sol.assignment),
            "n_tabu": len(self._tabu),
            "timings": {"build_time_s": t1 - t0, "solve_time_s": t2 - t1},
            "solver_diagnostics": sol.diagnostics,
        }
        return TeamPlan(tuple(proposals), diag)

    # -- steps ------------------------------------------------------------------------------
    def _proposal(self, m: NDArray[np.int8], obs: TeamObservation, robot: int,
                  cands: CandidateSet, problem: TeamProblem, r: int, code: int) -> Proposal:
        table = problem.tables[r]
        pose = obs.poses[robot]
        theta = float(cands.headings[int(table.heading[code])])
        if not table.used[code]:
            return Proposal(Pose(pose.x, pose.y, theta), diagnostics={"code": code,
                                                                      "kind": "unused"})
        p = cands.positions[int(table.position[code])]
        path = plan_path(m, p, cands.field, obs.context.motion)
        if self.options.tabu:
            self._pending.append(((p.cell[0], p.cell[1], int(table.heading[code])),
                                  np.asarray(problem.cost.cells[r][code]  # type: ignore[index]
                                             if problem.cost.cells else [], dtype=np.int64)))
        return Proposal(Pose(p.x, p.y, theta), via=tuple(path[1:-1]), diagnostics={
            "code": code, "kind": p.kind, "gain": int(table.gain[code]),
            "u": float(problem.cost.u[r, code])})

    def _update_tabu(self, m: NDArray[np.int8]) -> None:
        flat = m.reshape(-1)
        for viewpoint, cells in self._pending:
            if cells.size == 0 or bool(np.all(flat[cells] == UNKNOWN)):
                self._tabu.add(viewpoint)
        self._pending = []
