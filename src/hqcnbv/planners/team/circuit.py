r"""Circuit solvers of the team cost: ``K`` registers of ``b`` qubits,
``J`` as a diagonal, optimised by CVaR-VQE on the register ansatz or by QAOA
(:func:`solve_circuit`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int, check_positive, check_real
from hqcnbv.planners.team.cost import MAX_TABLE_QUBITS, TeamCost, index_assignment
from hqcnbv.planners.team.result import TeamSolution
from hqcnbv.quantum.ansatz import initial_parameters
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines.statevector import StatevectorEngine
from hqcnbv.quantum.objectives import CVaR, Expectation
from hqcnbv.quantum.optimizers import make_optimizer
from hqcnbv.quantum.qaoa import build_qaoa, qaoa_initial_parameters
from hqcnbv.quantum.registers import ENTANGLERS, build_register_ansatz
from hqcnbv.quantum.uniform_registers import uniform_layout

__all__ = ["CIRCUITS", "CircuitFields", "CircuitOptions", "solve_circuit", "circuit_problem"]

CIRCUITS: tuple[str, ...] = ("registers", "qaoa")


@dataclass(frozen=True)
class CircuitFields:
    """The circuit's own options, one definition for :class:`CircuitOptions` and the circuit
    team planner's options (:class:`~hqcnbv.planners.team.hqcteam.TeamCircuitOptions`, which
    carries them flat under the same names).

    Parameters
    ----------
    ansatz : {"registers", "qaoa"}
        See :func:`solve_circuit`.
    layers : int
        Ansatz layers, or QAOA's ``p``.
    entanglers : {"inter", "intra", "none"}
        CNOTs of the register ansatz (:data:`~hqcnbv.quantum.registers.ENTANGLERS`).
    optimizer : str
        A registered optimizer (default ``adam-adjoint``, exact adjoint gradients).
    iterations : int
        The optimizer's iterations.
    learning_rate : float
        Step size of the Adam optimizers [rad].
    cvar_alpha : float, optional
        ``CVaR_alpha`` in ``(0, 1]``; ``None``: the expectation.
    shots : int
        Readout outcomes.
    init_scale : float
        Spread of the register ansatz's starting angles [rad].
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

    def check_circuit(self) -> None:
        """ConfigError unless the circuit's options are valid."""
        check_choice(self.ansatz, "ansatz", CIRCUITS)
        check_choice(self.entanglers, "entanglers", ENTANGLERS)
        check_int(self.layers, "layers", minimum=1)
        check_int(self.iterations, "iterations", minimum=1)
        check_positive(self.learning_rate, "learning_rate")
        if self.cvar_alpha is not None:
            check_real(self.cvar_alpha, "cvar_alpha", low=0.0, high=1.0, low_open=True)
        check_int(self.shots, "shots", minimum=1)
        check_positive(self.init_scale, "init_scale", allow_zero=True)


@dataclass(frozen=True)
class CircuitOptions(CircuitFields, OptionsMixin):
    """What :func:`solve_circuit` builds and how it optimises: the fields of
    :class:`CircuitFields` and the table's cap.

    Parameters
    ----------
    max_qubits : int
        Largest ``K b`` whose table is built.
    """

    max_qubits: int = MAX_TABLE_QUBITS

    def __post_init__(self) -> None:
        self.check_circuit()
        check_int(self.max_qubits, "max_qubits", minimum=1)

    @property
    def name(self) -> str:
        """``cvar-vqe`` or ``qaoa-p{layers}``."""
        return "cvar-vqe" if self.ansatz == "registers" else f"qaoa-p{self.layers}"


def circuit_problem(cost: TeamCost, options: CircuitOptions, rng: np.random.Generator,
                    engine: Any = None) -> tuple[Any, Any, np.ndarray, DiagonalCost]:
    """The ansatz, the prepared problem, the start point and the unit diagonal."""
    table = cost.table(max_qubits=options.max_qubits)
    lo, hi = float(table.min()), float(table.max())
    unit = DiagonalCost((table - lo) / (hi - lo) if hi > lo else np.zeros_like(table))
    objective = Expectation() if options.cvar_alpha is None else CVaR(alpha=options.cvar_alpha)
    ansatz: Any
    if options.ansatz == "qaoa":
        ansatz = build_qaoa(unit, options.layers)
        start = qaoa_initial_parameters(ansatz)
    else:
        layout = uniform_layout(cost.n_robots, cost.bits)
        ansatz = build_register_ansatz(layout, entanglers=options.entanglers,
                                       layers=options.layers)
        start = initial_parameters(ansatz, rng, scale=options.init_scale)
    eng = engine if engine is not None else StatevectorEngine()
    prepared = eng.prepare(ansatz, unit, rng=rng, objective=objective)
    return ansatz, prepared, start, unit


