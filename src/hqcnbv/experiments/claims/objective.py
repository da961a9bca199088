"""Checks of the objective formulation's targets (claims 12-18 on experiment E7, 23-24 on the
held-out scenes): not the paper's claims but the targets set for the ``hqc`` planner's
objective formulation (the paper's eq. 1 as the circuit's cost), each checked per scene,
paired by seed where two arms are compared (:mod:`hqcnbv.experiments.bootstrap`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from hqcnbv.experiments.bootstrap import (
    cluster_paired_difference,
    excludes_zero,
    mean_interval,
    paired_difference,
)
from hqcnbv.experiments.claims.format import compare_check, diff_text, stat_of
from hqcnbv.experiments.claims.rules import Check, ClaimData, ClaimSpec, Finding
from hqcnbv.experiments.metrics import path_to
from hqcnbv.experiments.noise import step_values
from hqcnbv.experiments.results import RunSeries

__all__ = ["argmin_rate", "argmin_rate_beats", "at_least", "pooled_at_least", "never_stalls",
           "within_views_of",
           "step_time", "rates_by_seed"]


def rates_by_seed(d: ClaimData, arm: str, scene: str) -> dict[int, float]:
    """Per seed index, the share of the run's steps whose decision is the argmin of ``J``."""
    steps = step_values(d.results)
    out = {}
    for r in d.runs(arm, scene):
        v = steps.get(r.run_id, {}).get("decision_is_argmin", [])
        if v:
            out[r.seed_index] = float(np.mean(v))
    return out


