"""The ansatz on a device: transpiled once (:func:`compile_ansatz`), laid out, with its
measurement circuits (:class:`CompiledAnsatz`), and the noiseless check that the compiled
circuit gives the logical energy (:func:`compiled_energy`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.circuit import ClassicalRegister, QuantumCircuit
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.ansatz import Ansatz

__all__ = ["CompiledAnsatz", "compile_ansatz", "compile_best", "structure_key",
           "unsupported_operations", "laid_out_observable", "active_qubits", "compact_circuit",
           "compiled_energy", "NON_GATES"]

#: Instructions that are not gates (no error, no time on the fast path's count).
NON_GATES: frozenset[str] = frozenset({"barrier", "measure", "delay", "reset"})


def structure_key(circuit: QuantumCircuit) -> tuple[Any, ...]:
    """A hashable description of a circuit's gates, qubits and (symbolic) parameters."""
    return (circuit.num_qubits, tuple(
        (inst.operation.name, tuple(circuit.find_bit(q).index for q in inst.qubits),
         tuple(str(p) for p in inst.operation.params)) for inst in circuit.data))


@dataclass(frozen=True, eq=False)
class CompiledAnsatz:
    """An ansatz transpiled for one backend (Notes).

    Attributes
    ----------
    circuit : QuantumCircuit
        The ISA circuit on the backend's qubits, parameterised by the ansatz's parameters,
        without measurements.
    parameters : tuple
        The ansatz's parameters in order (``theta[j]`` binds ``parameters[j]``).
    initial_layout, final_layout : tuple of int
        Physical qubit of logical qubit ``i`` before and after the circuit (routing permutes).
    gate_counts : dict
        Native operation -> count.
    depth : int
        Depth of the ISA circuit (without measurements).
    two_qubit_gates : int
    gate_errors : ndarray, shape (G,)
        Calibrated error of every compiled gate (``rz`` is virtual: 0).
    gate_qubits : tuple of tuple of int
        Physical qubits of every compiled gate (same order as ``gate_errors``).
    backend, optimization_level, seed_transpiler : str, int, int
        How it was compiled.

    Notes
    -----
    Holds the circuit, the layout (where each logical qubit starts and ends after routing), depth
    and gate counts, and the calibrated error of every compiled gate (the fast path's fidelity
    estimate). A measurement group's circuit (:meth:`measurement_circuit`) appends the basis
    change on the final physical qubits in native gates, ``H ~ rz(pi/2) sx rz(pi/2)`` and
    ``H S^dagger ~ sx rz(pi/2)`` (equal up to a global phase), and measures physical qubit
    ``final_layout[i]`` into classical bit ``i``, so outcomes are indexed by logical qubit (qubit
    ``i`` in bit ``i``) whatever the routing did. Observables are mapped with
    ``SparsePauliOp.apply_layout`` (:func:`laid_out_observable`).
    """

    circuit: QuantumCircuit
    parameters: tuple[Any, ...]
    initial_layout: tuple[int, ...]
    final_layout: tuple[int, ...]
    gate_counts: dict[str, int]
    depth: int
    two_qubit_gates: int
    gate_errors: NDArray[np.float64]
    gate_qubits: tuple[tuple[int, ...], ...]
    backend: str
    optimization_level: int
    seed_transpiler: int
    _measured: dict[str, QuantumCircuit] = field(default_factory=dict, repr=False)

    @property
    def n_qubits(self) -> int:
        """Logical qubits ``n``."""
        return len(self.final_layout)

    def measurement_circuit(self, basis: str) -> QuantumCircuit:
        """The ISA circuit + native basis change (``basis[i]`` for logical qubit ``i``:
        ``Z``, ``X`` or ``Y``) + measurement of logical qubit ``i`` into bit ``i`` (register
        ``meas``). Built once per basis."""
        if len(basis) != self.n_qubits or set(basis) - set("XYZ"):
            raise ConfigError(f"basis must be {self.n_qubits} of X, Y, Z, got {basis!r}",
                              field="basis")
        if basis not in self._measured:
            qc = self.circuit.copy()
            creg = ClassicalRegister(self.n_qubits, "meas")
            qc.add_register(creg)
            for i, c in enumerate(basis):
                p = self.final_layout[i]
                if c == "X":
                    qc.rz(math.pi / 2, p)
                    qc.sx(p)
                    qc.rz(math.pi / 2, p)
                elif c == "Y":
                    qc.sx(p)
                    qc.rz(math.pi / 2, p)
            for i, p in enumerate(self.final_layout):
                qc.measure(p, creg[i])
            self._measured[basis] = qc
        return self._measured[basis]

    def calibration_circuits(self) -> tuple[QuantumCircuit, QuantumCircuit]:
        """All-0 and all-1 (``x`` on every measured qubit) measured like the groups (logical
        qubit ``i`` into bit ``i``): the assignment matrices' calibration."""
        out = []
        for ones in (False, True):
            qc = QuantumCircuit(self.circuit.num_qubits)
            creg = ClassicalRegister(self.n_qubits, "meas")
            qc.add_register(creg)
            for i, p in enumerate(self.final_layout):
                if ones:
                    qc.x(p)
                qc.measure(p, creg[i])
            out.append(qc)
        return out[0], out[1]

    def bind(self, theta: NDArray[np.float64], circuit: QuantumCircuit | None = None
             ) -> QuantumCircuit:
        """``circuit`` (default: the unmeasured ISA circuit) with ``theta`` bound."""
        qc = self.circuit if circuit is None else circuit
        return qc.assign_parameters(dict(zip(self.parameters, np.asarray(theta).tolist(),
                                             strict=True)))

    def info(self) -> dict[str, Any]:
        """Layout, depth and gate counts for the diagnostics."""
        return {"layout": {"initial": list(self.initial_layout),
                           "final": list(self.final_layout)},
                "depth": self.depth, "two_qubit_gates": self.two_qubit_gates,
                "gate_counts": dict(self.gate_counts),
                "optimization_level": self.optimization_level,
                "seed_transpiler": self.seed_transpiler}


