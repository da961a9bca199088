"""The circuit solver of the ``objective`` formulation: ``H_J`` on the planner's engine.

``J`` becomes a :class:`~hqcnbv.quantum.diagonal.DiagonalCost` (``H_J = sum_x J(x)|x><x|``;
its exact Pauli-Z form is :func:`~hqcnbv.quantum.diagonal.walsh_pauli_op`, which the diagonal
engines do not need: the statevector engine weights its exact probabilities by ``J``, the
sampling engines look their bitstrings up in ``J``). The planner's ansatz is the paper's
parameter-centric circuit on the same 10 qubits, its groups re-read as bits of the code: dir,
dist and adj are the position code's bits, most significant first (qubits 0-1, 2-3, 4-5),
orient the heading code's (qubits 6-9); or QAOA with ``p = layers``
(:mod:`hqcnbv.quantum.qaoa`, built per step on that step's cost, started on its linear ramp).

The circuit sees ``J`` rescaled to ``[0, 1]`` (:meth:`~.cost.CostTable.unit`: same order,
argmin and CVaR tails, one scale at every step). The objective is the expectation ``<J>`` or
CVaR_alpha (with an optional alpha schedule over the optimizer's evaluations); ``theta_0`` is
drawn as in the surrogate formulation, or, with ``warm_start``, the previous step's optimal
parameters. The readout samples ``shots``
outcomes from the optimised state and decides by majority vote, lowest ``J`` or signs
(:func:`~hqcnbv.planners.hqc.objective.solve.read_out`). What a device engine ran on
(:func:`engine_info`) goes into the step's diagnostics as the surrogate formulation records
it (``engine_info``).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.planners.hqc.objective.cost import CostTable
from hqcnbv.planners.hqc.objective.solve import Solution
from hqcnbv.planners.hqc.options import QAOA
from hqcnbv.quantum.ansatz import initial_parameters
from hqcnbv.quantum.objectives import CVaR, Expectation
from hqcnbv.quantum.optimizers.base import evaluation_budget
from hqcnbv.quantum.qaoa import build_qaoa, qaoa_initial_parameters
from hqcnbv.quantum.readout import read_out

__all__ = ["CircuitSolver", "objective_of", "engine_info"]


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


def engine_info(prepared: Any) -> dict[str, Any] | None:
    """What a prepared problem ran on, from its optional ``info()`` (a device engine's
    backend and version, layout, depth, two-qubit count, shots, job ids); ``None`` without.

    Call it after the problem's last sample: a device records its jobs as they run."""
    info = getattr(prepared, "info", None)
    return dict(info()) if callable(info) else None


class CircuitSolver:
    """Optimise the planner's circuit on ``H_J`` and read the decision out of its shots.

    Parameters
    ----------
    planner : HQCPlanner
        Gives the options, the ansatz, the engine and the optimizer (built once).
    """

    def __init__(self, planner: Any):
        self.planner = planner

    def solve(self, cost: CostTable, theta0: NDArray[np.float64] | None,
              rng: np.random.Generator) -> tuple[Solution, float]:
        """Optimise from ``theta0`` (``None``: a fresh draw) and read out; the solution and
        the readout's time [s]."""
        pl = self.planner
        o = pl.options
        optimizer = pl.optimizer
        oo = o.objective
        objective = objective_of(oo.cvar_alpha, oo.cvar_final_alpha, optimizer)
        diagonal = cost.diagonal.unit()
        ansatz: Any
        if o.ansatz == QAOA:
            ansatz = build_qaoa(diagonal, o.layers)
            fresh = qaoa_initial_parameters(ansatz)
        else:
            ansatz = pl.ansatz
            fresh = None
        prepared = pl.engine.prepare(ansatz, diagonal, rng=rng, objective=objective)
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
        bitstring, count = read_out(counts, o.readout, cost.diagonal)
        code = int(bitstring, 2)
        t_read = time.perf_counter() - t0
        probs = np.asarray(prepared.probabilities(theta), dtype=np.float64)
        best = cost.diagonal.argmin
        ties = cost.j <= cost.j[best]
        diag: dict[str, Any] = {
            "engine": o.engine, "optimizer": o.optimizer, "objective": objective.to_dict(),
            "objective_name": objective.name, "final_objective": float(res.fun),
            "expectation": float(probs @ cost.j), "unit_scale": float(np.ptp(cost.j)),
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
