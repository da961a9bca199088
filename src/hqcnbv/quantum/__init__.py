"""Generic variational-circuit machinery: qubit layout and bits, ansatz, engines, optimizers, the
exact ground-state solver and readout. What turns a map into a Hamiltonian and a measurement
into a view (features, the five-component Hamiltonian, the decode tables) belongs to the
``hqc`` planner, :mod:`hqcnbv.planners.hqc`; this package imports nothing above itself.
"""

from __future__ import annotations

from hqcnbv.quantum.ansatz import (
    ANSATZ_VARIANTS,
    Ansatz,
    build_ansatz,
    initial_parameters,
)
from hqcnbv.quantum.diagonal import DiagonalCost, diagonal_of, walsh_pauli_op
from hqcnbv.quantum.encoding import (
    QubitLayout,
    bits_of,
    bitstring_of,
    group_value,
    index_of_bits,
)
from hqcnbv.quantum.engines import (
    Engine,
    PreparedProblem,
    engine_names,
    make_engine,
    sample_counts,
)
from hqcnbv.quantum.exact import ExactSolver, exact_ground_state, ground_energy
from hqcnbv.quantum.objectives import CVaR, Expectation, Objective, make_objective
from hqcnbv.quantum.optimizers import (
    Optimizer,
    OptimizeResult,
    make_optimizer,
    optimizer_names,
)
from hqcnbv.quantum.qaoa import QAOAAnsatz, build_qaoa, qaoa_initial_parameters

__all__ = [
    "ANSATZ_VARIANTS",
    "Ansatz",
    "build_ansatz",
    "initial_parameters",
    "DiagonalCost",
    "diagonal_of",
    "walsh_pauli_op",
    "CVaR",
    "Expectation",
    "Objective",
    "make_objective",
    "QAOAAnsatz",
    "build_qaoa",
    "qaoa_initial_parameters",
    "QubitLayout",
    "bits_of",
    "bitstring_of",
    "group_value",
    "index_of_bits",
    "Engine",
    "PreparedProblem",
    "engine_names",
    "make_engine",
    "sample_counts",
    "ExactSolver",
    "exact_ground_state",
    "ground_energy",
    "OptimizeResult",
    "Optimizer",
    "make_optimizer",
    "optimizer_names",
]
