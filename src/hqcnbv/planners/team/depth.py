"""The team circuits compiled for an IBM device: depth and gate counts of the register ansatz
and of QAOA with its cost layer as diagonal gates (:func:`team_circuit_depths`)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.circuit import QuantumCircuit

from hqcnbv.errors import ConfigError
from hqcnbv.planners.team.cost import MAX_TABLE_QUBITS, TeamCost, index_assignment
from hqcnbv.planners.team.phases import TeamQAOA, team_qaoa
from hqcnbv.quantum.qaoa import qaoa_initial_parameters
from hqcnbv.quantum.registers import build_register_ansatz
from hqcnbv.quantum.uniform_registers import uniform_layout

__all__ = ["compiled_counts", "team_circuit_depths", "sum_terms_table"]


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
    start, the cost layer as one diagonal gate per term of
    :func:`~hqcnbv.planners.team.phases.phase_terms` (``2 b`` qubits per robot pair), which
    the transpiler synthesises exactly. ``J`` is not quadratic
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