def _gate_table(circuit: QuantumCircuit, target: Any
                ) -> tuple[NDArray[np.float64], tuple[tuple[int, ...], ...]]:
    errors: list[float] = []
    qubits: list[tuple[int, ...]] = []
    for inst in circuit.data:
        name = inst.operation.name
        if name in NON_GATES:
            continue
        qargs = tuple(circuit.find_bit(q).index for q in inst.qubits)
        props = target[name].get(qargs) if name in target.operation_names else None
        errors.append(float(props.error) if props is not None and props.error is not None
                      else 0.0)
        qubits.append(qargs)
    return np.array(errors, dtype=np.float64), tuple(qubits)


def unsupported_operations(circuit: QuantumCircuit, target: Any) -> list[tuple[str, tuple[int,
                                                                                          ...]]]:
    """Every ``(operation, physical qubits)`` of ``circuit`` that ``target`` does not
    support (barriers excepted); empty for an ISA circuit."""
    bad = []
    for inst in circuit.data:
        name = inst.operation.name
        if name == "barrier":
            continue
        qargs = tuple(circuit.find_bit(q).index for q in inst.qubits)
        if not target.instruction_supported(name, qargs):
            bad.append((name, qargs))
    return bad


def compile_ansatz(ansatz: Ansatz, backend: Any, *, optimization_level: int = 2,
                   seed_transpiler: int = 0) -> CompiledAnsatz:
    """Transpile ``ansatz`` for ``backend`` (preset pass manager; Notes).

    Raises
    ------
    ConfigError
        If the backend has fewer qubits than the ansatz, or the basis change gates
        (``rz``, ``sx``) are not native on a measured qubit.

    Notes
    -----
    Runs Qiskit's preset pass manager (``generate_preset_pass_manager``) on the parameterised,
    unmeasured ansatz and keeps the ISA circuit with its parameters, so each evaluation only binds
    numbers.
    """
    from qiskit.transpiler import generate_preset_pass_manager

    n = ansatz.n_qubits
    if backend.num_qubits < n:
        raise ConfigError(f"{backend.name} has {backend.num_qubits} qubits, the ansatz needs "
                          f"{n}", field="backend")
    pm = generate_preset_pass_manager(optimization_level=optimization_level, backend=backend,
                                      seed_transpiler=seed_transpiler)
    isa = pm.run(ansatz.circuit)
    layout = isa.layout
    initial = tuple(int(q) for q in layout.initial_index_layout(filter_ancillas=True))
    final = tuple(int(q) for q in layout.final_index_layout(filter_ancillas=True))
    target = backend.target
    for p in final:
        for gate in ("rz", "sx"):
            if not target.instruction_supported(gate, (p,)):
                raise ConfigError(f"{gate} is not native on qubit {p} of {backend.name} (the "
                                  "measurement basis change needs rz and sx)", field="backend")
    counts = {str(k): int(v) for k, v in isa.count_ops().items() if k != "barrier"}
    two = sum(1 for inst in isa.data if len(inst.qubits) == 2
              and inst.operation.name not in NON_GATES)
    errors, qubits = _gate_table(isa, target)
    by_name = {p.name: p for p in isa.parameters}
    params = tuple(by_name[p.name] for p in ansatz.parameters if p.name in by_name)
    if len(params) != ansatz.n_params:
        raise ConfigError(f"the transpiler dropped {ansatz.n_params - len(params)} of the "
                          "ansatz's parameters", field="optimization_level")
    return CompiledAnsatz(isa, params, initial, final, counts, int(isa.depth()), two, errors,
                          qubits, str(backend.name), optimization_level, seed_transpiler)