def argmin_rate(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene: the first arm's mean decision = argmin rate is at least ``rate``.

    Notes
    -----
    The share of a run's planning steps whose decision is the argmin of
    that step's ``J`` (results column ``decision_is_argmin``), averaged over runs, is at least
    ``targets["rate"]``.
    """
    (arm,) = spec.arms[:1]
    target = spec.targets["rate"]
    checks, parts, values = [], [], {}
    for s in spec.scenes:
        st = stat_of(rates_by_seed(d, arm, s))
        ok = None if st.n == 0 else bool(st.mean >= target - 1e-12)
        checks.append(Check(f"{s}: {arm}'s decision = argmin J in at least "
                            f"{100 * target:g} % of steps", ok, st.fmt(1, 100.0, " %"),
                            f"mean over runs >= {100 * target:g} %"))
        parts.append(f"{s} {st.fmt(1, 100.0, ' %')}")
        values[s] = st.to_dict()
    return "decision = argmin J: " + "; ".join(parts), checks, values


def argmin_rate_beats(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene: the first arm's decision = argmin rate exceeds the second arm's (paired).

    Notes
    -----
    The share of decisions equal to the argmin exceeds the ``random-shots`` control's (each
    arm on its own runs, paired by seed; "exceeds" is the paired interval above 0).
    """
    first, second = spec.arms
    checks, parts = [], []
    for s in spec.scenes:
        a, b = rates_by_seed(d, first, s), rates_by_seed(d, second, s)
        checks.append(compare_check(f"{s}: {first}'s decision = argmin rate exceeds "
                                    f"{second}'s", (first, a), (second, b), 1, scale=100.0,
                                    unit=" %"))
        parts.append(f"{s} {diff_text(paired_difference(a, b), 1, 100.0, ' pp')}")
    return f"{first} - {second}: " + "; ".join(parts), checks, {}


def _metric(spec: ClaimSpec, scene: str) -> Callable[[RunSeries], float | None]:
    t = spec.targets
    if t["metric"] == "coverage":
        n = int(t["views"][scene])
        return lambda r: r.coverage_at(n)
    level = float(t["level"])
    return lambda r: path_to(r, level)


def at_least(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene: the first arm's metric is at least (``direction`` 1) or at most (-1) the
    second's, on the mean paired difference (the interval shown).

    Notes
    -----
    A metric of the first arm is at least (``direction=1``: coverage after the
    paper's budgets) or at most (``-1``: path length to 90 % coverage) the second arm's: the
    paired 95 % interval of the difference on the right side of 0 (the interval rule).
    """
    first, second = spec.arms
    t = spec.targets
    direction = int(t["direction"])
    scale, unit, digits = (100.0, " %", 1) if t["metric"] == "coverage" else (1.0, "", 1)
    what = (lambda s: f"coverage after {t['views'][s]} views") if t["metric"] == "coverage" \
        else (lambda s: f"path length to {100 * t['level']:g} % coverage")
    checks, parts, values = [], [], {}
    for s in spec.scenes:
        fn = _metric(spec, s)
        a, b = d.by_seed(first, s, fn), d.by_seed(second, s, fn)
        iv = paired_difference(a, b)
        ok = excludes_zero(iv, direction)
        sa, sb = stat_of(a), stat_of(b)
        dunit = " pp" if unit == " %" else unit
        value = (f"{first} {sa.fmt(digits, scale, unit)}, {second} "
                 f"{sb.fmt(digits, scale, unit)}; {first} - {second} "
                 f"{diff_text(iv, digits, scale, dunit)}")
        rel = ">=" if direction > 0 else "<="
        checks.append(Check(f"{s}: {first}'s {what(s)} {'at least' if direction > 0 else 'at most'}"
                            f" {second}'s", ok, value,
                            f"paired 95 % CI of {first} - {second} {rel[0]} 0 (pairs of seeds "
                            "both have)"))
        parts.append(f"{s} {diff_text(iv, digits, scale, dunit)}")
        values[s] = None if iv is None else iv.to_dict()
    return f"{first} - {second}: " + "; ".join(parts), checks, values


def pooled_at_least(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Over the scenes pooled: the first arm's coverage after ``views`` views exceeds the
    second's (cluster-bootstrap interval of the difference above 0).

    Notes
    -----
    Coverage after ``targets["views"]`` views of the first arm at least
    the second's over all the claim's scenes pooled: the cluster (two-stage) bootstrap interval
    of the difference, scenes resampled and seeds within them, above 0 (the held-out claims).
    """
    first, second = spec.arms[:2]
    n = int(spec.targets["views"])

    def cov(r: RunSeries) -> float:
        return r.coverage_at(n)

    a = {s: d.by_seed(first, s, cov) for s in spec.scenes}
    b = {s: d.by_seed(second, s, cov) for s in spec.scenes}
    iv = cluster_paired_difference(a, b)
    ok = excludes_zero(iv, 1)
    text = diff_text(iv, 1, 100.0, " pp")
    both = sum(1 for s in spec.scenes if set(a[s]) & set(b[s]))
    check = Check(f"pooled over {both} of {len(spec.scenes)} scenes (those both arms ran): "
                  f"{first}'s coverage at {n} views "
                  f"above {second}'s", ok, f"{first} - {second} {text}",
                  "cluster-bootstrap 95 % CI (scenes resampled, seeds within them) > 0")
    return (f"{first} - {second} at {n} views, pooled: {text}", [check],
            {"pooled": None if iv is None else iv.to_dict()})


def _left_early(r: RunSeries) -> bool:
    """The run ended before its budget and target with reachable frontiers (or no count)."""
    if r.terminated_by in ("coverage", "max_views"):
        return False
    return r.frontiers_left is None or r.frontiers_left > 0


def never_stalls(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene: no run of the arms ends early with a reachable frontier left.

    Notes
    -----
    No run of the arms ends before its view budget and the coverage
    target with a reachable frontier left (the episode's ``frontiers_left``: a stall, or a
    planner that gave up, counts whatever its label; a run without the count fails).
    """
    checks, parts = [], []
    for s in spec.scenes:
        for arm in spec.arms:
            runs = d.runs(arm, s)
            early = [r for r in runs if _left_early(r)]
            ends = sorted({r.terminated_by for r in runs})
            left = ", ".join(f"{r.terminated_by}:{r.frontiers_left}" for r in early)
            checks.append(Check(f"{s}: no run of {arm} stops with a reachable frontier left",
                                None if not runs else not early,
                                f"{len(early)}/{len(runs)} stopped early with frontiers left"
                                f"{' (' + left + ')' if left else ''} (ends: "
                                f"{', '.join(ends) or 'none'})",
                                "every run that ends before its budget and target has 0 "
                                "reachable frontiers (frontiers_left)"))
            parts.append(f"{s} {arm} {len(early)}/{len(runs)}")
    return "runs stopped with reachable frontiers left: " + "; ".join(parts), checks, {}


def within_views_of(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene: the first arm reaches ``share`` of the second arm's final coverage within
    ``factor`` times its views (paired by seed, on the mean margin).

    Notes
    -----
    On a real map, the first arm's coverage after ``ceil(1.2 V)``
    views (``V``: the second arm's number of views in the same seed's run) is at least
    ``0.95 C`` (``C``: the second arm's final coverage): the 95 % interval of the mean over
    seeds of ``coverage - 0.95 C`` at or above 0 (a margin of 0 meets the target).
    """
    first, second = spec.arms
    share, factor = float(spec.targets["share"]), float(spec.targets["factor"])
    checks, parts = [], []
    for s in spec.scenes:
        ref = {r.seed_index: r for r in d.runs(second, s)}
        margins, met = [], 0
        for r in d.runs(first, s):
            g = ref.get(r.seed_index)
            if g is None:
                continue
            n = math.ceil(factor * g.n_views - 1e-9)
            m = r.coverage_at(n) - share * g.final_coverage
            margins.append(m)
            met += m >= -1e-12
        iv = mean_interval(margins)
        ok = None if iv is None else bool(iv.low >= -1e-12)
        value = ("no pairs" if not margins else
                 f"mean margin {100 * float(np.mean(margins)):+.1f} pp; {met}/{len(margins)} "
                 "seeds meet it")
        checks.append(Check(f"{s}: {first} reaches {100 * share:g} % of {second}'s coverage "
                            f"within {second}'s views x {factor:g}", ok, value,
                            f"95 % CI of the mean over seeds of coverage({first}, "
                            f"ceil({factor:g} V)) - {share:g} C({second}) at or above 0"))
        parts.append(f"{s} {value}")
    return "; ".join(parts), checks, {}


def step_time(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per scene: the first arm's median planning time per step is at most ``ms``.

    Notes
    -----
    The median planning time per step of the first arm is at most
    ``targets["ms"]`` (a wall-clock figure of the machine the suite ran on).
    """
    (arm,) = spec.arms[:1]
    ms = float(spec.targets["ms"])
    checks, parts = [], []
    for s in spec.scenes:
        times = [1e3 * float(t) for r in d.runs(arm, s) for t in r.plan_time_s[1:]
                 if math.isfinite(float(t))]
        med = float(np.median(times)) if times else None
        checks.append(Check(f"{s}: {arm}'s median planning step at most {ms:g} ms",
                            None if med is None else bool(med <= ms),
                            "no steps" if med is None else f"{med:.1f} ms over {len(times)} "
                            "steps", f"median <= {ms:g} ms (wall clock of the suite's machine)"))
        parts.append(f"{s} " + ("n/a" if med is None else f"{med:.1f} ms"))
    return "median step: " + "; ".join(parts), checks, {}
