"""The checks of the paper's claims: one function per kind of statement.

Every check reads one row of the claims table (:data:`hqcnbv.experiments.claims.CLAIMS`): the
experiment, the arms and scenes it compares (in the order its docstring names), and the
paper's numbers (``spec.targets``). It returns a :data:`~.rules.Finding`: our numbers in words,
the checks (comparisons of :mod:`~hqcnbv.experiments.claims.rules`) and our numbers as data.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hqcnbv.experiments.claims.rules import (
    COVERAGE_TOL_PP,
    PERCENT_TOL_PP,
    RANGE_TOL_PP,
    REL_TOL,
    Check,
    ClaimData,
    ClaimSpec,
    Finding,
    enough_reach,
    exceeds,
    finite_values,
    near,
    reached,
    within,
)
from hqcnbv.experiments.results import RunSeries
from hqcnbv.experiments.stats import GAP_TOL, Stat, stat

__all__ = [
    "more_views_to_level",
    "coverage_order",
    "coherence_ceiling",
    "convergence",
    "scaling",
    "coverage_lead",
    "coverage_and_views",
    "stops_early",
    "path_reduction",
    "efficiency_gain",
    "spread_over_seeds",
]


def _m(s: Stat) -> float | None:
    return s.mean if s.n else None


def _pct(x: float | None, digits: int = 1) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}f} %"


def _cov(s: Stat) -> str:
    return s.fmt(1, 100.0, " %")


def _level(level: float) -> str:
    return f"{100 * level:g} %"


def _mean_curve(r: RunSeries) -> float:
    return float(np.mean(r.curve(r.max_views)))


def more_views_to_level(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(base, other)``: per scene, ``other`` needs more views than ``base`` to reach
    ``targets["level"]``, by ``targets[scene]`` percent (within :data:`PERCENT_TOL_PP`)."""
    base, other = spec.arms
    level = spec.targets["level"]
    checks, parts, values = [], [], {}
    for s in spec.scenes:
        target = spec.targets[s]
        b = d.vals(base, s, lambda r: r.views_to_censored(level))
        o = d.vals(other, s, lambda r: r.views_to_censored(level))
        sb, so = stat(b), stat(o)
        extra = 100.0 * (so.mean / sb.mean - 1.0) if sb.n and so.n and sb.mean > 0 else None
        reach = {a: reached(d.runs(a, s), level)[0] for a in (base, other)}
        checks.append(Check(f"{s}: {other} needs more views to {_level(level)} than {base}",
                            exceeds(o, b), f"{other} {so.fmt()}, {base} {sb.fmt()}"))
        checks.append(Check(f"{s}: {other}'s extra views within {PERCENT_TOL_PP:g} pp of "
                            f"+{target} %", within(extra, target - PERCENT_TOL_PP,
                                                   target + PERCENT_TOL_PP), _pct(extra)))
        parts.append(f"{s}: {other} {'+' if extra and extra >= 0 else ''}{_pct(extra)} "
                     f"({base} {sb.fmt()}, {other} {so.fmt()} views; reached "
                     f"{_level(level)}: {base} {reach[base]}/{sb.n}, "
                     f"{other} {reach[other]}/{so.n})")
        values[s] = {base: sb.to_dict(), other: so.to_dict(), "extra_pct": extra}
    return "; ".join(parts), checks, values


