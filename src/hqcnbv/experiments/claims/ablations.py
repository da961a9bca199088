"""Checks of the ablation and scaling claims (1-5): HQC variants against each other."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hqcnbv.experiments.bootstrap import bootstrap, excludes_zero, pair, paired_difference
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
    PERCENT_TOL_PP,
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
from hqcnbv.experiments.results import RunSeries
from hqcnbv.experiments.stats import GAP_TOL, stat

__all__ = [
    "more_views_to_level",
    "coverage_order",
    "coherence_ceiling",
    "convergence",
    "scaling",
    "mean_curve",
]


def mean_curve(r: RunSeries) -> float:
    """Mean coverage over views ``1..max_views`` (padded with the final coverage)."""
    return float(np.mean(r.curve(r.max_views)))


def more_views_to_level(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(base, other)``: per scene, ``other`` needs more views than ``base`` to reach
    ``targets["level"]`` (paired), by ``targets[scene]`` percent (the ratio of the means over
    seeds, within :data:`PERCENT_TOL_PP`)."""
    base, other = spec.arms
    level = spec.targets["level"]
    checks, parts, values = [], [], {}
    for s in spec.scenes:
        target = spec.targets[s]
        b = d.by_seed(base, s, lambda r: r.views_to_censored(level))
        o = d.by_seed(other, s, lambda r: r.views_to_censored(level))
        sb, so = stat_of(b), stat_of(o)
        extra = 100.0 * (so.mean / sb.mean - 1.0) if sb.n and so.n and sb.mean > 0 else None
        po, pb = pair(o, b)
        extra_iv = bootstrap(ratio_pct(po, pb), po.size)
        reach = {a: reached(d.runs(a, s), level)[0] for a in (base, other)}
        checks.append(compare_check(f"{s}: {other} needs more views to {level_text(level)} "
                                    f"than {base}", (other, o), (base, b), 1))
        lo, hi = target - PERCENT_TOL_PP, target + PERCENT_TOL_PP
        checks.append(Check(f"{s}: {other}'s extra views near +{target} %",
                            within(extra, lo, hi),
                            pct(extra) + ("" if extra_iv is None else
                                          f" (paired 95 % CI [{extra_iv.low:.1f}, "
                                          f"{extra_iv.high:.1f}] %)"),
                            f"mean ratio within {PERCENT_TOL_PP:g} pp: [{lo:g}, {hi:g}] %"))
        parts.append(f"{s}: {other} {'+' if extra and extra >= 0 else ''}{pct(extra)} "
                     f"({base} {sb.fmt()}, {other} {so.fmt()} views; reached "
                     f"{level_text(level)}: {base} {reach[base]}/{sb.n}, "
                     f"{other} {reach[other]}/{so.n})")
        values[s] = {base: sb.to_dict(), other: so.to_dict(), "extra_pct": extra,
                     "extra_pct_ci": None if extra_iv is None else extra_iv.to_dict()}
    return "; ".join(parts), checks, values


