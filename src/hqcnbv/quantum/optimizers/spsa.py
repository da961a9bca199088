"""SPSA and the paper's adaptive SPSA (section 4.2.3, Algorithm 1). Longer than 400 lines: the
specification of the loop both optimizers share (the update and the returned point in
:class:`SPSA`'s Notes, the evaluation count in :func:`spsa_evaluation_count`'s, the gain
calibration in :func:`calibrate_gain`'s, the adaptive rule in :class:`AdaptiveLearningRate`'s)
is kept beside the one loop that implements it.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_bool, check_choice, check_real
from hqcnbv.quantum.optimizers.base import (
    BatchObjective,
    CountedObjective,
    OptimizeResult,
    as_start_point,
)

__all__ = [
    "SPSAOptions",
    "AdaptiveSPSAOptions",
    "SPSA",
    "AdaptiveSPSA",
    "AdaptiveLearningRate",
    "calibrate_gain",
    "bernoulli_perturbations",
    "spsa_evaluation_count",
]

logger = logging.getLogger(__name__)

_RETURN_POINTS = ("last", "best")


@dataclass(frozen=True)
class SPSAOptions(OptionsMixin):
    """Options of plain SPSA (the formulas are in :class:`SPSA`'s Notes).

    Parameters
    ----------
    iterations : int
        ``N_iter`` [iterations], >= 1.
    a : float or None
        Gain numerator; None calibrates it from ``calibration_steps`` gradient samples.
    c : float
        Perturbation numerator [rad].
    alpha, gamma : float
        Gain and perturbation decay exponents.
    stability_constant : float or None
        ``A`` [iterations]; None means ``0.1 * iterations``.
    calibration_steps : int
        ``K``, gradient samples of the calibration (``2 K`` evaluations).
    target_magnitude : float
        Magnitude of the first step per parameter [rad] the calibration aims at.
    resamplings : int
        Gradient estimates averaged per iteration.
    return_point : {"last", "best"}
        Return the last iterate (paper) or the best evaluated iterate.

    Notes
    -----
    Defaults: ``c = 0.2`` [rad] and ``calibration_steps = 25`` are qiskit-algorithms' defaults,
    ``A = 0.1 * iterations`` Spall's guideline (about 10 % of ``N``), ``target_magnitude =
    2 pi / 10`` [rad] qiskit-algorithms' default; ``alpha = 0.602``, ``gamma = 0.101`` Spall's.
    """

    iterations: int = 150
    a: float | None = None
    c: float = 0.2
    alpha: float = 0.602
    gamma: float = 0.101
    stability_constant: float | None = None
    calibration_steps: int = 25
    target_magnitude: float = 2.0 * math.pi / 10.0
    resamplings: int = 1
    return_point: str = "last"

    def __post_init__(self) -> None:
        check_count(self.iterations, "iterations", minimum=1, limit="max_iterations")
        if self.a is not None:
            check_real(self.a, "a", low=0.0, low_open=True)
        check_real(self.c, "c", low=0.0, low_open=True)
        check_real(self.alpha, "alpha", low=0.0, low_open=True)
        check_real(self.gamma, "gamma", low=0.0)
        if self.stability_constant is not None:
            check_real(self.stability_constant, "stability_constant", low=0.0)
        check_count(self.calibration_steps, "calibration_steps", minimum=0,
                    limit="max_iterations")
        if self.a is None and self.calibration_steps < 1:
            raise ConfigError("must be >= 1 when a is None (a is calibrated)",
                              field="calibration_steps")
        check_real(self.target_magnitude, "target_magnitude", low=0.0, low_open=True)
        check_count(self.resamplings, "resamplings", minimum=1)
        check_choice(self.return_point, "return_point", _RETURN_POINTS)

    @property
    def A(self) -> float:  # noqa: N802  (Spall's name)
        """The stability constant ``A`` actually used [iterations]."""
        return (0.1 * self.iterations if self.stability_constant is None
                else float(self.stability_constant))


@dataclass(frozen=True)
class AdaptiveSPSAOptions(SPSAOptions):
    """Options of the paper's adaptive SPSA: SPSA's plus the learning-rate rule.

    Parameters
    ----------
    momentum : float
        ``mu`` in [0, 1).
    progress_window : int
        ``w``: costs averaged for the progress reference.
    rtol : float
        Progress tolerance relative to the span of costs seen.
    atol : float
        Absolute progress tolerance [energy units].
    kappa_up, kappa_down, kappa_stagnation : float
        Relative learning-rate adjustments on progress, on a worse cost, on stagnation.
    stagnation_window : int
        ``W`` [iterations] without a new best cost that make a stagnation.
    eta_min_ratio, eta_max_ratio : float
        Clip range of ``eta`` relative to ``eta_0``.
    decay : bool
        Multiply the adaptive rate by the SPSA gain decay ``((A+1)/(A+t+1))^alpha``.
    """

    momentum: float = 0.5
    progress_window: int = 3
    rtol: float = 1e-3
    atol: float = 1e-12
    kappa_up: float = 0.1
    kappa_down: float = 0.5
    stagnation_window: int = 10
    kappa_stagnation: float = 0.5
    eta_min_ratio: float = 0.01
    eta_max_ratio: float = 10.0
    decay: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        check_real(self.momentum, "momentum", low=0.0, high=1.0, high_open=True)
        check_count(self.progress_window, "progress_window", minimum=1,
                    limit="max_iterations")
        check_real(self.rtol, "rtol", low=0.0)
        check_real(self.atol, "atol", low=0.0)
        check_real(self.kappa_up, "kappa_up", low=0.0)
        check_real(self.kappa_down, "kappa_down", low=0.0, high=1.0)
        check_count(self.stagnation_window, "stagnation_window", minimum=1,
                    limit="max_iterations")
        check_real(self.kappa_stagnation, "kappa_stagnation", low=0.0)
        check_real(self.eta_min_ratio, "eta_min_ratio", low=0.0, high=1.0, low_open=True)
        check_real(self.eta_max_ratio, "eta_max_ratio", low=1.0)
        check_bool(self.decay, "decay")


class AdaptiveLearningRate:
    """The adaptive learning-rate rule, fed one cost at a time (``AdaptiveLearningRate(c_0..c_i)``).

    Parameters
    ----------
    eta0 : float
        ``eta_0`` [rad per unit gradient].
    options : AdaptiveSPSAOptions
        The rule's constants.

    Notes
    -----
    The paper (eq. after "adaptive learning rate mechanism") gives only

        eta_{t+1} = eta_t + mu m_t + (1 - mu) Delta eta_t

    with momentum coefficient ``mu``, momentum term ``m_t`` and an adjustment ``Delta eta_t``
    "based on recent optimization progress" with "stagnation detection", and Algorithm 1 computes
    ``eta_i <- AdaptiveLearningRate(c_0, ..., c_i)``. Our definitions:

    * ``eta_0 = a / (A + 1)^alpha``: the same calibration and gain as the first SPSA step.
    * ``m_t = eta_t u_t`` with ``u_t = (eta_t - eta_{t-1}) / eta_{t-1}`` (``m_0 = 0``): the
      previous *relative* change of the learning rate, applied at the current scale. Writing
      ``Delta eta_t = delta_t eta_t``, the rule is heavy-ball momentum on the relative change,
      ``eta_{t+1} = eta_t (1 + mu u_t + (1 - mu) delta_t)``, ``u_{t+1} = mu u_t + (1 - mu) delta_t``
      (before clipping), so ``eta`` stays positive and a single adjustment changes it by about the
      factor ``1 + delta`` in total, spread over the following iterations with ratio ``mu``. (The
      literal additive reading ``m_t = eta_t - eta_{t-1}`` lets momentum from a decrease drive
      ``eta`` into its floor within a few iterations after ``eta`` has already fallen; it converged
      clearly worse in our tests.)
    * ``Delta eta_t`` is computed from ``c_0 .. c_{t+1}`` (so that ``eta_{t+1}`` depends on
      ``c_0..c_{t+1}`` as in Algorithm 1). Let ``s = max(c_0..c_{t+1}) - min(c_0..c_{t+1})`` (the
      span of costs seen so far: the rule is invariant to shifting and scaling the energy),
      ``tau = rtol * s + atol`` and ``ref = mean(c_{t+1-w} .. c_t)`` over the last
      ``w = progress_window`` costs. Then, with ``d = ref - c_{t+1}`` (positive = progress)::

          d >  tau  ->  Delta = +kappa_up   * eta_t     ("up": steady progress)
          d < -tau  ->  Delta = -kappa_down * eta_t     ("down": the cost got worse)
          otherwise ->  Delta = 0                       ("hold")

    * Stagnation detection: a counter counts iterations since the best cost improved by more than
      ``tau`` (``c_{t+1} < min(c_0..c_t) - tau`` resets it). When it reaches
      ``W = stagnation_window`` and the step was not "down", the iteration is a "stagnation" event:
      ``Delta = +kappa_stagnation * eta_t`` (a boost to leave the plateau) and the counter restarts.
    * ``eta_{t+1}`` is clipped to ``[eta_min_ratio * eta_0, eta_max_ratio * eta_0]`` and
      ``m_{t+1}`` is the clipped change.

    Constants (:class:`AdaptiveSPSAOptions` defaults): ``mu = 0.5``, ``w = 3``, ``rtol = 1e-3``,
    ``atol = 1e-12``, ``kappa_up = 0.1``, ``kappa_down = 0.5``, ``W = 10``,
    ``kappa_stagnation = 0.5``, clip ratios ``0.01`` and ``10.0``.

    Examples
    --------
    >>> rule = AdaptiveLearningRate(1.0, AdaptiveSPSAOptions())
    >>> rule.update(5.0), rule.update(4.0)  # progress: eta rises by (1 - mu) kappa_up
    (1.0, 1.05)
    >>> round(rule.update(3.0), 6)  # 1.05 * (1 + mu * 0.05 + (1 - mu) * kappa_up)
    1.12875
    """

    def __init__(self, eta0: float, options: AdaptiveSPSAOptions):
        check_real(eta0, "eta0", low=0.0, low_open=True)
        self.options = options
        self.eta0 = float(eta0)
        self.eta = float(eta0)
        self.eta_min = options.eta_min_ratio * self.eta0
        self.eta_max = options.eta_max_ratio * self.eta0
        self.u = 0.0  # relative change of eta at the previous update
        self.costs: list[float] = []
        self.events: list[str] = []
        self._since_best = 0
        self._lo = self._hi = math.nan  # min and max of ``costs``

    def update(self, cost: float) -> float:
        """Record the next cost ``c_i`` and return ``eta_i``.

        The first call returns ``eta_0``; each later call applies the rule of the class Notes
        and appends the event ("up", "down", "hold" or "stagnation") to ``events``.
        """
        o = self.options
        cost = float(cost)
        if not self.costs:
            self.costs.append(cost)
            self._lo = self._hi = cost
            return self.eta
        prev = self.costs
        best = self._lo  # min(prev), kept running (this is called once per iteration)
        lo, hi = min(best, cost), max(self._hi, cost)
        tau = o.rtol * (hi - lo) + o.atol
        window = prev[-o.progress_window:]
        ref = sum(window) / len(window)
        d = ref - cost
        if d > tau:
            event, delta = "up", o.kappa_up * self.eta
        elif d < -tau:
            event, delta = "down", -o.kappa_down * self.eta
        else:
            event, delta = "hold", 0.0
        if cost < best - tau:
            self._since_best = 0
        else:
            self._since_best += 1
        if self._since_best >= o.stagnation_window and event != "down":
            event, delta = "stagnation", o.kappa_stagnation * self.eta
            self._since_best = 0
        self._lo, self._hi = lo, hi
        m = self.eta * self.u  # the momentum term m_t
        new = self.eta + o.momentum * m + (1.0 - o.momentum) * delta
        new = min(max(new, self.eta_min), self.eta_max)
        self.u = (new - self.eta) / self.eta
        self.eta = new
        self.costs.append(cost)
        self.events.append(event)
        return self.eta


def bernoulli_perturbations(rng: np.random.Generator, n: int, n_params: int) -> NDArray[np.float64]:
    """``n`` Bernoulli +-1 vectors of length ``n_params`` (shape ``(n, n_params)``)."""
    return (2 * rng.integers(0, 2, size=(n, n_params)) - 1).astype(np.float64)


def calibrate_gain(obj: BatchObjective, x0: NDArray[np.float64], rng: np.random.Generator, *,
                   c: float, steps: int, target_magnitude: float) -> float:
    """Spall's calibration of the gain numerator ``a`` from ``steps`` gradient samples.

    Evaluates ``[x0 + c d_i, x0 - c d_i]`` for ``i < steps`` in one batch (``2 steps``
    evaluations) and returns ``a = target_magnitude / G`` with
    ``G = mean_i |E(+) - E(-)| / (2 c)`` (qiskit-algorithms' rule).

    Returns
    -------
    float
        ``a`` (the first step size is ``a / (A+1)^alpha``).

    Notes
    -----
    qiskit-algorithms' ``SPSA.calibrate`` rule (after Spall 1998, "Implementation of the
    simultaneous perturbation algorithm for stochastic optimization", section III-B): ``K``
    Bernoulli directions ``d_i`` are drawn and ``[theta_0 + c d_i, theta_0 - c d_i]`` for all
    ``i`` are evaluated in ONE batch (``2 K`` evaluations); ``G`` is the mean magnitude of a
    gradient-estimate component, and ``a = target_magnitude / G``, so the first step is
    ``a_0 |g_0i| ~ target_magnitude / (A + 1)^alpha`` per component (0.118 rad with the defaults,
    ``A = 15``). (Spall's own guideline, ``a_0 G = target``, i.e. a first step ``(A+1)^alpha`` =
    5.3 times larger, converged clearly worse on our 4-qubit test problems.) If ``G`` is 0 or not
    finite (a flat landscape), ``a = target_magnitude`` is used (a logged warning). A user-given
    ``a`` skips the calibration (no evaluations spent); it runs only when ``a`` is None.
    """
    p = x0.shape[0]
    d = bernoulli_perturbations(rng, steps, p)
    batch = np.empty((2 * steps, p))
    batch[0::2] = x0 + c * d
    batch[1::2] = x0 - c * d
    f = obj(batch)
    g = float(np.mean(np.abs(f[0::2] - f[1::2]))) / (2.0 * c)
    if not math.isfinite(g) or g <= 1e-300 or target_magnitude / g > 1e300:
        logger.warning("SPSA calibration found a zero gradient magnitude (%r); using "
                       "a = target_magnitude", g)
        return target_magnitude
    return target_magnitude / g


def spsa_evaluation_count(options: SPSAOptions) -> int:
    """Exact number of objective evaluations one ``minimize`` call makes.

    ``2 K [a is None] + N (1 + 2 r) + 1``.

    Notes
    -----
    With ``K = calibration_steps`` (counted only when ``a`` is None)::

        n_evaluations = 2 K  +  N (1 + 2 r)  +  1

    i.e. ``3 N + 2 K + 1`` with the defaults (``r = 1``): ``3*150 + 2*25 + 1 = 501`` (tested
    exactly). The ``+1`` is the final evaluation of ``theta_N``; it is always made (also with
    ``return_point="best"``, where it is needed to compare ``theta_N`` with the earlier iterates).

    Examples
    --------
    >>> import numpy as np
    >>> from hqcnbv.quantum.optimizers import make_optimizer
    >>> opt = make_optimizer("spsa", {"iterations": 20})
    >>> res = opt.minimize(lambda t: np.sum(t**2, axis=1), np.ones(2),
    ...                    rng=np.random.default_rng(0))
    >>> res.n_evaluations == 3 * 20 + 2 * 25 + 1
    True
    """
    k = options.calibration_steps if options.a is None else 0
    return 2 * k + options.iterations * (1 + 2 * options.resamplings) + 1


def _run(name: str, fun: BatchObjective, x0: NDArray[np.float64], rng: np.random.Generator,
         o: SPSAOptions, adaptive: bool) -> OptimizeResult:
    x = as_start_point(x0)
    rng = np.random.default_rng(rng)
    p = x.shape[0]
    obj = CountedObjective(fun, p)
    n, r, big_a = o.iterations, o.resamplings, o.A
    if o.a is None:
        a = calibrate_gain(obj, x, rng, c=o.c, steps=o.calibration_steps,
                           target_magnitude=o.target_magnitude)
    else:
        a = float(o.a)
    rule: AdaptiveLearningRate | None = None
    if adaptive:
        assert isinstance(o, AdaptiveSPSAOptions)
        rule = AdaptiveLearningRate(a / (big_a + 1.0) ** o.alpha, o)
    iterates = [x.copy()]
    costs: list[float] = []
    rates: list[float] = []
    batch = np.empty((1 + 2 * r, p))
    # every iteration's perturbations in one draw (the same stream as one draw per iteration)
    perturbations = bernoulli_perturbations(rng, n * r, p).reshape(n, r, p)
    decay = rule is not None and rule.options.decay
    for k in range(n):
        ck = o.c / (k + 1.0) ** o.gamma
        d = perturbations[k]
        step = ck * d
        batch[0] = x
        np.add(x, step, out=batch[1::2])
        np.subtract(x, step, out=batch[2::2])
        f = obj(batch)
        f0 = float(f[0])
        costs.append(f0)
        if r == 1:
            g = d[0] * (float(f[1] - f[2]) / (2.0 * ck))
        else:
            g = ((f[1::2] - f[2::2]) / (2.0 * ck)) @ d / r
        if rule is None:
            eta = a / (big_a + k + 1.0) ** o.alpha
        else:
            eta = rule.update(f0)
            if decay:
                eta *= ((big_a + 1.0) / (big_a + k + 1.0)) ** o.alpha
        rates.append(eta)
        x = x - eta * g
        iterates.append(x)
    costs.append(obj.one(x))
    if o.return_point == "best":
        i = int(np.argmin(costs))
        x, fx = iterates[i], costs[i]
    else:
        fx = costs[-1]
    msg = f"{name}: {n} iterations"
    if rule is not None:
        cnt = Counter(rule.events)
        msg += "; events " + " ".join(f"{e}={cnt.get(e, 0)}"
                                      for e in ("up", "down", "hold", "stagnation"))
    return OptimizeResult(x=tuple(x), fun=fx, n_evaluations=obj.n_evaluations, n_iterations=n,
                          cost_trace=tuple(costs), learning_rates=tuple(rates), message=msg)


class SPSA:
    """Plain SPSA (Spall) with calibrated gain.

    Notes
    -----
    Both optimizers run the loop of Algorithm 1 with ``N = iterations`` (``N_iter``)::

        for k = 0 .. N-1:
            evaluate, in ONE batch, [theta_k, theta_k + c_k d_1, theta_k - c_k d_1, ...,
                                     theta_k + c_k d_r, theta_k - c_k d_r]
            c_k <- E(theta_k)                                   (the cost trace)
            g_k <- mean_j (E(theta_k + c_k d_j) - E(theta_k - c_k d_j)) / (2 c_k) * d_j
            eta_k <- learning rate (``spsa``: the gain sequence; ``adaptive-spsa``:
                     :class:`AdaptiveLearningRate`)
            theta_{k+1} <- theta_k - eta_k g_k
        theta* <- theta_N, evaluated once more (c_N)

    ``d_j`` are Bernoulli +-1 perturbation vectors drawn from the given ``rng`` (for +-1 entries
    ``1/d_ji = d_ji``), ``r = resamplings`` (default 1) and the perturbation size is Spall's
    ``c_k = c / (k+1)^gamma``; the gain sequence is ``a_k = a / (A + k + 1)^alpha``, ``a`` from
    :func:`calibrate_gain` unless given. The exact evaluation count is
    :func:`spsa_evaluation_count`'s.

    Returned point: ``return_point="last"`` (default, = the paper): ``x = theta_N``.
    ``return_point="best"``: the iterate ``theta_k`` (``k = 0..N``) of lowest evaluated ``c_k``
    (first one on ties); perturbed points are not candidates. The result's ``fun`` is always an
    evaluated energy, never an estimate.
    """

    name = "spsa"
    Options: type[SPSAOptions] = SPSAOptions
    adaptive = False

    def __init__(self, options: SPSAOptions | None = None):
        self.options = options or self.Options()

    @property
    def evaluation_budget(self) -> int:
        """Evaluations of one ``minimize`` call, exactly (:func:`spsa_evaluation_count`)."""
        return spsa_evaluation_count(self.options)

    def minimize(self, fun: BatchObjective, x0: NDArray[np.float64], *,
                 rng: np.random.Generator) -> OptimizeResult:
        """Minimise the batched ``fun`` from ``x0``; perturbations drawn from ``rng``."""
        return _run(self.name, fun, x0, rng, self.options, adaptive=self.adaptive)


class AdaptiveSPSA(SPSA):
    """The paper's adaptive SPSA (section 4.2.3).

    Notes
    -----
    The loop, the perturbations and the gradient estimate are :class:`SPSA`'s; only the learning
    rate differs: ``eta_k`` is :class:`AdaptiveLearningRate`'s rule fed ``c_0 .. c_k``, started at
    ``eta_0 = a / (A + 1)^alpha`` (the same calibration and gain as the first SPSA step).

    ``decay`` (default False): if True the step actually used is
    ``eta_t * ((A + 1) / (A + t + 1))^alpha`` (the SPSA gain decay on top of the adaptive rate);
    the paper's ``theta_{t+1} = theta_t - eta_t g_t`` has no such factor, so it is off by default.
    ``learning_rates`` records the step size actually used.

    The result's ``message`` counts the events, e.g. ``"adaptive-spsa: 150 iterations; events up=80
    down=40 hold=25 stagnation=4"``.
    """

    name = "adaptive-spsa"
    Options = AdaptiveSPSAOptions
    adaptive = True
