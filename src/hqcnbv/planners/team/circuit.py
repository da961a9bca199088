r"""Circuit solvers of the team cost: ``K`` registers of ``b`` qubits, optimised by CVaR-VQE
on the register ansatz or by QAOA (:func:`solve_circuit`), with ``J`` a diagonal table on the
statevector engine and ``J`` of sampled assignments on Aer's MPS method (:func:`mps_problem`;
QAOA's cost layer as one diagonal gate per robot pair,
:func:`~hqcnbv.planners.team.phases.team_qaoa`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int, check_positive, check_real
from hqcnbv.planners.team.cost import MAX_TABLE_QUBITS, TeamCost, index_assignment
from hqcnbv.planners.team.phases import TeamOutcomeCost, phase_terms, team_qaoa
from hqcnbv.planners.team.result import TeamSolution
from hqcnbv.quantum.ansatz import initial_parameters
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines.aer_mps import MPSEngine, MPSProblem
from hqcnbv.quantum.engines.statevector import StatevectorEngine
from hqcnbv.quantum.objectives import CVaR, Expectation
from hqcnbv.quantum.optimizers import make_optimizer
from hqcnbv.quantum.qaoa import build_qaoa, qaoa_initial_parameters
from hqcnbv.quantum.registers import ENTANGLERS, build_register_ansatz
from hqcnbv.quantum.uniform_registers import uniform_layout

__all__ = ["CIRCUITS", "CircuitFields", "CircuitOptions", "solve_circuit", "circuit_problem",
           "mps_problem", "ADJOINT_ONLY", "MAX_MPS_PAIR_QUBITS", "MAX_MPS_QAOA_ROBOTS"]

CIRCUITS: tuple[str, ...] = ("registers", "qaoa")
ADJOINT_ONLY: tuple[str, ...] = ("adam-adjoint", "lbfgs-adjoint")
"""Optimizers that need the statevector engine's exact adjoint gradients."""
MAX_MPS_PAIR_QUBITS = 12
"""Largest pair term (``2 b`` qubits) QAOA's cost layer applies as one gate on Aer's MPS
method: Aer applies it densely, in time growing about as ``4^(2 b)``."""
MAX_MPS_QAOA_ROBOTS = 2
"""Most robots QAOA runs for on Aer's MPS method: beyond two, pair terms join registers that
are apart on the MPS chain, and Aer swaps ``b``-qubit blocks across the chain at every cost
layer (``benchmarks/bench_team.py --mps`` times one energy at 4 x 5 qubits)."""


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
    if cost.n_qubits > options.max_qubits:
        raise ConfigError(f"the statevector engine needs the joint table, 2^{cost.n_qubits} "
                          f"values above the cap of 2^{options.max_qubits}; engine 'aer-mps' "
                          "samples J instead", field="max_qubits")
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


