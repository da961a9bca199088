"""Paired comparisons over seeds: percentile-bootstrap intervals of a paired difference. Two arms
run on the same seeds see the same start pose and the same random numbers (common random
numbers), so they are compared *paired by seed*, the statistic computed on the pairs
``(a_i, b_i)`` of one seed index ``i``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "RESAMPLES",
    "SEED",
    "CONFIDENCE",
    "MIN_PAIRS",
    "Interval",
    "as_by_seed",
    "pair",
    "resample_indices",
    "bootstrap",
    "mean_interval",
    "paired_difference",
    "cluster_paired_difference",
    "excludes_zero",
]

#: Bootstrap resamples per interval.
RESAMPLES = 10_000
#: Seed of the generator that draws the resample indices.
SEED = 20250612
#: Coverage probability of the intervals.
CONFIDENCE = 0.95
#: Pairs needed for an interval (one pair has no spread to resample).
MIN_PAIRS = 2


@dataclass(frozen=True)
class Interval:
    """A point estimate with its percentile-bootstrap interval.

    Attributes
    ----------
    estimate : float
        The statistic on the data (all pairs once).
    low, high : float
        The ``(1 - CONFIDENCE) / 2`` and ``(1 + CONFIDENCE) / 2`` quantiles over resamples.
    n : int
        Pairs (or values) behind it.
    """

    estimate: float
    low: float
    high: float
    n: int

    def fmt(self, digits: int = 1, scale: float = 1.0, unit: str = "", *,
            signed: bool = False) -> str:
        """``"est [low, high]"`` (scaled), e.g. ``"+3.1 [0.4, 5.9] pp"``; ``"est (n=N)"``
        without an interval (one value)."""
        sign = "+" if signed else ""
        e, lo, hi = (f"{v * scale:{sign}.{digits}f}" for v in (self.estimate, self.low,
                                                             self.high))
        if not (math.isfinite(self.low) and math.isfinite(self.high)):
            return f"{e}{unit} (n={self.n})"
        return f"{e} [{lo}, {hi}]{unit}"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (a missing bound is ``None``)."""
        def f(v: float) -> float | None:
            return v if math.isfinite(v) else None
        return {"estimate": f(self.estimate), "low": f(self.low), "high": f(self.high),
                "n": self.n}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Interval:
        def f(v: Any) -> float:
            return math.nan if v is None else float(v)
        return cls(f(d["estimate"]), f(d["low"]), f(d["high"]), int(d["n"]))


def as_by_seed(values: Mapping[int, float] | Sequence[float]) -> dict[int, float]:
    """Values by seed index; a sequence is indexed by position. Non-finite values are dropped."""
    items = values.items() if isinstance(values, Mapping) else enumerate(values)
    out = {}
    for k, v in items:
        if v is not None and math.isfinite(float(v)):
            out[int(k)] = float(v)
    return out


