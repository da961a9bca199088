"""The circuit solver of the candidate formulations: ``H_J`` on the planner's circuit."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.hqc.circuit import Circuit, engine_info
from hqcnbv.planners.hqc.objective.solve import Solution
from hqcnbv.planners.hqc.options import QAOA, HQCOptions, record_of
from hqcnbv.quantum.ansatz import initial_parameters
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.objectives import CVaR, Expectation
from hqcnbv.quantum.optimizers.base import evaluation_budget
from hqcnbv.quantum.qaoa import build_qaoa, qaoa_initial_parameters
from hqcnbv.quantum.readout import read_out

__all__ = ["CircuitSolver", "objective_of"]


def objective_of(alpha: float | None, final_alpha: float | None,
                 optimizer: Any) -> Expectation | CVaR:
    """The VQE's objective: ``<J>`` (``alpha=None``), CVaR_alpha, or CVaR with the alpha
    schedule ending at the optimizer's last evaluation."""
    if alpha is None:
        return Expectation()
    if final_alpha is None or final_alpha == alpha:
        return CVaR(alpha=alpha)
    return CVaR(alpha=alpha, final_alpha=final_alpha,
                horizon=evaluation_budget(optimizer) or 1)


class CircuitSolver:
    """Optimise a circuit on ``H_J`` and read the decision out of its shots.

    Parameters
    ----------
    circuit : Circuit
        The ansatz (``None``: QAOA, built per cost), engine and optimizer, built once.
    options : HQCOptions
        Shots, readout, ``init_scale``, ``layers`` and the CVaR options of ``objective``.

    Notes
    -----
    ``J`` becomes ``H_J = sum_x J(x)|x><x|`` (a :class:`~hqcnbv.quantum.diagonal.DiagonalCost`,
    rescaled to ``[0, 1]`` by :meth:`~hqcnbv.quantum.diagonal.DiagonalCost.unit`: same order,
    argmin and CVaR tails, one scale at every step); the diagonal engines need no Pauli form.
    The paper's parameter-centric ansatz runs on the code's qubits, its groups re-read as bits
    of the code (dir, dist, adj the position code's, most significant first; orient the
    heading code's), or QAOA with ``p = layers`` started on its linear ramp. The objective is
    ``<J>`` or CVaR_alpha (optionally with an alpha schedule over the optimizer's
    evaluations); ``theta_0`` is a fresh draw or, with ``warm_start``, the previous step's
    optimum. The readout decides from ``shots`` samples (:func:`~hqcnbv.quantum.readout.read_out`).
    """

    def __init__(self, circuit: Circuit, options: HQCOptions):
        self.circuit = circuit
        self.options = options
        self.spec = record_of(options.objective, "objective")

    def solve(self, cost: DiagonalCost, theta0: NDArray[np.float64] | None,
              rng: np.random.Generator) -> tuple[Solution, float]:
        """Optimise from ``theta0`` (``None``: a fresh draw) and read out; the solution and
        the readout's time [s]."""
        o = self.options
        optimizer = self.circuit.optimizer
        oo = self.spec
        objective = objective_of(oo.cvar_alpha, oo.cvar_final_alpha, optimizer)
        diagonal = cost.unit()
        ansatz: Any
        if o.ansatz == QAOA:
            ansatz = build_qaoa(diagonal, o.layers)
            fresh = qaoa_initial_parameters(ansatz)
        else:
            ansatz = self.circuit.ansatz
            fresh = None
        prepared = self.circuit.engine.prepare(ansatz, diagonal, rng=rng, objective=objective)
        warm = theta0 is not None and theta0.shape == (ansatz.n_params,)
        if warm:
            start = theta0
        elif fresh is not None:
            start = fresh
        else:
            start = initial_parameters(ansatz, rng, scale=o.init_scale)
        res = optimizer.minimize(prepared.energies, start, rng=rng)
        theta = res.x_array
        t0 = time.perf_counter()
        counts = prepared.sample(theta, o.shots, rng)
        bitstring, count = read_out(counts, o.readout, cost)
        code = int(bitstring, 2)
        t_read = time.perf_counter() - t0
        probs = np.asarray(prepared.probabilities(theta), dtype=np.float64)
        best = cost.argmin
        ties = cost.values <= cost.values[best]
        diag: dict[str, Any] = {
            "engine": o.engine, "optimizer": o.optimizer, "objective": objective.to_dict(),
            "objective_name": objective.name, "final_objective": float(res.fun),
            "expectation": float(probs @ cost.values),
            "unit_scale": float(np.ptp(cost.values)),
            "n_evaluations": int(res.n_evaluations),
            "n_iterations": int(res.n_iterations), "message": res.message,
            "count": count, "frequency": count / o.shots,
            "probability": float(probs[code]), "p_argmin_ties": float(probs[ties].sum()),
            "n_distinct_shots": len(counts), "warm": bool(warm),
        }
        info = engine_info(prepared)
        if info is not None:
            diag["engine_info"] = info
        return Solution(code, float(probs[best]), theta, diag), t_read
