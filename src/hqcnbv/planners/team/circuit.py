r"""Circuit solvers of the team cost: ``K`` registers of ``b`` qubits, optimised by CVaR-VQE
on the register ansatz or by QAOA (:func:`solve_circuit`), with ``J`` a diagonal table on the
statevector engine and ``J`` of sampled assignments on Aer's MPS method (:func:`mps_problem`,
QAOA's cost layer as one diagonal gate per robot pair, :func:`team_qaoa`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.circuit import QuantumCircuit

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int, check_positive, check_real
from hqcnbv.planners.team.cost import MAX_TABLE_QUBITS, TeamCost, index_assignment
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
           "mps_problem", "TeamQAOA", "team_qaoa", "phase_terms", "team_moments",
           "TeamOutcomeCost", "ADJOINT_ONLY", "MAX_MPS_PAIR_QUBITS", "MAX_MPS_QAOA_ROBOTS",
           "compiled_counts", "team_circuit_depths", "sum_terms_table"]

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


def compiled_counts(circuit: QuantumCircuit, backend: Any, *, optimization_level: int = 3,
                    seed_transpiler: int = 0) -> dict[str, int]:
    """``{"depth", "two_qubit_gates", "gates"}`` of ``circuit`` transpiled for ``backend`` by
    Qiskit's preset pass manager (the ``ibm`` engine's compilation:
    :func:`~hqcnbv.quantum.engines.ibm.compiler.compile_ansatz`, its default level and seed)."""
    from qiskit.transpiler import generate_preset_pass_manager

    pm = generate_preset_pass_manager(optimization_level=optimization_level, backend=backend,
                                      seed_transpiler=seed_transpiler)
    isa = pm.run(circuit)
    ops = [inst for inst in isa.data if inst.operation.name not in ("barrier", "measure")]
    return {"depth": int(isa.depth()), "two_qubit_gates": sum(len(i.qubits) == 2 for i in ops),
            "gates": len(ops)}


def team_circuit_depths(cost: TeamCost, *, backend: str = "fake_torino", layers: int = 2,
                        qaoa_layers: int = 1, optimization_level: int = 3,
                        seed_transpiler: int = 0, full_diagonal: bool = False
                        ) -> dict[str, dict[str, int]]:
    """The team circuits compiled for an IBM backend (:func:`compiled_counts`, by name:
    ``"registers"``, ``"qaoa"`` and, with ``full_diagonal``, ``"qaoa-full-diagonal"``).

    Notes
    -----
    ``"registers"``: the register ansatz with inter-register entanglers and ``layers`` layers
    (its parameters unbound). ``"qaoa"``: QAOA with ``p = qaoa_layers`` at its linear-ramp
    start, the cost layer as one diagonal gate per term of :func:`phase_terms` (``2 b``
    qubits per robot pair), which the transpiler synthesises exactly. ``J`` is not quadratic
    in the bits (a robot's ``u_i`` is a general function of its ``b`` bits, a pair's ``w_ij``
    of ``2 b``), so no RZ/RZZ form exists; ``"qaoa-full-diagonal"`` is the same layer as one
    diagonal gate on all ``K b`` qubits (the table), for comparison.
    """
    from hqcnbv.quantum.engines.ibm.backends import load_backend

    dev = load_backend(backend)
    kw = {"optimization_level": optimization_level, "seed_transpiler": seed_transpiler}
    reg = build_register_ansatz(uniform_layout(cost.n_robots, cost.bits), entanglers="inter",
                                layers=layers)
    out = {"registers": compiled_counts(reg.circuit, dev, **kw)}
    qaoa = team_qaoa(cost, qaoa_layers)
    theta = qaoa_initial_parameters(qaoa)  # type: ignore[arg-type]  # reads .layers
    out["qaoa"] = compiled_counts(qaoa.bind(theta), dev, **kw)
    if full_diagonal:
        whole = TeamQAOA(cost.n_robots, cost.bits, qaoa_layers,
                         (((tuple(range(cost.n_robots))),
                           sum_terms_table(cost, qaoa.terms)),))
        out["qaoa-full-diagonal"] = compiled_counts(whole.bind(theta), dev, **kw)
    return out


def sum_terms_table(cost: TeamCost, terms: tuple[tuple[tuple[int, ...], NDArray[np.float64]],
                                                    ...]) -> NDArray[np.float64]:
    """The terms' sum over every assignment (the table of the phases; ``K b <= 24``)."""
    if cost.n_qubits > MAX_TABLE_QUBITS:
        raise ConfigError(f"{cost.n_qubits} qubits: no table above {MAX_TABLE_QUBITS}",
                          field="n_qubits")
    a = index_assignment(np.arange(1 << cost.n_qubits), cost.n_robots, cost.bits)
    total = np.zeros(1 << cost.n_qubits)
    for robots, f in terms:
        total += f[sum(a[:, r] << (cost.bits * n) for n, r in enumerate(robots))]
    return total