def coverage_order(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene, each arm's mean coverage over the views exceeds the next arm's (paired)."""
    checks, parts, values = [], [], {}
    for s in spec.scenes:
        v = {a: d.by_seed(a, s, mean_curve) for a in spec.arms}
        st = {a: stat_of(x) for a, x in v.items()}
        for hi, lo in zip(spec.arms, spec.arms[1:], strict=False):
            checks.append(compare_check(f"{s}: {hi}'s mean coverage over views exceeds {lo}'s",
                                        (hi, v[hi]), (lo, v[lo]), 1, scale=100.0, unit=" %"))
        parts.append(f"{s}: mean coverage over views "
                     + ", ".join(f"{a} {cov(st[a])}" for a in spec.arms))
        values[s] = {a: x.to_dict() for a, x in st.items()}
    return "; ".join(parts), checks, values


def coherence_ceiling(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(best, worst, between)``, scenes ``(first, second)``: ``worst``'s highest final
    coverage on ``first`` stays below ``targets["max"]``, its mean on ``second`` is near
    ``targets["mean"]``; per scene ``best`` exceeds ``worst``, and ``between`` exceeds
    ``worst`` while ``best`` exceeds ``between`` (all paired)."""
    best, worst, mid = spec.arms
    s_max, s_mean = spec.scenes
    top, mean = spec.targets["max"], spec.targets["mean"]
    fin = {(a, s): d.by_seed(a, s, lambda r: r.final_coverage)
           for a in spec.arms for s in spec.scenes}
    st = {k: stat_of(v) for k, v in fin.items()}
    w_max = max(fin[(worst, s_max)].values()) if fin[(worst, s_max)] else None
    w_max_pct = None if w_max is None else 100 * w_max
    checks = [
        Check(f"{s_max}: {worst}'s highest final coverage stays below {top:g} %",
              within(w_max_pct, -math.inf, top + COVERAGE_TOL_PP), pct(w_max_pct),
              f"max over runs <= {top:g} % + {COVERAGE_TOL_PP:g} pp"),
        Check(f"{s_mean}: {worst}'s mean final coverage near {mean:g} %",
              near(st[(worst, s_mean)], mean), cov(st[(worst, s_mean)]),
              f"mean within {COVERAGE_TOL_PP:g} pp"),
    ]
    for s in spec.scenes:
        checks.append(compare_check(f"{s}: {best}'s final coverage exceeds {worst}'s",
                                    (best, fin[(best, s)]), (worst, fin[(worst, s)]), 1,
                                    scale=100.0, unit=" %"))
        up = paired_difference(fin[(mid, s)], fin[(worst, s)])
        down = paired_difference(fin[(best, s)], fin[(mid, s)])
        a, b = excludes_zero(up, 1), excludes_zero(down, 1)
        between = None if a is None or b is None else bool(a and b)
        checks.append(Check(f"{s}: {mid}'s final coverage lies between {worst}'s and {best}'s",
                            between, f"{mid} - {worst} {diff_text(up, 1, 100.0, ' pp')}; "
                            f"{best} - {mid} {diff_text(down, 1, 100.0, ' pp')}",
                            f"paired 95 % CIs of {mid} - {worst} and {best} - {mid} > 0"))
    parts = [f"{s}: highest coverage (mean final) "
             + ", ".join(f"{a} {cov(st[(a, s)])}" for a in spec.arms) for s in spec.scenes]
    parts.append(f"{worst} max on {s_max} {pct(w_max_pct)}")
    values: dict[str, Any] = {f"{a}/{s}": x.to_dict() for (a, s), x in st.items()}
    values[f"{worst}_{s_max}_max"] = w_max
    return "; ".join(parts), checks, values


def convergence(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene, the first arm's normalised final gap and iterations to :data:`GAP_TOL` are
    lower than every other arm's (paired)."""
    first, *others = spec.arms
    checks, parts, values = [], [], {}
    for s in spec.scenes:
        gap = {a: d.by_seed(a, s, RunSeries.mean_final_gap) for a in spec.arms}
        its = {a: d.by_seed(a, s, RunSeries.mean_iters_to_tol) for a in spec.arms}
        sg = {a: stat_of(v) for a, v in gap.items()}
        si = {a: stat_of(v) for a, v in its.items()}
        for other in others:
            checks.append(compare_check(f"{s}: {first}'s normalised final gap is lower than "
                                        f"{other}'s", (first, gap[first]), (other, gap[other]),
                                        -1, digits=3))
            checks.append(compare_check(f"{s}: {first} needs fewer iterations than {other} to "
                                        f"get within {100 * GAP_TOL:g} % of the initial gap",
                                        (first, its[first]), (other, its[other]), -1))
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
    level, lv = t["level"], level_text(t["level"])
    runs = {s: d.runs(arm, s) for s in spec.scenes}
    st = {s: stat(r.views_to_censored(level) for r in runs[s]) for s in spec.scenes}
    reach = {s: "{}/{} reached".format(*reached(runs[s], level)) for s in spec.scenes}
    checks = [Check(f"{s}: {arm} reaches {lv} within {t['views']:g} views",
                    enough_reach(within(mean_of(st[s]), 0, t["views"]), runs[s], level),
                    f"{st[s].fmt()}, {reach[s]}",
                    f"mean <= {t['views']:g}; at least half the runs reach {lv}")
              for s in small]
    need = t["last_views"]
    checks.append(Check(f"{big}: {arm} needs about {need:g} views to {lv}",
                        enough_reach(within(mean_of(st[big]), need * (1 - REL_TOL),
                                            need * (1 + REL_TOL)), runs[big], level),
                        f"{st[big].fmt()}, {reach[big]}",
                        f"mean within {100 * REL_TOL:g} %; at least half the runs reach {lv}"))
    means = [st[s].mean for s in small if st[s].n]
    ratio = (st[big].mean / float(np.mean(means))
             if st[big].n and len(means) == len(small) else None)
    r, tol, span = t["ratio"], t["ratio_tol"], f"{small[0]}-{small[-1]}"
    checks.append(Check(f"{big} needs about {r:g} times the mean views of {span}",
                        within(ratio, r - tol, r + tol),
                        "n/a" if ratio is None else f"{ratio:.2f}x",
                        f"ratio of means in [{r - tol:g}, {r + tol:g}]"))
    ours = "; ".join(f"{s}: {st[s].fmt()} views to {lv} ({reach[s]})" for s in st) + (
        f"; ratio {big}/{span} {ratio:.2f}x" if ratio is not None else "")
    return ours, checks, {s: x.to_dict() for s, x in st.items()} | {"ratio": ratio}
