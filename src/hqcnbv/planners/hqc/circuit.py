"""The variational machinery of an ``hqc`` planner, built once from its options."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hqcnbv.planners.hqc.options import EXACT, LOOKAHEAD, QAOA, HQCOptions, record_of
from hqcnbv.planners.hqc.teamoptions import TEAM
from hqcnbv.quantum.ansatz import Ansatz, build_ansatz
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.engines.aer_mps import MPSEngine
from hqcnbv.quantum.exact import ExactOptions, ExactSolver
from hqcnbv.quantum.optimizers import make_optimizer
from hqcnbv.quantum.registers import RegisterLayout, build_register_ansatz, code_layout

__all__ = ["Circuit", "build_circuit", "engine_info"]


@dataclass(frozen=True, eq=False)
class Circuit:
    """The ansatz, engine and optimizer a formulation runs (one value, shared by its steps).

    Attributes
    ----------
    ansatz : Ansatz or None
        The variational circuit; ``None`` for QAOA, whose circuit belongs to each step's cost,
        and for the team formulation, whose registers are the team's robots.
    engine : Engine
        Energies, probabilities and samples (built once from ``engine_options``).
    optimizer : Optimizer or ExactSolver
        The variational optimizer, or the exact ground-state control.
    """

    ansatz: Ansatz | None
    engine: Any
    optimizer: Any

    @property
    def exact(self) -> bool:
        """The optimizer is the exact ground-state control (no variational state)."""
        return isinstance(self.optimizer, ExactSolver)


def _ansatz(o: HQCOptions) -> Ansatz | None:
    if o.ansatz == QAOA or o.formulation == TEAM:
        return None
    if o.formulation == LOOKAHEAD:
        la = record_of(o.lookahead, "lookahead")
        reg = code_layout(la.position_bits, la.heading_bits)
        return build_register_ansatz(RegisterLayout((reg,) * la.horizon),
                                     entanglers=la.entanglers, layers=o.layers)
    return build_ansatz(QubitLayout.paper(o.q_p), variant=o.ansatz, layers=o.layers)


def build_circuit(o: HQCOptions) -> Circuit:
    """The circuit of options ``o``: the formulation's ansatz, the engine from its resolved
    options (:attr:`HQCOptions.engine_config`) and the optimizer or exact solver from
    :attr:`HQCOptions.optimizer_config`."""
    opt_opts = dict(o.optimizer_config)
    optimizer: Any
    if o.optimizer == EXACT:
        optimizer = ExactSolver(ExactOptions.from_dict(opt_opts, source="optimizer exact"))
    else:
        opt_opts.setdefault("iterations", o.iterations)
        optimizer = make_optimizer(o.optimizer, opt_opts)
    engine = (MPSEngine(o.engine_config) if o.engine == MPSEngine.name
              else make_engine(o.engine, o.engine_config))
    return Circuit(ansatz=_ansatz(o), engine=engine, optimizer=optimizer)


def engine_info(prepared: Any) -> dict[str, Any] | None:
    """What a prepared problem ran on, from its optional ``info()`` (a device engine's
    backend and version, layout, depth, two-qubit count, shots, job ids); ``None`` without.

    Call it after the problem's last sample: a device records its jobs as they run."""
    info = getattr(prepared, "info", None)
    return dict(info()) if callable(info) else None
