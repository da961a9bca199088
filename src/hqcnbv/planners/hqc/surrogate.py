"""The ``surrogate`` formulation: the paper's section-4.2 Hamiltonian and decoding, one step per
call of Algorithm 1."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.hqc.circuit import Circuit, engine_info
from hqcnbv.planners.hqc.decoding import clip_move, decode, move_code_order, ranked_move
from hqcnbv.planners.hqc.features import Features, compute_features
from hqcnbv.planners.hqc.hamiltonian import build_hamiltonian, pauli_terms
from hqcnbv.planners.hqc.options import HQCOptions, record_of
from hqcnbv.quantum.ansatz import initial_parameters
from hqcnbv.quantum.diagonal import diagonal_of
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.exact import ground_energy
from hqcnbv.quantum.readout import read_out, sample_counts

__all__ = ["SurrogateStep"]


class SurrogateStep:
    """The surrogate formulation's planning step.

    Parameters
    ----------
    options : HQCOptions
        The planner's options; the formulation's own are its ``surrogate`` record
        (:attr:`spec`).
    circuit : Circuit
        The planner's circuit (its paper-layout ansatz, or the exact control).

    Notes
    -----
    Per step: features from the map ``M`` and the pose -> Hamiltonian ``H`` (five components)
    -> ``theta_0`` from the planner's generator -> minimise ``<psi(theta)|H|psi(theta)>`` for
    ``N_iter`` iterations -> sample shots from ``P(x)`` -> the readout -> DecodeParameters ->
    :class:`Proposal`; the loop validates the trajectory and applies the classical fallback.
    The ansatz depends only on the layout, variant and depth, so it is built once (Algorithm 1
    rebuilds the same circuit every step). With the exact control no optimisation runs: the
    shots are drawn from the exact ground state of ``H`` (a uniform mixture over a degenerate
    ground space, :class:`~hqcnbv.quantum.exact.ExactSolver`).
    """

    name = "surrogate"

    def __init__(self, options: HQCOptions, circuit: Circuit):
        self.options = options
        self.spec = record_of(options.surrogate, "surrogate")
        self.circuit = circuit
        self.layout = QubitLayout.paper(options.q_p)
        self.tables = self.spec.decode
        # check the tables fit the layout now (ConfigError naming the table)
        self.tables.step_table(self.layout)
        self.tables.offset_table(self.layout)
        self.tables.heading_table(self.layout)
        self._rng = np.random.default_rng(0)

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self._rng = rng

    def features(self, obs: Observation) -> Features:
        """The map features of this observation."""
        return compute_features(np.asarray(obs.map), obs.pose, obs.context,
                                options=self.spec.features, layout=self.layout,
                                tables=self.tables)

    def hamiltonian(self, f: Features) -> SparsePauliOp:
        """The cost Hamiltonian for features ``f``."""
        o = self.spec
        return build_hamiltonian(f, variant=o.hamiltonian, weights=o.weights,
                                 layout=self.layout, structure=o.structure)

    def move_code_order(self, h: SparsePauliOp) -> list[int]:
        """:func:`~hqcnbv.planners.hqc.decoding.move_code_order` on this step's layout."""
        return move_code_order(h, self.layout)

    def solve(self, h: SparsePauliOp
              ) -> tuple[dict[str, int], NDArray[np.float64], dict[str, Any]]:
        """Optimise and sample: ``(counts, probabilities, diagnostics)``."""
        o, rng, c = self.options, self._rng, self.circuit
        diag: dict[str, Any] = {"engine": o.engine, "optimizer": o.optimizer}
        if c.exact:
            energy, _state = c.optimizer.solve(h)
            probs = np.asarray(c.optimizer.ground_space_probabilities(h), dtype=np.float64)
            counts = sample_counts(probs, o.shots, rng)
            diag.update(final_energy=float(energy), cost_trace=[], n_evaluations=0,
                        n_iterations=0)
            return counts, probs, diag
        assert c.ansatz is not None
        prepared = c.engine.prepare(c.ansatz, h, rng=rng)
        theta0 = initial_parameters(c.ansatz, rng, scale=o.init_scale)
        res = c.optimizer.minimize(prepared.energies, theta0, rng=rng)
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
        """Propose the next viewpoint (see the class notes)."""
        o = self.options
        f = self.features(obs)
        if not f.frontier:
            return Proposal(obs.pose, done=True,
                            diagnostics={"features": f.to_dict(), "reason": "no frontier"})
        h = self.hamiltonian(f)
        counts, probs, diag = self.solve(h)
        bitstring, count = read_out(counts, o.readout)
        dec = decode(bitstring, obs.pose, layout=self.layout, tables=self.tables)
        target = dec.target
        clipped = False
        ranked: dict[str, Any] = {}
        if self.spec.decode_mode == "ranked":
            target, ranked = ranked_move(dec, f.candidates, self.move_code_order(h),
                                         self.layout)
        elif self.spec.clip:
            target, clipped = clip_move(obs.map, obs.pose, target, obs.context.motion,
                                        margin=self.spec.features.margin)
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
        if self.spec.reference_ground:
            diag["ground_energy"] = float(ground_energy(h))
        return Proposal(target, diagnostics=diag)