def mps_problem(cost: TeamCost, options: CircuitFields, rng: np.random.Generator,
                engine: MPSEngine) -> tuple[Any, MPSProblem, np.ndarray, TeamOutcomeCost]:
    """The ansatz, the prepared problem, the start point and the sampled unit cost on Aer's
    MPS method (:func:`solve_circuit`'s Notes); no table is built."""
    terms = phase_terms(cost)
    lo = float(sum(float(f.min()) for _, f in terms))
    hi = float(sum(float(f.max()) for _, f in terms))
    unit = TeamOutcomeCost(cost, lo, hi - lo if hi > lo else 1.0)
    objective = Expectation() if options.cvar_alpha is None else CVaR(alpha=options.cvar_alpha)
    ansatz: Any
    if options.ansatz == "qaoa":
        if cost.n_robots > MAX_MPS_QAOA_ROBOTS or 2 * cost.bits > MAX_MPS_PAIR_QUBITS:
            raise ConfigError(f"QAOA on engine 'aer-mps' applies every robot pair's term as one "
                              f"dense diagonal gate on 2 b qubits; with more than "
                              f"{MAX_MPS_QAOA_ROBOTS} robots (registers apart on the MPS chain) "
                              f"or 2 b > {MAX_MPS_PAIR_QUBITS} that is out of reach "
                              "(benchmarks/bench_team.py --mps times it), so QAOA runs only "
                              "where the statevector engine's table fits: use ansatz "
                              "'registers' on aer-mps", field="ansatz")
        ansatz = team_qaoa(cost, options.layers)
        start = qaoa_initial_parameters(ansatz)  # type: ignore[arg-type]  # reads .layers
    else:
        ansatz = build_register_ansatz(uniform_layout(cost.n_robots, cost.bits),
                                       entanglers=options.entanglers, layers=options.layers)
        start = initial_parameters(ansatz, rng, scale=options.init_scale)
    return ansatz, engine.prepare(ansatz, unit, rng=rng, objective=objective), start, unit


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
        Default: the statevector engine; an
        :class:`~hqcnbv.quantum.engines.aer_mps.MPSEngine` samples ``J`` instead (Notes).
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

    On Aer's MPS method (an :class:`~hqcnbv.quantum.engines.aer_mps.MPSEngine`,
    :func:`mps_problem`) no table is built: every energy is the objective of the engine's
    ``shots`` sampled assignments, each one's ``J`` computed from ``u`` and ``w``
    (:class:`TeamOutcomeCost`), rescaled by the bounds ``sum_t min f_t <= J <= sum_t max f_t``
    of :func:`phase_terms` instead of the table's minimum and maximum (the same order and
    tails; only the scale the optimizer sees differs); QAOA's cost layer is one diagonal gate
    per term (:class:`TeamQAOA`), which Aer applies densely: QAOA is refused there beyond
    :data:`MAX_MPS_QAOA_ROBOTS` robots or :data:`MAX_MPS_PAIR_QUBITS` pair qubits, i.e. beyond
    where the table fits (the register ansatz runs at any size). The optimizer must be
    gradient-free (SPSA, COBYLA, Powell: the adjoint ones are refused); the readout is
    ``shots`` outcomes of a run with Aer's MPS log, whose truncation
    (:class:`~hqcnbv.quantum.engines.aer_mps.MPSTruncation`) is ``diagnostics["mps"]`` beside
    the engine's options (the round's ``solver_diagnostics``); ``p_optimum`` is then None (it
    needs the table).

    Counting: ``n_evaluations`` is the number of assignments whose ``J`` the readout looks up
    (``shots``). On hardware each energy evaluation would itself be estimated from ``shots``
    outcomes, so ``diagnostics["cost_evaluations"] = (n_energy_evaluations + 1) shots`` is
    the circuit's cost-evaluation count at equal footing with the classical solvers (the
    control "random at equal cost evaluations" draws that many).
    """
    o = options or CircuitOptions()
    mps = isinstance(engine, MPSEngine)
    if mps:
        _, problem, start, _ = mps_problem(cost, o, rng, engine)
        prepared: Any = problem
    else:
        _, prepared, start, unit = circuit_problem(cost, o, rng, engine)
    if optimizer is None:
        if mps and o.optimizer in ADJOINT_ONLY:
            raise ConfigError(f"optimizer {o.optimizer!r} needs the statevector engine's "
                              "adjoint gradients; engine 'aer-mps' samples its energies (use "
                              "spsa, adaptive-spsa, cobyla or powell)", field="optimizer")
        opts: dict[str, Any] = {"iterations": o.iterations}
        if o.optimizer.startswith("adam"):
            opts["learning_rate"] = o.learning_rate
        optimizer = make_optimizer(o.optimizer, opts)
    res = optimizer.minimize(prepared, start, rng=rng)
    theta = res.x_array
    extra: dict[str, Any] = {}
    if mps:
        outcomes = problem.outcomes(theta[None, :], o.shots, log=True)[0]
        distinct = np.unique(outcomes)
        j = np.asarray(cost.evaluate(index_assignment(distinct, cost.n_robots, cost.bits)))
        best = int(distinct[int(np.argmin(j))])
        p_optimum: float | None = None
        assert problem.last_truncation is not None
        extra["mps"] = {**engine.options.to_dict(), **problem.last_truncation.to_dict()}
    else:
        probs = np.asarray(prepared.probabilities(theta), dtype=np.float64)
        outcomes = rng.choice(probs.size, size=o.shots, p=probs / probs.sum())
        distinct = np.unique(outcomes)
        best = int(distinct[int(np.argmin(unit.values[distinct]))])
        argmin = unit.argmin
        p_optimum = float(probs[unit.values <= unit.values[argmin]].sum())
    x = tuple(int(c) for c in index_assignment(best, cost.n_robots, cost.bits))
    n_energy = int(res.n_evaluations)
    return TeamSolution(o.name, x, float(cost.evaluate(x)), o.shots, diagnostics={
        "n_energy_evaluations": n_energy, "n_iterations": int(res.n_iterations),
        "final_objective": float(res.fun), "p_optimum": p_optimum,
        "n_distinct_shots": int(distinct.size),
        "cost_evaluations": (n_energy + 1) * o.shots, "n_qubits": cost.n_qubits,
        **o.to_dict(), **extra})