def compile_best(ansatz: Ansatz, backend: Any, *, optimization_level: int = 3,
                 seed_transpiler: int = 0, trials: int = 1) -> CompiledAnsatz:
    """:func:`compile_ansatz` with ``trials`` consecutive transpiler seeds; the circuit of
    highest estimated success probability ``prod(1 - e_g)`` wins (then fewest two-qubit
    gates, then the lowest seed)."""
    best: CompiledAnsatz | None = None
    best_key: tuple[float, int] | None = None
    for seed in range(seed_transpiler, seed_transpiler + trials):
        c = compile_ansatz(ansatz, backend, optimization_level=optimization_level,
                           seed_transpiler=seed)
        key = (-float(np.prod(1.0 - np.clip(c.gate_errors, 0.0, 1.0))), c.two_qubit_gates)
        if best_key is None or key < best_key:
            best, best_key = c, key
    assert best is not None
    return best


def laid_out_observable(hamiltonian: SparsePauliOp, compiled: CompiledAnsatz) -> SparsePauliOp:
    """``hamiltonian`` on the backend's qubits (``SparsePauliOp.apply_layout``)."""
    return hamiltonian.apply_layout(compiled.circuit.layout)


def active_qubits(circuit: QuantumCircuit) -> tuple[int, ...]:
    """Physical qubits an operation of ``circuit`` touches, increasing."""
    used = {circuit.find_bit(q).index for inst in circuit.data
            if inst.operation.name != "barrier" for q in inst.qubits}
    return tuple(sorted(used))


def compact_circuit(circuit: QuantumCircuit, qubits: tuple[int, ...]) -> QuantumCircuit:
    """``circuit`` on ``qubits`` only (physical ``qubits[j]`` becomes qubit ``j``); every
    operation must act inside ``qubits``. Measurements and barriers are dropped."""
    index = {q: j for j, q in enumerate(qubits)}
    out = QuantumCircuit(len(qubits), global_phase=circuit.global_phase)
    for inst in circuit.data:
        if inst.operation.name in ("barrier", "measure"):
            continue
        out.append(inst.operation, [index[circuit.find_bit(q).index] for q in inst.qubits])
    return out


def _restrict(op: SparsePauliOp, qubits: tuple[int, ...]) -> SparsePauliOp:
    from qiskit.quantum_info import PauliList

    z = np.asarray(op.paulis.z)
    x = np.asarray(op.paulis.x)
    outside = np.ones(op.num_qubits, dtype=bool)
    outside[list(qubits)] = False
    if (z[:, outside] | x[:, outside]).any():
        raise ConfigError("the observable acts outside the compiled circuit's qubits",
                          field="hamiltonian")
    paulis = PauliList.from_symplectic(z[:, list(qubits)], x[:, list(qubits)],
                                       op.paulis.phase)
    return SparsePauliOp(paulis, op.coeffs)


def compiled_energy(compiled: CompiledAnsatz, hamiltonian: SparsePauliOp,
                    theta: NDArray[np.float64]) -> float:
    """Noiseless ``<H>`` of the compiled, laid-out circuit (Qiskit ``Statevector`` on the
    touched qubits); the reference of the 1e-9 equality with the logical energy.

    Notes
    -----
    The compiled circuit, restricted to the physical qubits it touches, is simulated with Qiskit's
    ``Statevector`` and the laid-out observable restricted to the same qubits is measured on it;
    it equals the logical circuit's energy to rounding (tested to 1e-9).
    """
    from qiskit.quantum_info import Statevector

    qubits = tuple(sorted(set(active_qubits(compiled.circuit)) | set(compiled.final_layout)))
    qc = compact_circuit(compiled.bind(theta), qubits)
    op = _restrict(laid_out_observable(hamiltonian, compiled), qubits)
    return float(np.real(Statevector(qc).expectation_value(op)))