def pair(a: Mapping[int, float] | Sequence[float], b: Mapping[int, float] | Sequence[float]
         ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The values of the seeds both ``a`` and ``b`` have, in seed order."""
    da, db = as_by_seed(a), as_by_seed(b)
    seeds = sorted(set(da) & set(db))
    return (np.asarray([da[s] for s in seeds], dtype=float),
            np.asarray([db[s] for s in seeds], dtype=float))


@lru_cache(maxsize=64)
def _indices(n: int) -> NDArray[np.intp]:
    rng = np.random.default_rng(SEED)
    idx = rng.integers(0, n, size=(RESAMPLES, n))
    idx.setflags(write=False)
    return idx


def resample_indices(n: int) -> NDArray[np.intp]:
    """The ``(RESAMPLES, n)`` resample indices of ``n`` pairs (read-only, the same every call)."""
    return _indices(int(n))


def bootstrap(statistic: Callable[[NDArray[np.intp]], NDArray[np.float64]], n: int
              ) -> Interval | None:
    """Percentile interval of a statistic over resamples of ``n`` pairs.

    Parameters
    ----------
    statistic : callable
        Maps an index array of shape ``(R, n)`` to the statistic of each of the ``R``
        resamples, shape ``(R,)`` (vectorised over resamples).
    n : int
        Number of pairs.

    Returns
    -------
    Interval or None
        ``None`` with fewer than :data:`MIN_PAIRS` pairs or a non-finite estimate.

    Notes
    -----
    The bootstrap (Efron and Tibshirani, *An Introduction to the Bootstrap*, 1993, ch. 13) draws
    :data:`RESAMPLES` resamples of the ``n`` pairs with replacement, computes the statistic on each
    and takes its 2.5 % and 97.5 % quantiles (:data:`CONFIDENCE`). The resample indices come from
    ``numpy.random.default_rng(SEED)``, drawn afresh for every ``n``, so an interval depends only on
    its data, never on which other intervals were computed before. "A exceeds B" means that the
    interval of ``A - B`` lies above 0 (:func:`excludes_zero`); with fewer than :data:`MIN_PAIRS`
    pairs there is no interval (no data).
    """
    if n < MIN_PAIRS:
        return None
    est = float(statistic(np.arange(n)[None, :])[0])
    if not math.isfinite(est):
        return None
    boot = np.asarray(statistic(resample_indices(n)), dtype=float)
    boot = boot[np.isfinite(boot)]
    if boot.size == 0:
        return None
    alpha = (1.0 - CONFIDENCE) / 2.0
    lo, hi = np.quantile(boot, [alpha, 1.0 - alpha])
    return Interval(est, float(lo), float(hi), int(n))


def mean_interval(values: Mapping[int, float] | Sequence[float]) -> Interval | None:
    """The mean of ``values`` with its bootstrap interval (one arm, no pairing).

    One value gives its mean with NaN bounds (no interval); no value gives ``None``.
    """
    x = np.asarray(list(as_by_seed(values).values()), dtype=float)
    if x.size == 1:
        return Interval(float(x[0]), math.nan, math.nan, 1)
    return _constant(x) or bootstrap(lambda idx: x[idx].mean(axis=1), x.size)


def _constant(x: NDArray[np.float64]) -> Interval | None:
    """The interval of a mean of equal values: every resample gives that value."""
    if x.size >= MIN_PAIRS and bool(np.all(x == x[0])):
        return Interval(float(x[0]), float(x[0]), float(x[0]), int(x.size))
    return None


def paired_difference(a: Mapping[int, float] | Sequence[float],
                      b: Mapping[int, float] | Sequence[float]) -> Interval | None:
    """Mean of the paired differences ``a_i - b_i`` over the seeds both have, with interval."""
    xa, xb = pair(a, b)
    d = xa - xb
    return _constant(d) or bootstrap(lambda idx: d[idx].mean(axis=1), d.size)


def cluster_paired_difference(a: Mapping[str, Mapping[int, float] | Sequence[float]],
                              b: Mapping[str, Mapping[int, float] | Sequence[float]]
                              ) -> Interval | None:
    """Mean over scenes of the scenes' mean paired differences ``a - b``, with a two-stage
    (cluster) bootstrap interval: scenes resampled, seeds resampled within each.

    Parameters
    ----------
    a, b : Mapping of scene to values by seed
        Per scene, the values of each arm by seed index (paired within the scene).

    Returns
    -------
    Interval or None
        ``n`` is the number of scenes; ``None`` with fewer than :data:`MIN_PAIRS` scenes that
        have a pair.

    Notes
    -----
    Runs of one scene share its geometry (and, with fixed starts, everything but the
    planner's random numbers), so they are not independent replicates of the population of
    scenes: the scene is the unit. Stage one draws ``S`` scenes with replacement from the
    ``S`` scenes; stage two draws, for every drawn scene, its ``n_j`` pairs with replacement;
    the statistic is the mean of the drawn scenes' mean differences (every scene weighs the
    same, whatever its number of seeds; Davison and Hinkley, *Bootstrap Methods and their
    Application*, 1997, sec. 3.8). The draws come from ``default_rng(SEED)``, so the
    interval depends only on its data.
    """
    diffs = []
    for scene in sorted(set(a) & set(b)):
        xa, xb = pair(a[scene], b[scene])
        if xa.size:
            diffs.append(xa - xb)
    n_s = len(diffs)
    if n_s < MIN_PAIRS:
        return None
    means = np.array([d.mean() for d in diffs])
    est = float(means.mean())
    rng = np.random.default_rng(SEED)
    pick = rng.integers(0, n_s, size=(RESAMPLES, n_s))
    slot = np.empty(pick.shape, dtype=float)
    for j, d in enumerate(diffs):
        where = pick == j
        count = int(where.sum())
        if count:
            idx = rng.integers(0, d.size, size=(count, d.size))
            slot[where] = d[idx].mean(axis=1)
    boot = slot.mean(axis=1)
    alpha = (1.0 - CONFIDENCE) / 2.0
    lo, hi = np.quantile(boot, [alpha, 1.0 - alpha])
    return Interval(est, float(lo), float(hi), n_s)


def excludes_zero(iv: Interval | None, direction: int = 1) -> bool | None:
    """Whether the interval lies above 0 (``direction=1``) or below 0 (``-1``).

    ``None`` without an interval. The bounds must be strictly away from 0: a difference that
    is exactly 0 in every resample does not exceed.
    """
    if iv is None:
        return None
    return bool(iv.low > 0.0) if direction > 0 else bool(iv.high < 0.0)
