"""The ``hqc`` planner: HQC-NBV, the paper's Algorithm 1 (one planning step per call).

Per step: features from the map ``M`` and the pose -> Hamiltonian ``H`` (five components) ->
ansatz ``U(theta)`` -> ``theta_0`` from the planner's generator -> minimise
``<psi(theta)|H|psi(theta)>`` for ``N_iter`` iterations -> sample shots from ``P(x)`` ->
MajorityVote -> DecodeParameters -> :class:`Proposal`. The loop validates the trajectory and
applies the classical fallback.

The ansatz depends only on the layout, variant and depth, so it is built once per planner
(Algorithm 1 rebuilds the same circuit every step). With ``optimizer="exact"`` no
optimisation runs: the shots are drawn from the exact ground state of ``H`` (a uniform
mixture over a degenerate ground space, :class:`~hqcnbv.quantum.exact.ExactSolver`) instead of
a variational state.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.hqc.decoding import clip_move, decode, move_code_order, ranked_move
from hqcnbv.planners.hqc.features import Features, compute_features
from hqcnbv.planners.hqc.hamiltonian import build_hamiltonian, pauli_terms
from hqcnbv.planners.hqc.lookahead.step import LookaheadStep
from hqcnbv.planners.hqc.objective.options import VQE
from hqcnbv.planners.hqc.objective.step import ObjectiveStep
from hqcnbv.planners.hqc.objective.vqe import CircuitSolver, engine_info
from hqcnbv.planners.hqc.options import (
    EXACT,
    LOOKAHEAD,
    QAOA,
    TUNED_ADAPTIVE_SPSA,
    HQCOptions,
    objective_default,
)
from hqcnbv.quantum.ansatz import Ansatz, build_ansatz, initial_parameters
from hqcnbv.quantum.diagonal import diagonal_of
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.exact import ExactOptions, ExactSolver, ground_energy
from hqcnbv.quantum.optimizers import make_optimizer
from hqcnbv.quantum.readout import read_out, sample_counts
from hqcnbv.quantum.registers import RegisterLayout, build_register_ansatz, code_layout

__all__ = ["HQCPlanner"]


class HQCPlanner:
    """HQC-NBV: a variational circuit minimising a map-derived Hamiltonian picks the next view.

    Parameters
    ----------
    options : HQCOptions, optional
    """

    name = "hqc"
    Options = HQCOptions

    def __init__(self, options: HQCOptions | None = None):
        self.options = options or HQCOptions()
        o = self.options
        self.layout = QubitLayout.paper(o.q_p)
        self.tables = o.decode
        # check the tables fit the layout now (ConfigError naming the table)
        self.tables.step_table(self.layout)
        self.tables.offset_table(self.layout)
        self.tables.heading_table(self.layout)
        if o.optimizer_options is not None:
            opt_opts = dict(o.optimizer_options)
        elif o.formulation in ("objective", LOOKAHEAD):
            opt_opts = objective_default("optimizer_options", o.engine, o.optimizer)
        else:
            opt_opts = dict(TUNED_ADAPTIVE_SPSA if o.optimizer == "adaptive-spsa" else {})
        self.optimizer: Any
        if o.optimizer == EXACT:
            self.optimizer = ExactSolver(ExactOptions.from_dict(opt_opts,
                                                                source="optimizer exact"))
        else:
            opt_opts.setdefault("iterations", o.iterations)
            self.optimizer = make_optimizer(o.optimizer, opt_opts)
        self._ansatz: Ansatz | None = None
        self._engine: Any = None
        self._rng = np.random.default_rng(0)
        self._context: PlanningContext | None = None
        self.objective: ObjectiveStep | None = (
            ObjectiveStep(o, self._circuit_solver()) if o.formulation == "objective"
            else LookaheadStep(o, self._circuit_solver()) if o.formulation == LOOKAHEAD
            else None)

    def _circuit_solver(self) -> CircuitSolver | None:
        """The objective formulation's circuit solver (``None`` for the controls)."""
        return CircuitSolver(self) if self.options.objective.solver == VQE else None

    @property
    def ansatz(self) -> Ansatz:
        """The variational circuit (built once; QAOA's belongs to each step's cost and is
        built by the objective formulation's circuit solver)."""
        if self.options.ansatz == QAOA:
            raise AttributeError("a QAOA ansatz belongs to one cost; the circuit solver "
                                 "builds it per step")
        if self._ansatz is None and self.options.formulation == LOOKAHEAD:
            la = self.options.lookahead
            reg = code_layout(la.position_bits, la.heading_bits)
            self._ansatz = build_register_ansatz(RegisterLayout((reg,) * la.horizon),
                                                 entanglers=la.entanglers,
                                                 layers=self.options.layers)
        if self._ansatz is None:
            self._ansatz = build_ansatz(self.layout, variant=self.options.ansatz,
                                        layers=self.options.layers)
        return self._ansatz

    @property
    def engine(self) -> Any:
        """The engine (built once)."""
        if self._engine is None:
            self._engine = make_engine(self.options.engine, dict(self.options.engine_options
                                                                 or {}))
        return self._engine

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self._context = context
        self._rng = np.random.default_rng(rng)
        if self.objective is not None:
            self.objective.reset()

    # -- one step -----------------------------------------------------------------------
    def features(self, obs: Observation) -> Features:
        """The map features of this observation."""
        return compute_features(np.asarray(obs.map), obs.pose, obs.context,
                                options=self.options.features, layout=self.layout,
                                tables=self.tables)

    def hamiltonian(self, f: Features) -> SparsePauliOp:
        """The cost Hamiltonian for features ``f``."""
        o = self.options
        return build_hamiltonian(f, variant=o.hamiltonian, weights=o.weights,
                                 layout=self.layout, structure=o.structure)

    def move_code_order(self, h: SparsePauliOp) -> list[int]:
        """:func:`~hqcnbv.planners.hqc.decoding.move_code_order` on this planner's layout."""
        return move_code_order(h, self.layout)

    def _solve(self, h: SparsePauliOp
               ) -> tuple[dict[str, int], NDArray[np.float64], dict[str, Any]]:
        """Optimise and sample: ``(counts, probabilities, diagnostics)``."""
        o, rng = self.options, self._rng
        diag: dict[str, Any] = {"engine": o.engine, "optimizer": o.optimizer}
        if isinstance(self.optimizer, ExactSolver):
            energy, _state = self.optimizer.solve(h)
            probs = np.asarray(self.optimizer.ground_space_probabilities(h), dtype=np.float64)
            counts = sample_counts(probs, o.shots, rng)
            diag.update(final_energy=float(energy), cost_trace=[], n_evaluations=0,
                        n_iterations=0)
            return counts, probs, diag
        prepared = self.engine.prepare(self.ansatz, h, rng=rng)
        theta0 = initial_parameters(self.ansatz, rng, scale=o.init_scale)
        res = self.optimizer.minimize(prepared.energies, theta0, rng=rng)
        theta = res.x_array
        counts = prepared.sample(theta, o.shots, rng)
        probs = np.asarray(prepared.probabilities(theta), dtype=np.float64)
        diag.update(final_energy=float(res.fun), cost_trace=list(res.cost_trace),
                    n_evaluations=int(res.n_evaluations), n_iterations=int(res.n_iterations),
                    message=res.message)
        info = engine_info(prepared)
        if info is not None:
            diag["engine_info"] = info
        return counts, probs, diag

    def plan(self, obs: Observation) -> Proposal:
        if self.objective is not None:
            return self.objective.plan(obs, self._rng)
        o = self.options
        f = self.features(obs)
        if not f.frontier:
            return Proposal(obs.pose, done=True,
                            diagnostics={"features": f.to_dict(), "reason": "no frontier"})
        h = self.hamiltonian(f)
        counts, probs, diag = self._solve(h)
        bitstring, count = read_out(counts, o.readout)
        dec = decode(bitstring, obs.pose, layout=self.layout, tables=self.tables)
        target = dec.target
        clipped = False
        ranked: dict[str, Any] = {}
        if o.decode_mode == "ranked":
            target, ranked = ranked_move(dec, f.candidates, self.move_code_order(h),
                                         self.layout)
        elif o.clip:
            target, clipped = clip_move(obs.map, obs.pose, target, obs.context.motion,
                                        margin=o.features.margin)
        diag.update(
            hamiltonian=pauli_terms(h),
            features=f.to_dict(),
            bitstring=bitstring,
            count=count,
            frequency=count / o.shots,
            probability=float(probs[int(bitstring, 2)]),
            decoded=dec.to_dict(),
            clipped=clipped,
        )
        if ranked:
            diag["ranked"] = ranked
        # the decision against the noiseless classical minimum of H (its diagonal), ties
        # included, as the objective formulation records it
        zdiag = diagonal_of(h, require_diagonal=False)
        diag["decision_is_argmin"] = bool(zdiag[int(bitstring, 2)] <= zdiag.min() + 1e-12 * max(
            1.0, float(np.abs(zdiag).max())))
        if o.reference_ground:
            diag["ground_energy"] = float(ground_energy(h))
        return Proposal(target, diagnostics=diag)
