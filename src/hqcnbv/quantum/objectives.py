"""Objectives of a diagonal cost: the expectation ``<J>`` (the paper's) and CVaR_alpha, the
scalar the optimizer minimises for a :class:`~hqcnbv.quantum.diagonal.DiagonalCost`. An
engine's ``prepare(ansatz, cost, objective=...)`` takes one of these; the optimizer keeps
seeing a batched scalar function (``prepared.energies``), so every optimizer works with either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int, check_real
from hqcnbv.quantum.diagonal import DiagonalCost

__all__ = [
    "Objective",
    "Expectation",
    "CVaR",
    "OBJECTIVES",
    "SCHEDULES",
    "make_objective",
    "cvar",
    "cvar_of_outcomes",
    "tail_weights",
    "cvar_reweighted",
    "empirical_distribution",
]

SCHEDULES: tuple[str, ...] = ("linear", "geometric")
"""How a CVaR alpha schedule interpolates (:class:`CVaR`'s Notes)."""


@runtime_checkable
class Objective(Protocol):
    """A scalar of an outcome distribution over a diagonal cost.

    Attributes
    ----------
    name : str
    """

    name: str

    def alpha_at(self, n_evaluations: int) -> float:
        """The tail fraction used after ``n_evaluations`` evaluations (1 = expectation)."""
        ...

    def to_dict(self) -> dict[str, Any]:
        """The options."""
        ...


@dataclass(frozen=True)
class Expectation(OptionsMixin):
    """``<J> = sum_k p_k J_k`` (the paper's objective)."""

    name = "expectation"

    def alpha_at(self, n_evaluations: int) -> float:
        """Always 1 (the whole distribution)."""
        return 1.0


@dataclass(frozen=True)
class CVaR(OptionsMixin):
    r"""CVaR_alpha: the mean of the lowest ``alpha``-fraction (Notes).

    Parameters
    ----------
    alpha : float
        Tail fraction in ``(0, 1]`` (the start of the schedule when ``final_alpha`` is set).
    final_alpha : float, optional
        End of the alpha schedule, in ``(0, 1]``; None (default): constant ``alpha``.
    horizon : int, optional
        Evaluations over which the schedule runs (needed with ``final_alpha``); afterwards
        alpha stays ``final_alpha``.
    schedule : {"linear", "geometric"}
        Interpolation of the schedule.

    Notes
    -----
    CVaR (Barkoutsos et al., "Improving Variational Quantum Optimization using CVaR", Quantum 4,
    256 (2020)). For the outcome distribution ``p`` of a state and ``alpha`` in ``(0, 1]``, order
    the basis states by increasing ``J``: ``J_(1) <= J_(2) <= ...`` with probabilities ``p_(j)``
    and cumulative ``P_j = p_(1) + ... + p_(j)``. Then

    .. math:: \mathrm{CVaR}_\alpha = \frac{1}{\alpha} \sum_j t_j\, p_{(j)} J_{(j)}, \qquad
              t_j p_{(j)} = \min\bigl(p_{(j)}, \max(0, \alpha - P_{j-1})\bigr),

    the mean of the lowest ``alpha``-fraction of the distribution; the state where ``P_j`` first
    reaches ``alpha`` (the boundary) counts with the fraction ``(alpha - P_{j-1}) / p_(j)`` of its
    probability. ``alpha = 1`` is ``<J>``; states tied in ``J`` give the same value in any order.
    From ``N`` shots the same formula is applied to the empirical distribution (counts / N), which
    is the paper's "mean of the lowest ceil(alpha N) samples" with the boundary sample weighted by
    its fractional part. The gradient is :func:`cvar_reweighted`'s.

    Alpha schedule. ``CVaR(alpha=a0, final_alpha=a1, horizon=N)`` moves alpha from ``a0`` to
    ``a1`` over the first ``N`` evaluations of the prepared problem: a batch evaluated when the
    problem has counted ``e`` evaluations uses ``alpha(e)`` (linear: ``a0 + (a1 - a0) min(1,
    e/N)``; geometric: ``a0 (a1/a0)^min(1, e/N)``), the same alpha for the whole batch, so an SPSA
    difference is never taken across two alphas. The schedule is driven by the problem's own
    ``n_evaluations``, so every optimizer drives it without knowing it exists, and counts stay
    exact. :func:`~hqcnbv.quantum.optimizers.base.evaluation_budget` gives the ``N`` that ends the
    schedule at an optimizer's last evaluation.
    """

    alpha: float = 0.1
    final_alpha: float | None = None
    horizon: int | None = None
    schedule: str = "linear"

    name = "cvar"

    def __post_init__(self) -> None:
        check_real(self.alpha, "alpha", low=0.0, high=1.0, low_open=True)
        if self.final_alpha is not None:
            check_real(self.final_alpha, "final_alpha", low=0.0, high=1.0, low_open=True)
        if self.horizon is not None:
            check_int(self.horizon, "horizon", minimum=1)
        check_choice(self.schedule, "schedule", SCHEDULES)

    @property
    def scheduled(self) -> bool:
        """Whether alpha changes over the evaluations."""
        return self.final_alpha is not None and self.final_alpha != self.alpha

    def with_horizon(self, horizon: int) -> CVaR:
        """The same objective with the schedule's ``horizon`` set."""
        return replace(self, horizon=horizon)

    def alpha_at(self, n_evaluations: int) -> float:
        """``alpha(e)`` of the schedule at ``e = n_evaluations``."""
        if not self.scheduled:
            return float(self.alpha)
        assert self.final_alpha is not None
        if self.horizon is None:
            raise ConfigError("an alpha schedule (final_alpha) needs a horizon in evaluations",
                              field="horizon")
        f = min(1.0, max(0.0, n_evaluations / self.horizon))
        if self.schedule == "linear":
            return float(self.alpha + (self.final_alpha - self.alpha) * f)
        return float(self.alpha * (self.final_alpha / self.alpha) ** f)


OBJECTIVES: dict[str, type[Expectation] | type[CVaR]] = {"expectation": Expectation,
                                                         "cvar": CVaR}
"""Objectives by name."""


def make_objective(spec: str | Objective | dict[str, Any] | None = None,
                   options: dict[str, Any] | None = None) -> Expectation | CVaR:
    """An objective from a name (+ options), a dict with ``name``, an instance, or None
    (the expectation)."""
    if spec is None:
        return Expectation()
    if isinstance(spec, Expectation | CVaR):
        return spec
    if isinstance(spec, dict):
        spec = dict(spec)
        name = spec.pop("name", None)
        return make_objective(name, {**spec, **(options or {})})
    check_choice(spec, "objective", tuple(OBJECTIVES))
    return OBJECTIVES[str(spec)].from_dict(options or {})


def tail_weights(probabilities: ArrayLike, cost: DiagonalCost,
                 alpha: float) -> NDArray[np.float64]:
    """``t_k p_k``: the probability each state contributes to the lowest ``alpha``-tail.

    Parameters
    ----------
    probabilities : array_like, shape (2**n,) or (B, 2**n)
    cost : DiagonalCost
    alpha : float
        In ``(0, 1]``.

    Returns
    -------
    ndarray, same shape as ``probabilities``
        Non-negative, at most ``p_k``, summing to ``min(alpha, sum p)`` per distribution.
    """
    check_real(alpha, "alpha", low=0.0, high=1.0, low_open=True)
    p = np.asarray(probabilities, dtype=np.float64)
    if p.shape[-1] != cost.size:
        raise ConfigError(f"need {cost.size} probabilities, got shape {p.shape}",
                          field="probabilities")
    ps = np.clip(p[..., cost.order], 0.0, None)
    before = np.cumsum(ps, axis=-1) - ps  # P_{j-1}
    taken = np.minimum(ps, np.clip(alpha - before, 0.0, None))
    out = np.empty_like(taken)
    out[..., cost.order] = taken
    return out


def cvar_reweighted(probabilities: ArrayLike, cost: DiagonalCost, alpha: float
                    ) -> tuple[NDArray[np.float64], float]:
    r"""``(D, J_b)`` of the Notes for one distribution ``(2**n,)``: ``<D> + J_b`` is
    CVaR_alpha and ``grad <D>`` its gradient at the tail set of ``probabilities`` held fixed.

    Notes
    -----
    CVaR's gradient (used by the adjoint optimizer) is the gradient of the expectation of a
    *reweighted* diagonal at the current tail set held fixed. With ``S`` the states wholly in the
    tail and ``b`` the boundary state, ``CVaR = (1/alpha) [sum_{k in S} p_k J_k + (alpha - sum_{k
    in S} p_k) J_b]``: the boundary state takes whatever mass the others leave, so

    .. math:: \mathrm{CVaR}_\alpha = \langle D \rangle + J_b, \qquad
              D_k = \frac{J_k - J_b}{\alpha} [k \in S].

    The tail set is piecewise constant in the parameters, so ``grad <D>`` is the exact gradient
    wherever it does not change (almost everywhere). (Holding the boundary's *fraction* ``t_b``
    fixed instead, ``D_k = t_k J_k / alpha``, gives a wrong gradient: the boundary's weight is
    ``alpha - P(S)``, not a fixed share of ``p_b``.)
    """
    check_real(alpha, "alpha", low=0.0, high=1.0, low_open=True)
    p = np.clip(np.asarray(probabilities, dtype=np.float64), 0.0, None)
    if p.shape != (cost.size,):
        raise ConfigError(f"need {cost.size} probabilities, got shape {p.shape}",
                          field="probabilities")
    ps = p[cost.order]
    before = np.cumsum(ps) - ps
    # the boundary: the first state whose cumulative mass reaches alpha (the last if rounding
    # leaves the total below alpha)
    j_b = min(int(np.searchsorted(before + ps, alpha, side="left")), cost.size - 1)
    b = int(cost.order[j_b])
    d = np.zeros(cost.size)
    inside = cost.order[:j_b]
    d[inside] = (cost.values[inside] - cost.values[b]) / alpha
    return d, float(cost.values[b])


def cvar(probabilities: ArrayLike, cost: DiagonalCost, alpha: float
         ) -> NDArray[np.float64] | float:
    """Exact CVaR_alpha of one distribution ``(2**n,)`` or a batch ``(B, 2**n)``."""
    w = tail_weights(probabilities, cost, alpha)
    out = (w @ cost.values) / alpha
    return float(out) if w.ndim == 1 else np.asarray(out, dtype=np.float64)


def empirical_distribution(outcomes: ArrayLike, size: int) -> NDArray[np.float64]:
    """Empirical distributions ``(B, size)`` of outcome indices ``(B, shots)`` (or
    ``(shots,) -> (size,)``)."""
    o = np.asarray(outcomes, dtype=np.int64)
    flat = o.reshape(-1, o.shape[-1])
    shots = flat.shape[1]
    if shots < 1:
        raise ConfigError("no shots", field="outcomes")
    out = np.zeros((flat.shape[0], size))
    rows = np.repeat(np.arange(flat.shape[0]), shots)
    np.add.at(out, (rows, flat.reshape(-1)), 1.0)
    out /= shots
    return out.reshape(*o.shape[:-1], size)


def cvar_of_outcomes(outcomes: ArrayLike, cost: DiagonalCost, alpha: float
                     ) -> NDArray[np.float64] | float:
    """CVaR_alpha estimated from sampled outcome indices ``(shots,)`` or ``(B, shots)``:
    the exact formula on the empirical distribution (:class:`CVaR`'s Notes)."""
    check_real(alpha, "alpha", low=0.0, high=1.0, low_open=True)
    o = np.asarray(outcomes, dtype=np.int64)
    shots = o.shape[-1]
    # sort each row's sampled costs; the lowest floor(alpha N) count fully, the next one by
    # the fractional part (equal to the formula on counts / N, without a 2^n histogram)
    v = np.sort(cost.values[o], axis=-1)
    m = alpha * shots
    full = min(int(math.floor(m + 1e-9)), shots)
    frac = m - full if full < shots else 0.0
    total = v[..., :full].sum(axis=-1)
    if frac > 1e-12:
        total = total + frac * v[..., full]
    out = total / m
    return float(out) if o.ndim == 1 else np.asarray(out, dtype=np.float64)