def coverage_order(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene, each arm's mean coverage over the views exceeds the next arm's."""
    checks, parts, values = [], [], {}
    for s in spec.scenes:
        v = {a: d.vals(a, s, _mean_curve) for a in spec.arms}
        st = {a: stat(x) for a, x in v.items()}
        for hi, lo in zip(spec.arms, spec.arms[1:], strict=False):
            checks.append(Check(f"{s}: {hi}'s mean coverage over views exceeds {lo}'s",
                                exceeds(v[hi], v[lo]), f"{hi} {_cov(st[hi])}, {lo} {_cov(st[lo])}"))
        parts.append(f"{s}: mean coverage over views "
                     + ", ".join(f"{a} {_cov(st[a])}" for a in spec.arms))
        values[s] = {a: x.to_dict() for a, x in st.items()}
    return "; ".join(parts), checks, values


def coherence_ceiling(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(best, worst, between)``, scenes ``(first, second)``: ``worst``'s highest final
    coverage on ``first`` stays below ``targets["max"]``, its mean on ``second`` is near
    ``targets["mean"]``; per scene ``best`` exceeds ``worst`` and ``between`` lies between."""
    best, worst, mid = spec.arms
    s_max, s_mean = spec.scenes
    top, mean = spec.targets["max"], spec.targets["mean"]
    fin = {(a, s): d.vals(a, s, lambda r: r.final_coverage)
           for a in spec.arms for s in spec.scenes}
    st = {k: stat(v) for k, v in fin.items()}
    w_max = max(fin[(worst, s_max)]) if fin[(worst, s_max)] else None
    w_max_pct = None if w_max is None else 100 * w_max
    checks = [
        Check(f"{s_max}: {worst}'s highest coverage (max over runs) <= {top:g} % + "
              f"{COVERAGE_TOL_PP:g} pp", within(w_max_pct, -math.inf, top + COVERAGE_TOL_PP),
              _pct(w_max_pct)),
        Check(f"{s_mean}: {worst}'s mean final coverage within {COVERAGE_TOL_PP:g} pp of "
              f"{mean:g} %", near(st[(worst, s_mean)], mean), _cov(st[(worst, s_mean)])),
    ]
    for s in spec.scenes:
        checks.append(Check(f"{s}: {best}'s final coverage exceeds {worst}'s",
                            exceeds(fin[(best, s)], fin[(worst, s)]),
                            f"{best} {_cov(st[(best, s)])}, {worst} {_cov(st[(worst, s)])}"))
        m = [_m(st[(a, s)]) for a in (worst, mid, best)]
        between = None if any(x is None for x in m) else bool(m[0] < m[1] < m[2])  # type: ignore[operator]
        checks.append(Check(f"{s}: {mid}'s mean final coverage lies between {worst}'s and "
                            f"{best}'s", between, f"{mid} {_cov(st[(mid, s)])}"))
    parts = [f"{s}: highest coverage (mean final) "
             + ", ".join(f"{a} {_cov(st[(a, s)])}" for a in spec.arms) for s in spec.scenes]
    parts.append(f"{worst} max on {s_max} {_pct(w_max_pct)}")
    values: dict[str, Any] = {f"{a}/{s}": x.to_dict() for (a, s), x in st.items()}
    values[f"{worst}_{s_max}_max"] = w_max
    return "; ".join(parts), checks, values


def convergence(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene, the first arm's normalised final gap and iterations to :data:`GAP_TOL` are
    lower than every other arm's."""
    first, *others = spec.arms
    checks, parts, values = [], [], {}
    for s in spec.scenes:
        gap = {a: d.vals(a, s, RunSeries.mean_final_gap) for a in spec.arms}
        its = {a: d.vals(a, s, RunSeries.mean_iters_to_tol) for a in spec.arms}
        sg = {a: stat(v) for a, v in gap.items()}
        si = {a: stat(v) for a, v in its.items()}
        for other in others:
            checks.append(Check(f"{s}: {first}'s normalised final gap is lower than {other}'s",
                                exceeds(gap[other], gap[first]),
                                f"{first} {sg[first].fmt(3)}, {other} {sg[other].fmt(3)}"))
            checks.append(Check(f"{s}: {first} needs fewer iterations than {other} to get "
                                f"within {100 * GAP_TOL:g} % of the initial gap",
                                exceeds(its[other], its[first]),
                                f"{first} {si[first].fmt()}, {other} {si[other].fmt()}"))
        parts.append(f"{s}: final gap " + ", ".join(f"{a} {sg[a].fmt(3)}" for a in spec.arms)
                     + f"; iterations to {100 * GAP_TOL:g} % "
                     + ", ".join(f"{a} {si[a].fmt()}" for a in spec.arms))
        values[s] = {"final_gap": {a: x.to_dict() for a, x in sg.items()},
                     "iters_to_tol": {a: x.to_dict() for a, x in si.items()}}
    return "; ".join(parts), checks, values


def scaling(d: ClaimData, spec: ClaimSpec) -> Finding:
    """One arm: it reaches ``targets["level"]`` within ``targets["views"]`` views on every
    scene but the last; the last needs ``targets["last_views"]`` (within :data:`REL_TOL`),
    ``targets["ratio"]`` +/- ``targets["ratio_tol"]`` times the others' mean."""
    (arm,) = spec.arms
    *small, big = spec.scenes
    t = spec.targets
    level, lv = t["level"], _level(t["level"])
    runs = {s: d.runs(arm, s) for s in spec.scenes}
    st = {s: stat(r.views_to_censored(level) for r in runs[s]) for s in spec.scenes}
    reach = {s: "{}/{} reached".format(*reached(runs[s], level)) for s in spec.scenes}
    checks = [Check(f"{s}: {arm} reaches {lv} within {t['views']:g} views (mean; at least half "
                    f"the runs reach {lv})",
                    enough_reach(within(_m(st[s]), 0, t["views"]), runs[s], level),
                    f"{st[s].fmt()}, {reach[s]}") for s in small]
    need = t["last_views"]
    checks.append(Check(f"{big}: views to {lv} within {100 * REL_TOL:g} % of {need:g} (at least "
                        f"half the runs reach {lv})",
                        enough_reach(within(_m(st[big]), need * (1 - REL_TOL),
                                            need * (1 + REL_TOL)), runs[big], level),
                        f"{st[big].fmt()}, {reach[big]}"))
    means = [st[s].mean for s in small if st[s].n]
    ratio = (st[big].mean / float(np.mean(means))
             if st[big].n and len(means) == len(small) else None)
    r, tol, span = t["ratio"], t["ratio_tol"], f"{small[0]}-{small[-1]}"
    checks.append(Check(f"{big} needs {r:g} +/- {tol:g} times the mean views of {span}",
                        within(ratio, r - tol, r + tol),
                        "n/a" if ratio is None else f"{ratio:.2f}x"))
    ours = "; ".join(f"{s}: {st[s].fmt()} views to {lv} ({reach[s]})" for s in st) + (
        f"; ratio {big}/{span} {ratio:.2f}x" if ratio is not None else "")
    return ours, checks, {s: x.to_dict() for s, x in st.items()} | {"ratio": ratio}


def coverage_lead(d: ClaimData, spec: ClaimSpec) -> Finding:
    """One scene; after ``targets["views"]`` views the first arm's coverage is near
    ``targets["coverage"]``, the best of the other arms' near ``targets["others"]``, and the
    first arm's exceeds each other arm's."""
    (s,) = spec.scenes
    first, *others = spec.arms
    t = spec.targets
    n = t["views"]
    h = d.vals(first, s, lambda r: r.coverage_at(n))
    cl = {a: d.vals(a, s, lambda r: r.coverage_at(n)) for a in others}
    sh, sc = stat(h), {a: stat(x) for a, x in cl.items()}
    best = max((x.mean for x in sc.values() if x.n), default=None)
    best_pct = None if best is None else 100 * best
    checks = [
        Check(f"{s}: {first}'s coverage after {n} views within {COVERAGE_TOL_PP:g} pp of "
              f"{t['coverage']:g} %", near(sh, t["coverage"]), _cov(sh)),
        Check(f"{s}: the best classical mean after {n} views within {COVERAGE_TOL_PP:g} pp of "
              f"{t['others']:g} %", within(best_pct, t["others"] - COVERAGE_TOL_PP,
                                           t["others"] + COVERAGE_TOL_PP), _pct(best_pct)),
    ]
    checks += [Check(f"{s}: {first}'s coverage after {n} views exceeds {a}'s", exceeds(h, cl[a]),
                     f"{a} {_cov(sc[a])}") for a in others]
    ours = f"after {n} views: {first} {_cov(sh)}; " + ", ".join(
        f"{a} {_cov(sc[a])}" for a in others)
    return ours, checks, {first: sh.to_dict(), **{a: x.to_dict() for a, x in sc.items()}}


def coverage_and_views(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(first, second)``, one scene: after ``targets["views"]`` views ``first``'s
    coverage is near ``targets["coverage"]`` and exceeds ``second``'s; ``second`` needs twice
    those views (within :data:`REL_TOL`) to reach ``targets["level"]``."""
    (s,) = spec.scenes
    first, second = spec.arms
    t = spec.targets
    n, level, lv = t["views"], t["level"], _level(t["level"])
    h = d.vals(first, s, lambda r: r.coverage_at(n))
    o = d.vals(second, s, lambda r: r.coverage_at(n))
    oruns = d.runs(second, s)
    sh, so, sov = stat(h), stat(o), stat(finite_values(oruns, lambda r: r.views_to_censored(level)))
    need = 2 * n
    checks = [
        Check(f"{s}: {first}'s coverage after {n} views within {COVERAGE_TOL_PP:g} pp of "
              f"{t['coverage']:g} %", near(sh, t["coverage"]), _cov(sh)),
        Check(f"{s}: {second}'s views to {lv} within {100 * REL_TOL:g} % of {need} (twice {n}; "
              f"at least half the runs reach {lv})",
              enough_reach(within(_m(sov), need * (1 - REL_TOL), need * (1 + REL_TOL)), oruns,
                           level),
              "{} ({}/{} reached)".format(sov.fmt(), *reached(oruns, level))),
        Check(f"{s}: {first}'s coverage after {n} views exceeds {second}'s", exceeds(h, o),
              f"{first} {_cov(sh)}, {second} {_cov(so)}"),
    ]
    ours = (f"after {n} views: {first} {_cov(sh)}, {second} {_cov(so)}; {second} views to "
            f"{lv}: {sov.fmt()}")
    return ours, checks, {f"{first}@{n}": sh.to_dict(), f"{second}@{n}": so.to_dict(),
                          f"{second}_views_to_{100 * level:g}": sov.to_dict()}


def stops_early(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(first, stopper)``, one scene: ``stopper``'s mean final coverage is near
    ``targets["stopper"]`` and most of its runs end before the budget; ``first``'s coverage
    after ``targets["views"]`` views is near ``targets["coverage"]`` and its final coverage
    exceeds ``stopper``'s."""
    (s,) = spec.scenes
    first, stopper = spec.arms
    t = spec.targets
    n = t["views"]
    fr = d.runs(stopper, s)
    ffin = finite_values(fr, lambda r: r.final_coverage)
    hfin = d.vals(first, s, lambda r: r.final_coverage)
    hn = d.vals(first, s, lambda r: r.coverage_at(n))
    sf, sh, shn = stat(ffin), stat(hfin), stat(hn)
    early = [r.terminated_by in ("planner_done", "stalled") and r.n_views < r.max_views
             for r in fr]
    frac = sum(early) / len(early) if early else None
    n_early = "n/a" if frac is None else f"{sum(early)}/{len(early)}"
    checks = [
        Check(f"{s}: {stopper}'s mean final coverage within {COVERAGE_TOL_PP:g} pp of "
              f"{t['stopper']:g} %", near(sf, t["stopper"]), _cov(sf)),
        Check(f"{s}: {stopper} stops early (most runs end before the view budget, by the "
              "planner or stalling)", None if frac is None else frac > 0.5,
              "n/a" if frac is None else f"{n_early} runs"),
        Check(f"{s}: {first}'s coverage after {n} views within {COVERAGE_TOL_PP:g} pp of "
              f"{t['coverage']:g} %", near(shn, t["coverage"]), _cov(shn)),
        Check(f"{s}: {first}'s final coverage exceeds {stopper}'s", exceeds(hfin, ffin),
              f"{first} {_cov(sh)}, {stopper} {_cov(sf)}"),
    ]
    ours = (f"{stopper} final {_cov(sf)} (stopped early: {n_early}); {first} after {n} views "
            f"{_cov(shn)}, final {_cov(sh)}")
    return ours, checks, {f"{stopper}_final": sf.to_dict(), f"{first}@{n}": shn.to_dict(),
                          f"{first}_final": sh.to_dict(),
                          f"{stopper.lower()}_early_fraction": frac}


def path_reduction(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(first, second)``: per scene, ``first``'s path to the stop level is shorter than
    ``second``'s, by a percentage in ``targets["range"]`` (widened by :data:`RANGE_TOL_PP`);
    on a scene with a target ``(first, second)`` of path lengths, both are near them."""
    first, second = spec.arms
    low, high = spec.targets["range"]
    lo, hi = low - RANGE_TOL_PP, high + RANGE_TOL_PP
    checks, parts, values = [], [], {}
    for s in spec.scenes:
        h = d.vals(first, s, lambda r: r.path_at_stop(d.stop))
        o = d.vals(second, s, lambda r: r.path_at_stop(d.stop))
        sh, so = stat(h), stat(o)
        red = 100.0 * (1.0 - sh.mean / so.mean) if sh.n and so.n and so.mean > 0 else None
        checks.append(Check(f"{s}: {first}'s path is shorter than {second}'s", exceeds(o, h),
                            f"{first} {sh.fmt()}, {second} {so.fmt()} units"))
        checks.append(Check(f"{s}: the reduction lies in [{lo:g}, {hi:g}] %", within(red, lo, hi),
                            _pct(red)))
        parts.append(f"{s}: {first} {sh.fmt()} vs {second} {so.fmt()} units ({_pct(red)} shorter)")
        values[s] = {first: sh.to_dict(), second: so.to_dict(), "reduction_pct": red}
        for arm, st, length in zip((first, second), (sh, so), spec.targets.get(s, ()),
                                   strict=False):
            checks.append(Check(f"{s}: {arm}'s path within {100 * REL_TOL:g} % of {length:g} "
                                "units", within(_m(st), length * (1 - REL_TOL),
                                                length * (1 + REL_TOL)), st.fmt()))
    return "; ".join(parts), checks, values


def efficiency_gain(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene, the first arm's efficiency at the stop level exceeds every other arm's, by a
    percentage in ``targets["range"]`` (widened by :data:`RANGE_TOL_PP`)."""
    first, *others = spec.arms
    low, high = spec.targets["range"]
    lo, hi = low - RANGE_TOL_PP, high + RANGE_TOL_PP
    checks, parts = [], []
    values: dict[str, dict[str, Any]] = {}
    for s in spec.scenes:
        h = d.vals(first, s, lambda r: r.efficiency(d.stop))
        sh = stat(h)
        values[s] = {first: sh.to_dict()}
        for a in others:
            o = d.vals(a, s, lambda r: r.efficiency(d.stop))
            so = stat(o)
            gain = 100.0 * (sh.mean / so.mean - 1.0) if sh.n and so.n and so.mean > 0 else None
            checks.append(Check(f"{s}: {first}'s efficiency exceeds {a}'s", exceeds(h, o),
                                f"{first} {sh.fmt(2)}, {a} {so.fmt(2)} %/unit"))
            checks.append(Check(f"{s}: the gain over {a} lies in [{lo:g}, {hi:g}] %",
                                within(gain, lo, hi), _pct(gain)))
            parts.append(f"{s} vs {a}: {_pct(gain)}")
            values[s][a] = so.to_dict()
            values[s][f"gain_vs_{a}_pct"] = gain
    return "; ".join(parts), checks, values


def spread_over_seeds(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene, the first arm's std of coverage over seeds, averaged over the views
    ``targets["views"]`` (inclusive), is lower than every other arm's."""
    first, *others = spec.arms
    v0, v1 = spec.targets["views"]

    def spread(arm: str, s: str) -> float | None:
        runs = d.runs(arm, s)
        if len(runs) < 2:
            return None
        cov = np.asarray([[r.coverage_at(k) for k in range(v0, v1 + 1)] for r in runs])
        return float(np.mean(np.std(cov, axis=0, ddof=1)))

    def pct(x: float | None) -> str:
        return _pct(None if x is None else 100 * x, 2)

    checks, parts = [], []
    values: dict[str, dict[str, float | None]] = {}
    for s in spec.scenes:
        hs = spread(first, s)
        values[s] = {first: hs}
        for a in others:
            os_ = spread(a, s)
            values[s][a] = os_
            ok = None if hs is None or os_ is None else bool(hs < os_)
            checks.append(Check(f"{s}: {first}'s std of coverage over seeds (mean over views "
                                f"{v0}-{v1}) is lower than {a}'s", ok, f"{pct(hs)} vs {pct(os_)}"))
        parts.append(f"{s}: std {first} {pct(hs)}, "
                     + ", ".join(f"{a} {pct(values[s][a])}" for a in others))
    same = sorted({a for s in values for a in others if values[s].get(a) == 0.0})
    if same:
        parts.append(f"{', '.join(same)}: identical runs across seeds (deterministic for a "
                     "fixed start pose)")
    return "; ".join(parts), checks, values
