"""Checks of the comparison claims (6-11): HQC-NBV against the classical planners, each check
comparing the claim's first arm with the others, paired by seed, with context rows (never
part of the verdict) for the arms of ``spec.context``, e.g. our ``greedy``; path length and
efficiency are read at the common coverage level of the claim's arms on the scene, with the
mean coverage over the common path beside them (:mod:`hqcnbv.experiments.metrics`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.experiments.bootstrap import bootstrap, excludes_zero, pair
from hqcnbv.experiments.claims.format import (
    compare_check,
    cov,
    diff_text,
    level_text,
    mean_of,
    pct,
    ratio_pct,
    stat_of,
)
from hqcnbv.experiments.claims.rules import (
    COVERAGE_TOL_PP,
    RANGE_TOL_PP,
    REL_TOL,
    Check,
    ClaimData,
    ClaimSpec,
    Finding,
    enough_reach,
    near,
    reached,
    within,
)
from hqcnbv.experiments.metrics import coverage_auc, efficiency_at, path_to
from hqcnbv.experiments.results import RunSeries

__all__ = [
    "coverage_lead",
    "coverage_and_views",
    "stops_early",
    "path_reduction",
    "efficiency_gain",
    "spread_over_seeds",
]


def _near_check(description: str, s: Any, target: float) -> Check:
    return Check(description, near(s, target), cov(s), f"mean within {COVERAGE_TOL_PP:g} pp")


def _after(n: int) -> Callable[[RunSeries], float]:
    return lambda r: r.coverage_at(n)


def _at(fn: Callable[[RunSeries, float], float | None], level: float
        ) -> Callable[[RunSeries], float | None]:
    return lambda r: fn(r, level)


def coverage_lead(d: ClaimData, spec: ClaimSpec) -> Finding:
    """One scene; after ``targets["views"]`` views the first arm's coverage is near
    ``targets["coverage"]``, the best of the other arms' near ``targets["others"]``, and the
    first arm's exceeds each other arm's (paired; context arms as context rows)."""
    (s,) = spec.scenes
    first, *others = spec.arms
    t = spec.targets
    n = t["views"]
    h = d.by_seed(first, s, _after(n))
    cl = {a: d.by_seed(a, s, _after(n)) for a in (*others, *spec.context)}
    sh, sc = stat_of(h), {a: stat_of(x) for a, x in cl.items()}
    best = max((sc[a].mean for a in others if sc[a].n), default=None)
    best_pct = None if best is None else 100 * best
    checks = [
        _near_check(f"{s}: {first}'s coverage after {n} views near {t['coverage']:g} %", sh,
                    t["coverage"]),
        Check(f"{s}: the best classical coverage after {n} views near {t['others']:g} %",
              within(best_pct, t["others"] - COVERAGE_TOL_PP, t["others"] + COVERAGE_TOL_PP),
              pct(best_pct), f"best mean within {COVERAGE_TOL_PP:g} pp"),
    ]
    checks += [compare_check(f"{s}: {first}'s coverage after {n} views exceeds {a}'s",
                             (first, h), (a, cl[a]), 1, scale=100.0, unit=" %",
                             context=a in spec.context) for a in cl]
    ours = f"after {n} views: {first} {cov(sh)}; " + ", ".join(
        f"{a} {cov(sc[a])}" for a in cl)
    return ours, checks, {first: sh.to_dict(), **{a: x.to_dict() for a, x in sc.items()}}


def coverage_and_views(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(first, second)``, one scene: after ``targets["views"]`` views ``first``'s
    coverage is near ``targets["coverage"]`` and exceeds ``second``'s; ``second`` needs twice
    those views (within :data:`REL_TOL`) to reach ``targets["level"]``."""
    (s,) = spec.scenes
    first, second = spec.arms
    t = spec.targets
    n, level, lv = t["views"], t["level"], level_text(t["level"])
    h = d.by_seed(first, s, _after(n))
    o = d.by_seed(second, s, _after(n))
    oruns = d.runs(second, s)
    sh, so = stat_of(h), stat_of(o)
    sov = stat_of(d.by_seed(second, s, lambda r: r.views_to_censored(level)))
    need = 2 * n
    checks = [
        _near_check(f"{s}: {first}'s coverage after {n} views near {t['coverage']:g} %", sh,
                    t["coverage"]),
        Check(f"{s}: {second} needs about twice {n} views to reach {lv}",
              enough_reach(within(mean_of(sov), need * (1 - REL_TOL), need * (1 + REL_TOL)),
                           oruns, level),
              "{} ({}/{} reached)".format(sov.fmt(), *reached(oruns, level)),
              f"mean within {100 * REL_TOL:g} % of {need}; at least half the runs reach {lv}"),
        compare_check(f"{s}: {first}'s coverage after {n} views exceeds {second}'s",
                      (first, h), (second, o), 1, scale=100.0, unit=" %"),
    ]
    checks += [compare_check(f"{s}: {first}'s coverage after {n} views exceeds {a}'s",
                             (first, h), (a, d.by_seed(a, s, _after(n))), 1, scale=100.0,
                             unit=" %", context=True) for a in spec.context]
    ours = (f"after {n} views: {first} {cov(sh)}, {second} {cov(so)}; {second} views to "
            f"{lv}: {sov.fmt()}")
    return ours, checks, {f"{first}@{n}": sh.to_dict(), f"{second}@{n}": so.to_dict(),
                          f"{second}_views_to_{100 * level:g}": sov.to_dict()}


