"""Gradient-based optimizers: Adam and L-BFGS-B on exact adjoint gradients (``adam-adjoint``,
``lbfgs-adjoint``, simulator only) and Adam on parameter-shift gradients (``adam-shift``,
every engine), each with an exact evaluation count.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int, check_real
from hqcnbv.quantum.optimizers.base import (
    BatchObjective,
    BudgetExhausted,
    CountedObjective,
    OptimizeResult,
    as_start_point,
)

__all__ = ["AdamOptions", "LbfgsOptions", "AdamAdjoint", "LbfgsAdjoint", "AdamShift",
           "gradient_source", "parameter_shift_gradient"]

ValueAndGradient = Callable[[NDArray[np.float64]], tuple[float, NDArray[np.float64]]]


def gradient_source(fun: Any, name: str) -> ValueAndGradient:
    """``fun``'s (or its bound object's) ``value_and_gradient``; ConfigError if none.

    Notes
    -----
    ``minimize(fun, ...)`` takes ``fun`` = a prepared problem (prepared problems are callable) or
    its bound ``energies`` method; the adjoint optimizers use its ``value_and_gradient(theta)``,
    and a ConfigError says so when there is none.
    """
    for obj in (fun, getattr(fun, "__self__", None)):
        vg = getattr(obj, "value_and_gradient", None)
        if callable(vg):
            return vg  # type: ignore[no-any-return]
    raise ConfigError(f"{name} is a simulator-only optimizer: it needs a prepared problem "
                      "with exact gradients (value_and_gradient; the statevector engine on a "
                      "diagonal cost)", field="optimizer")


def parameter_shift_gradient(fun: BatchObjective, theta: NDArray[np.float64], *,
                             shift: float = math.pi / 2) -> tuple[float, NDArray[np.float64]]:
    """``(E(theta), grad)`` by the parameter-shift rule, one batch of ``2 P + 1`` points."""
    p = theta.shape[0]
    batch = np.empty((2 * p + 1, p))
    batch[0] = theta
    batch[1::2] = theta + shift * np.eye(p)
    batch[2::2] = theta - shift * np.eye(p)
    f = np.asarray(fun(batch), dtype=np.float64)
    return float(f[0]), (f[1::2] - f[2::2]) / (2.0 * math.sin(shift))


@dataclass(frozen=True)
class AdamOptions(OptionsMixin):
    """Options of the Adam optimizers.

    Parameters
    ----------
    iterations : int
        Gradient steps.
    learning_rate : float
        Adam's step size [rad].
    beta1, beta2 : float
        Moment decay rates in [0, 1).
    epsilon : float
        Denominator guard.
    return_point : {"last", "best"}
        The last iterate (default) or the iterate of lowest evaluated objective (with an
        alpha schedule those values were taken at different alphas).

    Notes
    -----
    Adam (Kingma and Ba 2015): ``m <- b1 m + (1 - b1) g``, ``v <- b2 v + (1 - b2) g^2``,
    ``theta <- theta - lr (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps)``.
    """

    iterations: int = 60
    learning_rate: float = 0.1
    beta1: float = 0.9
    beta2: float = 0.999
    epsilon: float = 1e-8
    return_point: str = "last"

    def __post_init__(self) -> None:
        check_int(self.iterations, "iterations", minimum=1)
        check_real(self.learning_rate, "learning_rate", low=0.0, low_open=True)
        check_real(self.beta1, "beta1", low=0.0, high=1.0, high_open=True)
        check_real(self.beta2, "beta2", low=0.0, high=1.0, high_open=True)
        check_real(self.epsilon, "epsilon", low=0.0, low_open=True)
        check_choice(self.return_point, "return_point", ("last", "best"))


def _adam(name: str, vg: ValueAndGradient, x: NDArray[np.float64], o: AdamOptions,
          final: Callable[[NDArray[np.float64]], float], counts: Callable[[], tuple[int, int]]
          ) -> OptimizeResult:
    m = np.zeros_like(x)
    v = np.zeros_like(x)
    iterates, costs = [x.copy()], []
    for t in range(1, o.iterations + 1):
        f, g = vg(x)
        costs.append(f)
        m = o.beta1 * m + (1.0 - o.beta1) * g
        v = o.beta2 * v + (1.0 - o.beta2) * g * g
        step = o.learning_rate * (m / (1.0 - o.beta1 ** t)) / (
            np.sqrt(v / (1.0 - o.beta2 ** t)) + o.epsilon)
        x = x - step
        iterates.append(x)
    costs.append(final(x))
    i = int(np.argmin(costs)) if o.return_point == "best" else len(costs) - 1
    n_eval, n_grad = counts()
    return OptimizeResult(x=tuple(iterates[i]), fun=costs[i], n_evaluations=n_eval,
                          n_iterations=o.iterations, cost_trace=tuple(costs),
                          learning_rates=(o.learning_rate,) * o.iterations,
                          message=f"{name}: {o.iterations} iterations, {n_grad} gradients",
                          n_gradients=n_grad)


class AdamAdjoint:
    """Adam on exact adjoint gradients (simulator only).

    Notes
    -----
    Adam on the exact gradient of the prepared problem's ``value_and_gradient`` (adjoint
    differentiation on the ``statevector`` engine): ``iterations`` gradient calls, then one
    evaluation of the last iterate. A gradient call counts as **one** evaluation (it returns the
    objective's value) and one gradient (``OptimizeResult.n_gradients``), so ``adam-adjoint``
    makes ``iterations + 1`` evaluations; at 10 qubits one adjoint gradient costs about 8
    evaluations' time whatever ``P``.
    """

    name = "adam-adjoint"
    Options = AdamOptions

    def __init__(self, options: AdamOptions | None = None):
        self.options = options or AdamOptions()

    @property
    def evaluation_budget(self) -> int:
        """``iterations + 1`` evaluations, exactly."""
        return self.options.iterations + 1

    def minimize(self, fun: BatchObjective, x0: NDArray[np.float64], *,
                 rng: np.random.Generator) -> OptimizeResult:
        """Minimise from ``x0`` (deterministic; ``rng`` unused)."""
        vg = gradient_source(fun, self.name)
        x = as_start_point(x0)
        obj = CountedObjective(fun, x.shape[0])
        n = [0]

        def counted(theta: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
            n[0] += 1
            f, g = vg(theta)
            return float(f), np.asarray(g, dtype=np.float64)

        return _adam(self.name, counted, x, self.options, obj.one,
                     lambda: (n[0] + obj.n_evaluations, n[0]))


class AdamShift:
    """Adam on parameter-shift gradients (every engine).

    Notes
    -----
    Parameter-shift gradients ``g_i = (E(theta + s e_i) - E(theta - s e_i)) / (2 sin s)`` with
    ``s = pi/2``, exact for the ansatzes whose every parameter is the angle of exactly one
    ``R_x``/``R_y`` gate (the FA family; not QAOA, whose angles are shared). The ``2 P`` shifted
    points and ``theta`` are one batch of ``2 P + 1`` evaluations, so ``adam-shift`` makes
    ``iterations (2 P + 1) + 1``.
    """

    name = "adam-shift"
    Options = AdamOptions

    def __init__(self, options: AdamOptions | None = None):
        self.options = options or AdamOptions()

    def minimize(self, fun: BatchObjective, x0: NDArray[np.float64], *,
                 rng: np.random.Generator) -> OptimizeResult:
        """Minimise from ``x0`` (deterministic given ``fun``; ``rng`` unused)."""
        x = as_start_point(x0)
        obj = CountedObjective(fun, x.shape[0])
        n = [0]

        def shifted(theta: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
            n[0] += 1
            return parameter_shift_gradient(obj, theta)

        return _adam(self.name, shifted, x, self.options, obj.one,
                     lambda: (obj.n_evaluations, n[0]))


@dataclass(frozen=True)
class LbfgsOptions(OptionsMixin):
    """Options of ``lbfgs-adjoint``.

    Parameters
    ----------
    iterations : int
        Budget of gradient calls (each also one evaluation).
    tol : float, optional
        scipy's ``gtol``/``ftol`` (None: scipy's defaults).
    """

    iterations: int = 60
    tol: float | None = None

    def __post_init__(self) -> None:
        check_int(self.iterations, "iterations", minimum=1)
        if self.tol is not None:
            check_real(self.tol, "tol", low=0.0, low_open=True)


class LbfgsAdjoint:
    """scipy L-BFGS-B on exact adjoint gradients (simulator only).

    Notes
    -----
    scipy's L-BFGS-B with the adjoint gradients of ``adam-adjoint`` (each gradient call one
    evaluation), at most ``iterations`` gradient calls (its line search may use several per
    iteration). Use it with a constant objective: an alpha schedule changes the function under the
    line search.
    """

    name = "lbfgs-adjoint"
    Options = LbfgsOptions

    def __init__(self, options: LbfgsOptions | None = None):
        self.options = options or LbfgsOptions()

    @property
    def evaluation_budget(self) -> int:
        """At most ``iterations`` evaluations (scipy may stop earlier)."""
        return self.options.iterations

    def minimize(self, fun: BatchObjective, x0: NDArray[np.float64], *,
                 rng: np.random.Generator) -> OptimizeResult:
        """Minimise from ``x0``; returns the best evaluated point (no extra evaluation)."""
        vg = gradient_source(fun, self.name)
        x = as_start_point(x0)
        budget = self.options.iterations
        best: list[Any] = [math.inf, None]
        trace: list[float] = []
        n_iter = [0]

        def f(theta: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
            if len(trace) >= budget:
                raise BudgetExhausted(len(trace))
            val, g = vg(np.asarray(theta, dtype=np.float64))
            if val < best[0]:
                best[0], best[1] = float(val), np.array(theta, dtype=np.float64)
            trace.append(best[0])
            return float(val), np.asarray(g, dtype=np.float64)

        def callback(*_: Any) -> None:
            n_iter[0] += 1

        try:
            res = scipy.optimize.minimize(f, x, jac=True, method="L-BFGS-B",
                                          tol=self.options.tol, callback=callback,
                                          options={"maxfun": budget, "maxiter": budget})
            message = f"{self.name}: {res.message}"
        except BudgetExhausted:
            message = f"{self.name}: gradient budget of {budget} spent"
        return OptimizeResult(x=tuple(best[1]), fun=best[0], n_evaluations=len(trace),
                              n_iterations=n_iter[0], cost_trace=tuple(trace),
                              message=message, n_gradients=len(trace))
