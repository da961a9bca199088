"""The circuit team planner: the team cost's joint table as the diagonal of ``K`` registers,
optimised by CVaR-VQE or QAOA (:mod:`hqcnbv.planners.team.circuit`), and the ``hqc``
planner's ``team`` formulation built on it (:class:`TeamStep`, reached as
``make_planner("hqc", {"formulation": "team"})``); the planner class alone
(``TeamCircuitPlanner``, name ``team-hqc``) is not in the planner table."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.validation import check_bool, check_choice
from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.hqc.objective.options import EXACT_ARGMIN, RANDOM_SHOTS, SOLVERS, VQE
from hqcnbv.planners.hqc.options import record_of
from hqcnbv.planners.team.circuit import (
    ADJOINT_ONLY,
    CircuitFields,
    CircuitOptions,
    solve_circuit,
)
from hqcnbv.planners.team.cost import TeamCost
from hqcnbv.planners.team.exact import solve_exact
from hqcnbv.planners.team.planner import JointOptions, JointPlanner
from hqcnbv.planners.team.result import TeamSolution, relative_gap
from hqcnbv.planners.team.sampling import solve_random
from hqcnbv.planners.teamplan import TeamObservation, TeamPlan
from hqcnbv.quantum.engines.aer_mps import AER_TRUNCATION_THRESHOLD, MPSEngine, MPSOptions

if TYPE_CHECKING:
    from hqcnbv.planners.hqc.circuit import Circuit
    from hqcnbv.planners.hqc.objective.options import ObjectiveOptions
    from hqcnbv.planners.hqc.options import HQCOptions

__all__ = ["TeamCircuitOptions", "TeamCircuitPlanner", "TeamStep", "team_circuit_options"]

_ENGINES = ("statevector", "aer-mps")


@dataclass(frozen=True)
class TeamCircuitOptions(CircuitFields, JointOptions):
    """Options of the circuit team planner: the round's (:class:`JointOptions`), the
    circuit's (:class:`~hqcnbv.planners.team.circuit.CircuitFields`, flat under the same
    names), the engine, the solver and the controls.

    Parameters
    ----------
    engine : {"statevector", "aer-mps"}
        The circuit engine: ``"statevector"`` (the joint table is a diagonal: one phase pass
        per cost layer; ``K b <= 24``), ``"aer-mps"`` (Aer's matrix_product_state method,
        ``J`` of sampled assignments, no table: larger registers; a gradient-free
        ``optimizer``; :func:`~hqcnbv.planners.team.circuit.solve_circuit`'s Notes).
    mps_truncation_threshold : float
        ``"aer-mps"``: Aer's ``matrix_product_state_truncation_threshold`` (its default
        ``1e-16``).
    mps_max_bond_dimension : int, optional
        ``"aer-mps"``: Aer's ``matrix_product_state_max_bond_dimension`` (None: no cap).
    solver : {"vqe", "exact", "random-shots"}
        ``"vqe"``: the circuit; the controls as the decision: ``"exact"`` the brute-force
        argmin (``K b <= 24``), ``"random-shots"`` the lowest ``J`` of ``shots`` uniform
        assignments (the objective formulation's names).
    controls : bool
        With the circuit, record the random controls (:meth:`TeamCircuitPlanner.solve`)
        every round.
    """

    engine: str = "statevector"
    mps_truncation_threshold: float = AER_TRUNCATION_THRESHOLD
    mps_max_bond_dimension: int | None = None
    solver: str = VQE
    controls: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        self.check_circuit()
        check_choice(self.engine, "engine", _ENGINES)
        self.mps_options()  # checks the MPS options
        if self.engine == "aer-mps" and self.optimizer in ADJOINT_ONLY:
            raise ConfigError(f"optimizer {self.optimizer!r} needs the statevector engine's "
                              "adjoint gradients; engine 'aer-mps' samples its energies (use "
                              "spsa, adaptive-spsa, cobyla or powell)", field="optimizer")
        if self.engine != "aer-mps" and (
                self.mps_max_bond_dimension is not None
                or self.mps_truncation_threshold != AER_TRUNCATION_THRESHOLD):
            raise ConfigError("the mps_* options apply to engine 'aer-mps' only",
                              field="mps_max_bond_dimension"
                              if self.mps_max_bond_dimension is not None
                              else "mps_truncation_threshold")
        check_choice(self.solver, "solver", SOLVERS)
        check_bool(self.controls, "controls")

    @property
    def circuit(self) -> CircuitOptions:
        """The circuit's options (the table's cap at its default)."""
        return CircuitOptions(**{f.name: getattr(self, f.name) for f in fields(CircuitFields)})

    def mps_options(self) -> MPSOptions:
        """The ``aer-mps`` engine's options (``shots`` per energy evaluation)."""
        try:
            return MPSOptions(shots=self.shots, truncation_threshold=self.mps_truncation_threshold,
                              max_bond_dimension=self.mps_max_bond_dimension)
        except ConfigError as exc:
            field = {"truncation_threshold": "mps_truncation_threshold",
                     "max_bond_dimension": "mps_max_bond_dimension"}.get(str(exc.field),
                                                                          exc.field)
            raise ConfigError(exc.message, field=field) from None


