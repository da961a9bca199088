"""Shared pieces of the claim checks: number formats and the paired comparison row."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import NDArray

from hqcnbv.experiments.bootstrap import Interval, excludes_zero, paired_difference
from hqcnbv.experiments.claims.rules import Check
from hqcnbv.experiments.stats import Stat, stat

__all__ = ["mean_of", "pct", "cov", "level_text", "stat_of", "compare_check", "diff_text",
           "ratio_pct"]


def mean_of(s: Stat) -> float | None:
    """The mean, ``None`` without values."""
    return s.mean if s.n else None


def pct(x: float | None, digits: int = 1) -> str:
    """``"x %"`` or ``"n/a"``."""
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}f} %"


def cov(s: Stat) -> str:
    """A coverage statistic in percent."""
    return s.fmt(1, 100.0, " %")


def level_text(level: float | None) -> str:
    """A coverage level in percent (``"n/a"`` without one)."""
    return "n/a" if level is None else f"{100 * level:g} %"


def stat_of(by_seed: Mapping[int, float]) -> Stat:
    """:class:`Stat` of values by seed."""
    return stat(by_seed.values())


def diff_text(iv: Interval | None, digits: int = 1, scale: float = 1.0, unit: str = "") -> str:
    """A paired difference: ``"diff +x [lo, hi] unit, n pairs"``."""
    if iv is None:
        return "fewer than 2 pairs"
    return f"diff {iv.fmt(digits, scale, unit, signed=True)}, {iv.n} pairs"


def compare_check(description: str, a: tuple[str, Mapping[int, float]],
                  b: tuple[str, Mapping[int, float]], direction: int, *, digits: int = 1,
                  scale: float = 1.0, unit: str = "", context: bool = False) -> Check:
    """A check that ``a`` exceeds ``b`` (``direction=1``) or is lower (``-1``), paired by seed.

    Parameters
    ----------
    description : str
        What is compared.
    a, b : (label, values by seed)
        The two arms.
    direction : int
        ``1``: passes if the paired 95 % interval of ``a - b`` lies above 0; ``-1``: below 0.
    digits, scale, unit
        How values are shown (a difference of values in ``" %"`` is shown in ``" pp"``).
    context : bool
        A context row (not part of the verdict).
    """
    (na, va), (nb, vb) = a, b
    iv = paired_difference(va, vb)
    sa, sb = stat_of(va), stat_of(vb)
    # a difference of coverages is in percentage points
    dunit = " pp" if unit.strip() == "%" else unit
    value = (f"{na} {sa.fmt(digits, scale, unit)}, {nb} {sb.fmt(digits, scale, unit)}; "
             f"{na} - {nb} {diff_text(iv, digits, scale, dunit)}")
    rule = f"paired 95 % CI of {na} - {nb} {'>' if direction > 0 else '<'} 0"
    return Check(description, excludes_zero(iv, direction), value, rule, context)


def ratio_pct(num: NDArray[np.float64], den: NDArray[np.float64], sign: float = 1.0
              ) -> Callable[[NDArray[np.intp]], NDArray[np.float64]]:
    """Resample statistic ``100 sign (mean(num) / mean(den) - 1)`` over paired indices (NaN
    where the denominator's mean is not positive)."""
    def fn(idx: NDArray[np.intp]) -> NDArray[np.float64]:
        d = den[idx].mean(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(np.where(d > 0, 100.0 * sign * (num[idx].mean(axis=1) / d - 1.0),
                                       np.nan), dtype=float)
    return fn
