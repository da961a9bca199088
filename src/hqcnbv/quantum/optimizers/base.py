"""The optimizer interface: the result record, the protocol, the counted objective and the
registry; an optimizer minimises an energy given as a *batched* function and counts every
parameter vector it evaluates exactly (:class:`CountedObjective`'s Notes).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.registry import Registry

__all__ = [
    "BatchObjective",
    "OptimizeResult",
    "Optimizer",
    "CountedObjective",
    "OPTIMIZERS",
    "make_optimizer",
    "optimizer_names",
    "optimizer_class",
    "as_start_point",
    "evaluation_budget",
]

BatchObjective = Callable[[NDArray[np.float64]], NDArray[np.float64]]
"""``fun(thetas)``: ``(B, P)`` parameter vectors [rad] -> ``(B,)`` energies [energy units]."""


@dataclass(frozen=True)
class OptimizeResult(OptionsMixin):
    """The outcome of one minimisation.

    Attributes
    ----------
    x : tuple of float
        The returned parameters [rad]. For the SPSA optimizers this is, by default, the last
        iterate ``theta_{N_iter}`` (Algorithm 1, line ``theta* <- theta_{N_iter}``); with
        ``return_point="best"`` it is the iterate of lowest evaluated energy. The scipy
        optimizers return scipy's (best) point.
    fun : float
        The energy at ``x``, evaluated (never estimated) [energy units].
    n_evaluations : int
        Number of parameter vectors passed to the objective, counted exactly (calibration
        included).
    n_iterations : int
        Number of optimizer iterations.
    cost_trace : tuple of float
        SPSA optimizers: ``c_0 .. c_N``, the energy of each iterate ``theta_0 .. theta_N``
        (Algorithm 1 records ``c_i``; ``c_N`` is the final evaluation). scipy optimizers: the
        running best energy after each evaluation [energy units].
    learning_rates : tuple of float
        The step size ``eta_t`` used at each iteration ``t = 0 .. N-1`` (empty when the
        optimizer has none).
    message : str
        Human-readable termination reason.
    n_gradients : int
        Gradient calls of the gradient-based optimizers (each also counted once in
        ``n_evaluations``: it returns the objective's value); 0 for the others.
    """

    x: tuple[float, ...]
    fun: float
    n_evaluations: int
    n_iterations: int
    cost_trace: tuple[float, ...]
    learning_rates: tuple[float, ...] = ()
    message: str = ""
    n_gradients: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", tuple(float(v) for v in self.x))
        object.__setattr__(self, "fun", float(self.fun))
        object.__setattr__(self, "n_evaluations", int(self.n_evaluations))
        object.__setattr__(self, "n_iterations", int(self.n_iterations))
        object.__setattr__(self, "cost_trace", tuple(float(v) for v in self.cost_trace))
        object.__setattr__(self, "learning_rates",
                           tuple(float(v) for v in self.learning_rates))
        object.__setattr__(self, "message", str(self.message))
        object.__setattr__(self, "n_gradients", int(self.n_gradients))

    @property
    def x_array(self) -> NDArray[np.float64]:
        """``x`` as a float64 array of shape ``(P,)``."""
        return np.asarray(self.x, dtype=np.float64)


@runtime_checkable
class Optimizer(Protocol):
    """A minimiser of a batched energy function.

    Attributes
    ----------
    name : str
        Registry name.
    options : Any
        A frozen dataclass of every option, with ``to_dict``.
    """

    name: str
    options: Any

    def minimize(self, fun: BatchObjective, x0: NDArray[np.float64], *,
                 rng: np.random.Generator) -> OptimizeResult:
        """Minimise ``fun`` from ``x0``; all randomness from ``rng``."""
        ...


class CountedObjective:
    """Wrap a batched objective: validate shapes, count evaluations, remember the best.

    Parameters
    ----------
    fun : callable
        ``(B, P) -> (B,)`` energies.
    n_params : int
        ``P``.
    max_evaluations : int, optional
        Raise :class:`BudgetExhausted` instead of exceeding this many evaluations.

    Notes
    -----
    An optimizer minimises an energy ``E(theta)`` given as a *batched* function: ``fun`` takes a
    ``(B, P)`` array of ``B`` parameter vectors and returns the ``(B,)`` energies. Optimizers batch
    what can be batched (SPSA evaluates ``[theta_k, theta_k + c_k delta, theta_k - c_k delta]`` in
    one call), and count every parameter vector passed to ``fun`` exactly
    (:attr:`OptimizeResult.n_evaluations`). Budgets are counts (iterations, evaluations), never
    wall-clock time.
    """

    def __init__(self, fun: BatchObjective, n_params: int, *,
                 max_evaluations: int | None = None):
        self._fun = fun
        self.n_params = int(n_params)
        self.max_evaluations = max_evaluations
        self.n_evaluations = 0
        self.best_x: NDArray[np.float64] | None = None
        self.best_f = math.inf

    def __call__(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """Evaluate a ``(B, P)`` batch and return ``(B,)`` float64 energies."""
        thetas = np.ascontiguousarray(thetas, dtype=np.float64)
        if thetas.ndim != 2 or thetas.shape[1] != self.n_params:
            raise ValueError(f"expected a (B, {self.n_params}) batch, got {thetas.shape}")
        b = thetas.shape[0]
        if self.max_evaluations is not None and self.n_evaluations + b > self.max_evaluations:
            raise BudgetExhausted(self.n_evaluations)
        out = np.asarray(self._fun(thetas), dtype=np.float64).reshape(-1)
        if out.shape != (b,):
            raise ValueError(f"objective returned shape {out.shape} for a batch of {b}")
        self.n_evaluations += b
        i = int(np.argmin(out)) if b else 0
        if b and out[i] < self.best_f:
            self.best_f = float(out[i])
            self.best_x = thetas[i].copy()
        return out

    def one(self, theta: NDArray[np.float64]) -> float:
        """Evaluate a single parameter vector."""
        return float(self(theta[None, :])[0])


class BudgetExhausted(Exception):
    """Internal: the evaluation budget of a :class:`CountedObjective` is spent."""

    def __init__(self, n_evaluations: int):
        super().__init__(f"evaluation budget exhausted after {n_evaluations} evaluations")
        self.n_evaluations = n_evaluations


def as_start_point(x0: Any) -> NDArray[np.float64]:
    """``x0`` as a finite float64 vector; :class:`ConfigError` (field ``x0``) otherwise."""
    try:
        x = np.array(x0, dtype=np.float64).reshape(-1) if np.ndim(x0) <= 1 else None
    except (TypeError, ValueError):
        x = None
    if x is None or x.size == 0 or not np.all(np.isfinite(x)):
        raise ConfigError("must be a non-empty 1-D vector of finite numbers", field="x0")
    return x


def evaluation_budget(optimizer: Any) -> int | None:
    """The exact number of objective evaluations one ``minimize`` call of ``optimizer`` makes,
    when it is known in advance (its ``evaluation_budget`` property), else None.

    This is the ``horizon`` that makes a CVaR alpha schedule end at the optimizer's last
    evaluation (:class:`hqcnbv.quantum.objectives.CVaR`). For the scipy optimizers it is the
    budget, an upper bound (they may stop earlier).
    """
    value = getattr(optimizer, "evaluation_budget", None)
    return None if value is None else int(value)


OPTIMIZERS = Registry("optimizer", {
    "adaptive-spsa": "hqcnbv.quantum.optimizers.spsa:AdaptiveSPSA",
    "spsa": "hqcnbv.quantum.optimizers.spsa:SPSA",
    "cobyla": "hqcnbv.quantum.optimizers.scipy_opt:Cobyla",
    "powell": "hqcnbv.quantum.optimizers.scipy_opt:Powell",
    "adam-adjoint": "hqcnbv.quantum.optimizers.gradient:AdamAdjoint",
    "lbfgs-adjoint": "hqcnbv.quantum.optimizers.gradient:LbfgsAdjoint",
    "adam-shift": "hqcnbv.quantum.optimizers.gradient:AdamShift",
}, group="hqcnbv.optimizers")
"""Every optimizer by name; other packages add theirs through ``hqcnbv.optimizers`` entry points."""

optimizer_names = OPTIMIZERS.names
optimizer_class = OPTIMIZERS.get
make_optimizer = OPTIMIZERS.make