def solve_circuit(cost: TeamCost, rng: np.random.Generator, *,
                  options: CircuitOptions | None = None, engine: Any = None,
                  optimizer: Any = None) -> TeamSolution:
    """Optimise the circuit on ``J`` and decide by the lowest ``J`` among its shots.

    Parameters
    ----------
    cost : TeamCost
    rng : Generator
        Start angles (register ansatz) and shots.
    options : CircuitOptions, optional
    engine : Engine, optional
        Default: the statevector engine.
    optimizer : Optimizer, optional
        Default: ``options.optimizer`` with ``options.iterations`` (and, for Adam,
        ``options.learning_rate``).

    Notes
    -----
    The joint table ``J`` (:meth:`~hqcnbv.planners.team.cost.TeamCost.diagonal`, register
    ``i`` on qubits ``i b .. i b + b - 1``) rescaled to ``[0, 1]`` (same order, argmin and
    CVaR tails) is the circuit's :class:`~hqcnbv.quantum.diagonal.DiagonalCost`; it is never
    expanded into Pauli terms on the statevector engine (:func:`circuit_problem`). Two
    circuits (option ``ansatz``):

    - ``"registers"``: CVaR-VQE on the paper-style register ansatz with entanglers between
      the registers (:func:`~hqcnbv.quantum.registers.build_register_ansatz`,
      ``entanglers``, ``layers``), started from small random angles;
    - ``"qaoa"``: QAOA with ``p = layers`` (:mod:`hqcnbv.quantum.qaoa`; on the statevector
      engine each cost layer is one elementwise phase pass over the state), started on its
      linear ramp.

    Both are optimised by the package's optimizers on the engine's prepared problem (exact
    adjoint gradients on the statevector engine), then ``shots`` outcomes are drawn and the
    lowest-``J`` assignment among them is the decision.

    Counting: ``n_evaluations`` is the number of assignments whose ``J`` the readout looks up
    (``shots``). On hardware each energy evaluation would itself be estimated from ``shots``
    outcomes, so ``diagnostics["cost_evaluations"] = (n_energy_evaluations + 1) shots`` is
    the circuit's cost-evaluation count at equal footing with the classical solvers (the
    control "random at equal cost evaluations" draws that many).
    """
    o = options or CircuitOptions()
    _, prepared, start, unit = circuit_problem(cost, o, rng, engine)
    if optimizer is None:
        opts: dict[str, Any] = {"iterations": o.iterations}
        if o.optimizer.startswith("adam"):
            opts["learning_rate"] = o.learning_rate
        optimizer = make_optimizer(o.optimizer, opts)
    res = optimizer.minimize(prepared, start, rng=rng)
    theta = res.x_array
    probs = np.asarray(prepared.probabilities(theta), dtype=np.float64)
    outcomes = rng.choice(probs.size, size=o.shots, p=probs / probs.sum())
    distinct = np.unique(outcomes)
    best = int(distinct[int(np.argmin(unit.values[distinct]))])
    x = tuple(int(c) for c in index_assignment(best, cost.n_robots, cost.bits))
    argmin = unit.argmin
    ties = unit.values <= unit.values[argmin]
    n_energy = int(res.n_evaluations)
    return TeamSolution(o.name, x, float(cost.evaluate(x)), o.shots, diagnostics={
        "n_energy_evaluations": n_energy, "n_iterations": int(res.n_iterations),
        "final_objective": float(res.fun), "p_optimum": float(probs[ties].sum()),
        "n_distinct_shots": int(distinct.size),
        "cost_evaluations": (n_energy + 1) * o.shots, "n_qubits": cost.n_qubits,
        **o.to_dict()})