class TeamCircuitPlanner(JointPlanner):
    """The circuit team planner.

    Parameters
    ----------
    options : TeamCircuitOptions, optional
    engine : Engine, optional
        A prepared engine instance (default: built from ``options.engine``: the statevector
        engine, or an :class:`~hqcnbv.quantum.engines.aer_mps.MPSEngine` of
        :meth:`TeamCircuitOptions.mps_options`).
    optimizer : Optimizer, optional
        An optimizer instance (default: built from ``options.optimizer`` every round).
    objective : ObjectiveOptions, optional
        Candidate rules and the weights of every robot's ``u_i`` (default: the objective
        formulation's).
    """

    name: ClassVar[str] = "team-hqc"
    Options: ClassVar[type[JointOptions]] = TeamCircuitOptions

    def __init__(self, options: TeamCircuitOptions | None = None, *, engine: Any = None,
                 optimizer: Any = None, objective: ObjectiveOptions | None = None):
        super().__init__(options, objective=objective)
        o = self.options
        assert isinstance(o, TeamCircuitOptions)
        if engine is None and o.engine == "aer-mps":
            engine = MPSEngine(o.mps_options())
        self.engine = engine
        self.optimizer = optimizer

    def reset_team(self, context: Any, rng: np.random.Generator, n_robots: int) -> None:
        super().reset_team(context, rng, n_robots)
        self._control_rng = rng.spawn(1)[0]

    def solve(self, cost: TeamCost, rng: np.random.Generator) -> TeamSolution:
        """The round's assignment by ``options.solver``.

        Notes
        -----
        With the circuit and ``controls``, every round records (``diagnostics``) the
        controls on the same cost: the lowest ``J`` of uniformly random assignments drawn as
        many times as the circuit has shots (equal samples), and as many times as its
        cost-evaluation count ``(energy evaluations + 1) shots`` (equal cost evaluations),
        each from the planner's own control generator (spawned at reset), so that the
        controls never change the decision.
        """
        o = self.options
        assert isinstance(o, TeamCircuitOptions)
        if o.solver == EXACT_ARGMIN:
            return solve_exact(cost)
        if o.solver == RANDOM_SHOTS:
            return solve_random(cost, o.shots, rng)
        sol = solve_circuit(cost, rng, options=o.circuit, engine=self.engine,
                            optimizer=self.optimizer)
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


def team_circuit_options(o: HQCOptions) -> TeamCircuitOptions:
    """The circuit team planner's options of ``hqc`` options ``o`` (``formulation="team"``).

    Notes
    -----
    ``ansatz`` "FA" is the register ansatz with ``team.entanglers``, "QAOA" is QAOA with
    ``p = layers``; ``optimizer``, ``iterations``, ``shots``, ``init_scale`` and ``engine``
    are the planner's (``engine="aer-mps"`` takes its truncation options from
    ``engine_options``: ``truncation_threshold``, ``max_bond_dimension``, ``seed``);
    ``cvar_alpha`` and ``solver`` are ``objective``'s; the Adam learning
    rate is ``optimizer_options["learning_rate"]`` (recorded only: the optimizer is the
    planner's circuit's); the rest is ``team``'s.
    """
    t, obj = record_of(o.team, "team"), record_of(o.objective, "objective")
    lr = float(o.optimizer_config.get("learning_rate", CircuitOptions.learning_rate))
    return TeamCircuitOptions(
        position_bits=t.position_bits, heading_bits=t.heading_bits,
        reference_qubits=t.reference_qubits, tabu=t.tabu, travel=t.travel,
        ansatz="qaoa" if o.ansatz == "QAOA" else "registers", layers=o.layers,
        entanglers=t.entanglers, optimizer=o.optimizer, iterations=o.iterations,
        learning_rate=lr, cvar_alpha=obj.cvar_alpha, shots=o.shots,
        init_scale=o.init_scale, engine=o.engine, solver=obj.solver,
        controls=t.controls, **_mps_fields(o))


def _mps_fields(o: HQCOptions) -> dict[str, Any]:
    """The truncation options of the ``aer-mps`` engine (``engine_options``), else none."""
    if o.engine != MPSEngine.name:
        return {}
    c = o.engine_config
    return {"mps_truncation_threshold": c.truncation_threshold,
            "mps_max_bond_dimension": c.max_bond_dimension}


class TeamStep:
    """The ``hqc`` planner's ``team`` formulation: a :class:`TeamCircuitPlanner` on the
    planner's circuit (its engine and optimizer), with the team planner protocol
    (:mod:`hqcnbv.planners.teamplan`) beside the step's.

    Parameters
    ----------
    options : HQCOptions
        With ``formulation="team"`` (:func:`team_circuit_options`).
    circuit : Circuit
        The planner's circuit; its ansatz is ``None`` (each round's ansatz has ``K``
        registers).
    """

    name = "team"

    def __init__(self, options: HQCOptions, circuit: Circuit) -> None:
        self.planner = TeamCircuitPlanner(team_circuit_options(options), engine=circuit.engine,
                                          optimizer=circuit.optimizer,
                                          objective=options.objective)

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self.planner.reset(context, rng)

    def plan(self, obs: Observation) -> Proposal:
        return self.planner.plan(obs)

    def reset_team(self, context: PlanningContext, rng: np.random.Generator,
                   n_robots: int) -> None:
        self.planner.reset_team(context, rng, n_robots)

    def plan_team(self, obs: TeamObservation) -> TeamPlan:
        return self.planner.plan_team(obs)
