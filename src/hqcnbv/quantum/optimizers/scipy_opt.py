"""``cobyla`` and ``powell``: scipy.optimize.minimize baselines with an exact evaluation budget
(:class:`ScipyOptions`'s Notes), one parameter vector per call.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_real
from hqcnbv.quantum.optimizers.base import (
    BatchObjective,
    BudgetExhausted,
    CountedObjective,
    OptimizeResult,
    as_start_point,
)

__all__ = ["ScipyOptions", "Cobyla", "Powell"]


@dataclass(frozen=True)
class ScipyOptions(OptionsMixin):
    """Options of the scipy baselines.

    Parameters
    ----------
    iterations : int
        Budget in SPSA iterations (``3 * iterations + 1`` evaluations) when
        ``max_evaluations`` is None.
    max_evaluations : int or None
        Evaluation budget.
    rhobeg : float
        COBYLA's initial trust-region radius [rad] (ignored by Powell).
    tol : float or None
        scipy's termination tolerance.

    Notes
    -----
    Neither method batches: every call passes one parameter vector (a ``(1, P)`` batch) to the
    objective. The budget is ``max_evaluations`` objective evaluations, by default
    ``3 * iterations + 1`` (the evaluations plain SPSA spends on ``iterations`` iterations without
    its calibration), so that ``{"iterations": N}`` means a comparable budget for every optimizer.
    The budget is enforced by the counting wrapper itself (scipy's own ``maxiter``/``maxfev`` are
    also set, but Powell may overrun them inside a line search): when it is spent, the search
    stops and the best point evaluated so far is returned. Hence, exactly,
    ``n_evaluations = min(evaluations scipy asked for, max_evaluations)``, and no extra final
    evaluation is made (``x`` is always a point that was evaluated; ``fun`` is its energy).

    * ``x``: the best evaluated point (what scipy returns; not the last iterate).
    * ``cost_trace``: the running best energy after each evaluation (length ``n_evaluations``).
    * ``n_iterations``: number of scipy callback calls (scipy's iterations).
    * ``learning_rates``: empty.

    Defaults: ``iterations = 150``; ``rhobeg = 1.0`` [rad] is scipy's default; ``tol = None`` is
    scipy's default tolerance.
    """

    iterations: int = 150
    max_evaluations: int | None = None
    rhobeg: float = 1.0
    tol: float | None = None

    def __post_init__(self) -> None:
        check_count(self.iterations, "iterations", minimum=1, limit="max_iterations")
        if self.max_evaluations is not None:
            check_count(self.max_evaluations, "max_evaluations", minimum=1,
                        limit="max_iterations")
        check_real(self.rhobeg, "rhobeg", low=0.0, low_open=True)
        if self.tol is not None:
            check_real(self.tol, "tol", low=0.0, low_open=True)

    @property
    def budget(self) -> int:
        """The evaluation budget actually used."""
        return (3 * self.iterations + 1 if self.max_evaluations is None
                else int(self.max_evaluations))


class _ScipyBase:
    name = "scipy"
    method = ""
    Options = ScipyOptions

    def __init__(self, options: ScipyOptions | None = None):
        self.options = options or ScipyOptions()

    @property
    def evaluation_budget(self) -> int:
        """The evaluation budget (an upper bound: scipy may stop earlier)."""
        return self.options.budget

    def _scipy_options(self, budget: int) -> dict[str, Any]:
        raise NotImplementedError

    def minimize(self, fun: BatchObjective, x0: NDArray[np.float64], *,
                 rng: np.random.Generator) -> OptimizeResult:
        """Minimise ``fun`` from ``x0`` (deterministic; ``rng`` is accepted and unused)."""
        x = as_start_point(x0)
        budget = self.options.budget
        obj = CountedObjective(fun, x.shape[0], max_evaluations=budget)
        trace: list[float] = []
        n_iter = [0]

        def f(theta: NDArray[np.float64]) -> float:
            v = obj.one(np.asarray(theta, dtype=np.float64))
            trace.append(obj.best_f)
            return v

        def callback(*_: Any) -> None:
            n_iter[0] += 1

        try:
            res = scipy.optimize.minimize(f, x, method=self.method, tol=self.options.tol,
                                          callback=callback,
                                          options=self._scipy_options(budget))
            message = f"{self.name}: {res.message}"
        except BudgetExhausted:
            message = f"{self.name}: evaluation budget of {budget} spent"
        if obj.best_x is None:  # cannot happen: scipy evaluates x0 first
            raise RuntimeError(f"{self.name} made no evaluation")
        return OptimizeResult(x=tuple(obj.best_x), fun=obj.best_f,
                              n_evaluations=obj.n_evaluations, n_iterations=n_iter[0],
                              cost_trace=tuple(trace), message=message)


class Cobyla(_ScipyBase):
    """scipy's COBYLA (PRIMA) with an exact evaluation budget."""

    name = "cobyla"
    method = "COBYLA"

    def _scipy_options(self, budget: int) -> dict[str, Any]:
        return {"maxiter": budget, "rhobeg": self.options.rhobeg}


class Powell(_ScipyBase):
    """scipy's modified Powell method with an exact evaluation budget."""

    name = "powell"
    method = "Powell"

    def _scipy_options(self, budget: int) -> dict[str, Any]:
        return {"maxfev": budget}
