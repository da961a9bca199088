"""The circuit team planner: the team cost's joint table as the diagonal of ``K`` registers,
optimised by CVaR-VQE or QAOA (:mod:`hqcnbv.planners.team.circuit`). Its class name is
``team-hqc``; it is not in the planner table (the ``hqc`` planner's team formulation will
reach it), so it is built directly: ``TeamCircuitPlanner(TeamCircuitOptions(...))``.

Besides the round's reference (:mod:`hqcnbv.planners.team.planner`), every round records the
controls on the same cost: the lowest ``J`` of uniformly random assignments drawn as many
times as the circuit has shots (equal samples), and as many times as its cost-evaluation
count ``(energy evaluations + 1) shots`` (equal cost evaluations), each from its own
generator so that the controls never change the decision.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from hqcnbv.foundation.validation import check_bool, check_choice
from hqcnbv.planners.team.circuit import CircuitOptions, solve_circuit
from hqcnbv.planners.team.cost import MAX_TABLE_QUBITS, TeamCost
from hqcnbv.planners.team.planner import JointOptions, JointPlanner
from hqcnbv.planners.team.result import TeamSolution, relative_gap
from hqcnbv.planners.team.sampling import solve_random

__all__ = ["TeamCircuitOptions", "TeamCircuitPlanner"]

_ENGINES = ("statevector",)


@dataclass(frozen=True)
class TeamCircuitOptions(JointOptions):
    """Options of the circuit team planner: the round's (:class:`JointOptions`), the
    circuit's (:class:`~hqcnbv.planners.team.circuit.CircuitOptions`, same names), the
    engine and the controls.

    Parameters
    ----------
    engine : {"statevector"}
        The circuit engine (the joint table is a diagonal: one phase pass per cost layer).
    controls : bool
        Record the random controls of the module notes every round.
    """

    ansatz: str = "registers"
    layers: int = 2
    entanglers: str = "inter"
    optimizer: str = "adam-adjoint"
    iterations: int = 30
    learning_rate: float = 0.2
    cvar_alpha: float | None = 0.05
    shots: int = 1024
    init_scale: float = 0.1
    engine: str = "statevector"
    controls: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        self.circuit  # noqa: B018 - checks the circuit's options
        check_choice(self.engine, "engine", _ENGINES)
        check_bool(self.controls, "controls")

    @property
    def circuit(self) -> CircuitOptions:
        """The circuit's options."""
        return CircuitOptions(self.ansatz, self.layers, self.entanglers, self.optimizer,
                              self.iterations, self.learning_rate, self.cvar_alpha,
                              self.shots, self.init_scale, MAX_TABLE_QUBITS)


class TeamCircuitPlanner(JointPlanner):
    """The circuit team planner (module notes).

    Parameters
    ----------
    options : TeamCircuitOptions, optional
    engine : Engine, optional
        A prepared engine instance (default: built from ``options.engine``).
    """

    name: ClassVar[str] = "team-hqc"
    Options: ClassVar[type[JointOptions]] = TeamCircuitOptions

    def __init__(self, options: TeamCircuitOptions | None = None, *, engine: Any = None):
        super().__init__(options)
        self.engine = engine

    def reset_team(self, context: Any, rng: np.random.Generator, n_robots: int) -> None:
        super().reset_team(context, rng, n_robots)
        self._control_rng = rng.spawn(1)[0]

    def solve(self, cost: TeamCost, rng: np.random.Generator) -> TeamSolution:
        o = self.options
        assert isinstance(o, TeamCircuitOptions)
        sol = solve_circuit(cost, rng, options=o.circuit, engine=self.engine)
        if not o.controls:
            return sol
        diag = dict(sol.diagnostics)
        for label, n in (("equal_samples", o.shots),
                         ("equal_cost_evaluations", int(diag["cost_evaluations"]))):
            ctrl = solve_random(cost, n, self._control_rng)
            diag[f"random_{label}"] = {"samples": n, "cost": ctrl.cost,
                                       "vs_circuit": relative_gap(ctrl.cost, sol.cost)}
        return TeamSolution(sol.solver, sol.assignment, sol.cost, sol.n_evaluations,
                            sol.bound, sol.gap, sol.optimal, diag)