def stops_early(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(first, stopper)``, one scene: ``stopper``'s mean final coverage is near
    ``targets["stopper"]`` and most of its runs end before the budget; ``first``'s coverage
    after ``targets["views"]`` views is near ``targets["coverage"]`` and its final coverage
    exceeds ``stopper``'s (paired)."""
    (s,) = spec.scenes
    first, stopper = spec.arms
    t = spec.targets
    n = t["views"]
    fr = d.runs(stopper, s)
    ffin = d.by_seed(stopper, s, lambda r: r.final_coverage)
    hfin = d.by_seed(first, s, lambda r: r.final_coverage)
    sf, sh, shn = stat_of(ffin), stat_of(hfin), stat_of(d.by_seed(first, s, _after(n)))
    early = [r.terminated_by in ("planner_done", "stalled") and r.n_views < r.max_views
             for r in fr]
    frac = sum(early) / len(early) if early else None
    n_early = "n/a" if frac is None else f"{sum(early)}/{len(early)}"
    checks = [
        _near_check(f"{s}: {stopper}'s mean final coverage near {t['stopper']:g} %", sf,
                    t["stopper"]),
        Check(f"{s}: {stopper} stops early", None if frac is None else frac > 0.5,
              "n/a" if frac is None else f"{n_early} runs",
              "most runs end before the view budget (planner done or stalled)"),
        _near_check(f"{s}: {first}'s coverage after {n} views near {t['coverage']:g} %", shn,
                    t["coverage"]),
        compare_check(f"{s}: {first}'s final coverage exceeds {stopper}'s", (first, hfin),
                      (stopper, ffin), 1, scale=100.0, unit=" %"),
    ]
    checks += [compare_check(f"{s}: {first}'s final coverage exceeds {a}'s", (first, hfin),
                             (a, d.by_seed(a, s, lambda r: r.final_coverage)), 1, scale=100.0,
                             unit=" %", context=True) for a in spec.context]
    ours = (f"{stopper} final {cov(sf)} (stopped early: {n_early}); {first} after {n} views "
            f"{cov(shn)}, final {cov(sh)}")
    return ours, checks, {f"{stopper}_final": sf.to_dict(), f"{first}@{n}": shn.to_dict(),
                          f"{first}_final": sh.to_dict(),
                          f"{stopper.lower()}_early_fraction": frac}


def _relative(a: dict[int, float], b: dict[int, float], sign: float
              ) -> tuple[float | None, str]:
    """``100 sign (mean(a) / mean(b) - 1)`` over paired seeds, with its interval as text."""
    xa, xb = pair(a, b)
    if not xa.size or xb.mean() <= 0:
        return None, "n/a"
    value = 100.0 * sign * (xa.mean() / xb.mean() - 1.0)
    iv = bootstrap(ratio_pct(xa, xb, sign), xa.size)
    return float(value), pct(value) + ("" if iv is None else
                                       f" (paired 95 % CI [{iv.low:.1f}, {iv.high:.1f}] %)")


def _auc_rows(d: ClaimData, s: str, first: str, others: tuple[str, ...],
              arms: tuple[str, ...]) -> list[Check]:
    """Context rows: the first arm's mean coverage over the common path exceeds each other's;
    the path is common to ``arms`` (the claim's) for the claim's own arms, else to the pair."""
    out = []
    for a in others:
        _, path = d.levels(arms if a in arms else (first, a), s)
        if path is None:
            continue
        auc = {x: d.by_seed(x, s, _at(coverage_auc, path)) for x in (first, a)}
        out.append(compare_check(f"{s}: {first}'s mean coverage over the first {path:.1f} units "
                                 f"of path exceeds {a}'s", (first, auc[first]), (a, auc[a]), 1,
                                 scale=100.0, unit=" %", context=True))
    return out


def _at_level(d: ClaimData, s: str, arms: tuple[str, ...],
              fn: Callable[[RunSeries, float], float | None]
              ) -> tuple[float | None, dict[str, dict[int, float]]]:
    """The common level of ``arms`` on ``s`` and each arm's values of ``fn`` there."""
    level, _ = d.levels(arms, s)
    return level, {a: ({} if level is None else d.by_seed(a, s, _at(fn, level))) for a in arms}


def path_reduction(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(first, second)``: per scene, ``first``'s path to the common coverage level of
    the two is shorter than ``second``'s (paired), by a percentage in ``targets["range"]``
    (widened by :data:`RANGE_TOL_PP`); on a scene with a target ``(first, second)`` of path
    lengths, both are near them. Context: each context arm against ``first`` at the level
    common to the pair, and the mean coverage over the common path."""
    first, second = spec.arms
    low, high = spec.targets["range"]
    lo, hi = low - RANGE_TOL_PP, high + RANGE_TOL_PP
    checks: list[Check] = []
    parts, values = [], {}
    for s in spec.scenes:
        level, p = _at_level(d, s, spec.arms, path_to)
        lv = level_text(level)
        sh, so = stat_of(p[first]), stat_of(p[second])
        red, red_txt = _relative(p[first], p[second], -1.0)
        checks.append(compare_check(f"{s}: {first}'s path to {lv} is shorter than {second}'s",
                                    (first, p[first]), (second, p[second]), -1, unit=" units"))
        checks.append(Check(f"{s}: {first}'s path to {lv} is {low:g}-{high:g} % shorter",
                            within(red, lo, hi), red_txt,
                            f"reduction of the paired means in [{lo:g}, {hi:g}] %"))
        for arm, length in zip((first, second), spec.targets.get(s, ()), strict=False):
            st = stat_of(p[arm])
            checks.append(Check(f"{s}: {arm}'s path to {lv} near {length:g} units",
                                within(mean_of(st), length * (1 - REL_TOL),
                                       length * (1 + REL_TOL)), st.fmt(),
                                f"mean within {100 * REL_TOL:g} %"))
        for a in spec.context:
            clv, cp = _at_level(d, s, (first, a), path_to)
            checks.append(compare_check(f"{s}: {first}'s path to {level_text(clv)} is shorter "
                                        f"than {a}'s", (first, cp[first]), (a, cp[a]), -1,
                                        unit=" units", context=True))
        checks += _auc_rows(d, s, first, (second, *spec.context), spec.arms)
        parts.append(f"{s} (to {lv}): {first} {sh.fmt()} vs {second} {so.fmt()} units "
                     f"({red_txt} shorter)")
        values[s] = {first: sh.to_dict(), second: so.to_dict(), "reduction_pct": red,
                     "level": level, "common_path": d.levels(spec.arms, s)[1]}
    return "; ".join(parts), checks, values


def efficiency_gain(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene, the first arm's efficiency at the common coverage level of the claim's arms
    exceeds every other arm's (paired), by a percentage in ``targets["range"]`` (widened by
    :data:`RANGE_TOL_PP`). Context: each context arm against the first at the level common to
    the pair, and the mean coverage over the common path."""
    first, *others = spec.arms
    low, high = spec.targets["range"]
    lo, hi = low - RANGE_TOL_PP, high + RANGE_TOL_PP
    checks: list[Check] = []
    parts = []
    values: dict[str, dict[str, Any]] = {}
    for s in spec.scenes:
        level, e = _at_level(d, s, spec.arms, efficiency_at)
        values[s] = {first: stat_of(e[first]).to_dict(), "level": level}
        for a in (*others, *spec.context):
            ctx = a in spec.context
            alv, ae = (level, e) if not ctx else _at_level(d, s, (first, a), efficiency_at)
            lv = level_text(alv)
            checks.append(compare_check(f"{s}: {first}'s efficiency at {lv} exceeds {a}'s",
                                        (first, ae[first]), (a, ae[a]), 1, digits=2,
                                        unit=" %/unit", context=ctx))
            gain, gain_txt = _relative(ae[first], ae[a], 1.0)
            if not ctx:
                checks.append(Check(f"{s}: {first}'s efficiency at {lv} is {low:g}-{high:g} % "
                                    f"higher than {a}'s", within(gain, lo, hi), gain_txt,
                                    f"gain of the paired means in [{lo:g}, {hi:g}] %"))
            parts.append(f"{s} vs {a} (at {lv}): {gain_txt}")
            values[s][a] = stat_of(ae[a]).to_dict()
            values[s][f"gain_vs_{a}_pct"] = gain
        checks += _auc_rows(d, s, first, (*others, *spec.context), spec.arms)
    return "; ".join(parts), checks, values


def _spread(curves: NDArray[np.float64]) -> Callable[[NDArray[np.intp]], NDArray[np.float64]]:
    """Resample statistic: the std over seeds (ddof 1) of coverage, averaged over views."""
    def fn(idx: NDArray[np.intp]) -> NDArray[np.float64]:
        return np.asarray(curves[idx].std(axis=1, ddof=1).mean(axis=1), dtype=float)
    return fn


def _spread_diff(a: NDArray[np.float64], b: NDArray[np.float64]
                 ) -> Callable[[NDArray[np.intp]], NDArray[np.float64]]:
    """Resample statistic: spread of ``a`` minus spread of ``b`` (the same seeds drawn)."""
    sa, sb = _spread(a), _spread(b)
    return lambda idx: sa(idx) - sb(idx)


def spread_over_seeds(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene, the first arm's std of coverage over seeds, averaged over the views
    ``targets["views"]`` (inclusive), is lower than every other arm's: the paired bootstrap
    interval (resampling seeds) of the difference of spreads lies below 0."""
    first, *others = spec.arms
    v0, v1 = spec.targets["views"]

    def curves(arm: str, s: str) -> dict[int, NDArray[np.float64]]:
        return {r.seed_index: np.asarray([r.coverage_at(k) for k in range(v0, v1 + 1)])
                for r in d.runs(arm, s)}

    def spread(c: dict[int, NDArray[np.float64]]) -> float | None:
        if len(c) < 2:
            return None
        return float(np.mean(np.std(np.asarray(list(c.values())), axis=0, ddof=1)))

    checks, parts = [], []
    values: dict[str, dict[str, float | None]] = {}
    for s in spec.scenes:
        cf = curves(first, s)
        values[s] = {first: spread(cf)}
        for a in (*others, *spec.context):
            ca = curves(a, s)
            values[s][a] = spread(ca)
            seeds = sorted(set(cf) & set(ca))
            iv = None
            if len(seeds) >= 2:
                iv = bootstrap(_spread_diff(np.asarray([cf[k] for k in seeds]),
                                            np.asarray([ca[k] for k in seeds])), len(seeds))
            checks.append(Check(f"{s}: {first}'s spread of coverage over seeds (views {v0}-{v1}) "
                                f"is lower than {a}'s", excludes_zero(iv, -1),
                                f"{first} {pct(_pp(values[s][first]), 2)}, "
                                f"{a} {pct(_pp(values[s][a]), 2)}; "
                                f"{first} - {a} {diff_text(iv, 2, 100.0, ' pp')}",
                                f"paired 95 % CI (resampling seeds) of {first} - {a} < 0",
                                a in spec.context))
        parts.append(f"{s}: std {first} {pct(_pp(values[s][first]), 2)}, "
                     + ", ".join(f"{a} {pct(_pp(values[s][a]), 2)}"
                                 for a in (*others, *spec.context)))
    same = sorted({a for s in values for a in others if values[s].get(a) == 0.0})
    if same:
        parts.append(f"{', '.join(same)}: identical runs across seeds (deterministic for a "
                     "fixed start pose)")
    return "; ".join(parts), checks, values


def _pp(x: float | None) -> float | None:
    return None if x is None else 100.0 * x
