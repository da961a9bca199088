"""The sharper verdicts: paired bootstrap intervals, one row per check, context rows, the
common coverage level and the area under coverage against path."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hqcnbv.experiments import Results, RunSeries, evaluate_claims
from hqcnbv.experiments import bootstrap as bs
from hqcnbv.experiments.claims import Check, ClaimResult, exceeds, failed_checks, verdict
from hqcnbv.experiments.compare import POOLED, compare, judge
from hqcnbv.experiments.experiment_table import Arm, Experiment
from hqcnbv.experiments.metrics import (
    common_level,
    common_path,
    coverage_auc,
    efficiency_at,
    path_to,
)


def _run(rid: str, scene: str, members: list[tuple[str, str]], coverage: list[float],
         path: list[float] | None = None, *, seed: int = 0, max_views: int = 40) -> RunSeries:
    n = len(coverage)
    path = path if path is not None else [float(i) for i in range(n)]
    return RunSeries(rid, scene, "x", "", "{}", seed, max_views, "max_views", tuple(members),
                     np.asarray(coverage, float), np.asarray(path, float), np.zeros(n),
                     np.full(n, math.nan), np.full(n, math.nan), np.full(n, 150.0))


# ---------------------------------------------------------------- the bootstrap

def test_interval_is_the_percentile_bootstrap_of_the_paired_mean_difference() -> None:
    a = {0: 3.0, 1: 5.0, 2: 4.0, 3: 9.0, 4: 1.0}
    b = {4: 0.5, 3: 6.0, 2: 4.5, 1: 2.0, 0: 1.0}  # order of the mapping does not matter
    iv = bs.paired_difference(a, b)
    d = np.asarray([a[k] - b[k] for k in range(5)])
    # brute force: the same generator, the same draws, numpy's quantiles
    idx = np.random.default_rng(bs.SEED).integers(0, 5, size=(bs.RESAMPLES, 5))
    lo, hi = np.quantile(d[idx].mean(axis=1), [0.025, 0.975])
    assert iv is not None and iv.n == 5
    assert iv.estimate == pytest.approx(d.mean())
    assert (iv.low, iv.high) == (pytest.approx(lo), pytest.approx(hi))
    # deterministic, and independent of what was computed before
    bs.mean_interval([1.0, 2.0, 7.0])
    assert bs.paired_difference(a, b) == iv


def test_pairs_are_matched_by_seed_and_need_two() -> None:
    assert bs.paired_difference({0: 1.0, 5: 2.0}, {5: 1.0, 7: 0.0}) is None  # one common seed
    iv = bs.paired_difference({0: 2.0, 5: 4.0, 9: 1.0}, {5: 1.0, 0: 1.0, 3: 8.0})
    assert iv is not None and iv.n == 2 and iv.estimate == pytest.approx(2.0)
    assert bs.paired_difference([1.0, math.nan, 3.0], [0.0, 0.0, 0.0]).n == 2  # NaN dropped
    assert bs.mean_interval([]) is None
    one = bs.mean_interval([4.0])
    assert one is not None and one.estimate == 4.0 and math.isnan(one.low)
    assert one.fmt() == "4.0 (n=1)"


def test_a_constant_difference_has_a_point_interval() -> None:
    iv = bs.paired_difference([5, 9, 2], [4, 8, 1])
    assert iv is not None and (iv.low, iv.estimate, iv.high) == (1.0, 1.0, 1.0)
    assert bs.excludes_zero(iv, 1) and not bs.excludes_zero(iv, -1)
    zero = bs.paired_difference([1, 2, 3], [1, 2, 3])
    assert zero is not None and not bs.excludes_zero(zero, 1) and not bs.excludes_zero(zero, -1)
    assert bs.excludes_zero(None) is None


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=2, max_size=12))
def test_interval_properties(pairs: list[tuple[float, float]]) -> None:
    a = [p[0] for p in pairs]
    b = [p[1] for p in pairs]
    iv = bs.paired_difference(a, b)
    rev = bs.paired_difference(b, a)
    assert iv is not None and rev is not None
    d = np.subtract(a, b)
    assert d.min() - 1e-9 <= iv.low <= iv.high <= d.max() + 1e-9
    # swapping the arms mirrors the interval, so "A exceeds B" and "B is lower" agree
    assert rev.low == pytest.approx(-iv.high) and rev.high == pytest.approx(-iv.low)
    assert exceeds(a, b) == bs.excludes_zero(rev, -1)


# ---------------------------------------------------------------- verdicts and check rows

def test_holds_only_when_every_check_passes_and_context_is_left_out() -> None:
    p, f, n = Check("p", True), Check("f", False), Check("n", None)
    ctx_fail = Check("greedy", False, context=True)
    assert verdict([p, p, ctx_fail]) == "holds"
    assert verdict([p, f, ctx_fail]) == "partly"
    assert verdict([f, Check("g", True, context=True)]) == "does not hold"
    assert verdict([n, ctx_fail]) == "no data"
    assert verdict([p, n]) == "partly"
    c = ClaimResult(9, "Fig. 7", "paper", "ours", (p, f, ctx_fail, n))
    assert [ch.id for ch in c.checks] == ["9.1", "9.2", "9.3", "9.4"]
    assert [ch.id for ch in c.failed] == ["9.2", "9.4"]  # context rows never name a failure
    assert failed_checks(c.checks) == c.failed
    d = c.to_dict()
    assert d["verdict"] == "partly" and d["failed"] == ["9.2", "9.4"]
    assert d["checks"][2]["context"] is True and "rule" in d["checks"][0]


def _e5(h_paths: list[float], r_paths: list[float], g_paths: list[float],
        r_final: float = 0.8) -> Results:
    """E5 on S1-S3: HQC and greedy reach 0.96, RH-NBV stops at ``r_final``."""
    runs = []
    for s in ("S1", "S2", "S3"):
        for i, (h, r, g) in enumerate(zip(h_paths, r_paths, g_paths, strict=True)):
            runs.append(_run(f"h{s}{i}", s, [("E5", "HQC-NBV")], [0.5, 0.8, 0.96],
                             [0.0, h, 2 * h], seed=i))
            runs.append(_run(f"r{s}{i}", s, [("E5", "RH-NBV")], [0.5, r_final, r_final],
                             [0.0, r, 2 * r], seed=i))
            runs.append(_run(f"g{s}{i}", s, [("E5", "Greedy")], [0.5, 0.8, 0.96],
                             [0.0, g, 2 * g], seed=i))
    return Results(runs, [], [])


def test_paths_are_compared_at_the_common_coverage_level() -> None:
    # HQC needs 2h to 96 %, RH-NBV never passes 80 %: at the common level (80 %) HQC's path is
    # h, RH-NBV's r; read "at 95 % or the end", HQC (2h = 20) would look longer than RH (12)
    c9 = evaluate_claims(_e5([10, 10.5, 11], [12, 12.5, 13], [30, 31, 32]))[8]
    assert c9.values["S1"]["level"] == pytest.approx(0.8)
    assert c9.values["S1"]["HQC-NBV"]["mean"] == pytest.approx(10.5)
    first = c9.checks[0]
    assert first.description.startswith("S1: HQC-NBV's path to 80 %") and first.passed is True
    assert first.rule == "paired 95 % CI of HQC-NBV - RH-NBV < 0"
    # the rows of our planners (greedy, tour) are context: longer paths there never change
    # the verdict
    ctx = [ch for ch in c9.checks if ch.context]
    assert ctx and all("Greedy" in ch.description or "Tour" in ch.description
                       or "coverage over" in ch.description for ch in ctx)
    again = evaluate_claims(_e5([10, 10.5, 11], [12, 12.5, 13], [1, 1, 1]))[8]
    assert again.verdict == c9.verdict
    assert [ch.passed for ch in again.checks if not ch.context] == \
        [ch.passed for ch in c9.checks if not ch.context]


def test_a_partly_verdict_names_the_failed_checks() -> None:
    # HQC's paths are longer everywhere, RH-NBV's S2 path matches the paper's 56 units
    res = _e5([56.0, 56.5, 57.0], [56.0, 56.2, 56.4], [60, 60, 60], r_final=0.96)
    c9 = evaluate_claims(res)[8]
    assert c9.verdict == "partly"
    passed = [ch for ch in c9.checks if not ch.context and ch.passed]
    assert [ch.description for ch in passed] == ["S2: RH-NBV's path to 95 % near 56 units"]
    assert {ch.id for ch in c9.failed} == {ch.id for ch in c9.checks
                                          if not ch.context and not ch.passed}
    assert len(c9.failed) == 7


# ---------------------------------------------------------------- common level and area

def test_common_level_path_and_area_reference_values() -> None:
    a = _run("a", "S", [], [0.2, 0.5, 0.9], [0.0, 4.0, 10.0])
    b = _run("b", "S", [], [0.3, 0.6, 0.8123], [0.0, 2.0, 6.0])
    assert common_level([a, b]) == pytest.approx(0.812)  # floored to 0.1 pp
    assert common_level([a, b], cap=0.7) == pytest.approx(0.7)
    assert common_level([]) is None and common_path([]) is None
    assert common_path([a, b]) == 6.0
    assert path_to(a, 0.5) == 4.0 and path_to(a, 0.95) is None
    assert efficiency_at(a, 0.5) == pytest.approx(100 * 0.5 / 4.0)
    assert efficiency_at(a, 0.2) is None  # not moved yet
    # a: 0.2 over [0, 4), 0.5 over [4, 6) -> (0.8 + 1.0) / 6
    assert coverage_auc(a, 6.0) == pytest.approx((0.2 * 4 + 0.5 * 2) / 6)
    # b: 0.3 over [0, 2), 0.6 over [2, 6) -> (0.6 + 2.4) / 6
    assert coverage_auc(b, 6.0) == pytest.approx((0.3 * 2 + 0.6 * 4) / 6)
    assert coverage_auc(b, 7.0) is None and coverage_auc(b, 0.0) is None


def test_coverage_area_over_the_view_budget_holds_the_final_coverage() -> None:
    # 0.2, 0.5, then 0.5 held for views 3 and 4 of a budget of 4
    assert _run("a", "S", [], [0.2, 0.5], max_views=4).coverage_area() == pytest.approx(
        (0.2 + 0.5 + 0.5 + 0.5) / 4)
    # a run that reaches the level late scores lower than one that reaches it early, where
    # views to a censored level would tie them at the budget
    late = _run("l", "S", [], [0.1, 0.1, 0.1, 0.8], max_views=4)
    early = _run("e", "S", [], [0.7, 0.8, 0.8, 0.8], max_views=4)
    assert late.views_to_censored(0.9) == early.views_to_censored(0.9) == 4
    assert early.coverage_area() > late.coverage_area()
    assert _run("f", "S", [], [0.3, 0.4, 0.6], max_views=3).coverage_area() == pytest.approx(
        (0.3 + 0.4 + 0.6) / 3)


def test_comparison_rows_are_per_scene_and_pooled_with_pairwise_levels() -> None:
    exp = Experiment("X", "t", "", ("A", "B"), (Arm("ref", "x"), Arm("other", "x"),
                                                Arm("staller", "x")))
    runs = []
    for s in ("A", "B"):
        for i in range(4):
            runs.append(_run(f"r{s}{i}", s, [("X", "ref")], [0.5, 0.9, 0.95],
                             [0, 5 + i, 10 + i], seed=i))
            runs.append(_run(f"o{s}{i}", s, [("X", "other")], [0.5, 0.9, 0.95],
                             [0, 3 + i, 6 + i], seed=i))
            runs.append(_run(f"s{s}{i}", s, [("X", "staller")], [0.5, 0.55, 0.55],
                             [0, 1, 1], seed=i))
    comp = compare(Results(runs, [], []), exp)
    assert comp.reference == "ref" and comp.levels["A"].level == pytest.approx(0.55)
    assert {(r.arm, r.scene) for r in comp.rows} == {
        (a, s) for a in ("ref", "other", "staller") for s in ("A", "B", POOLED)}
    pooled = comp.row("other", POOLED)
    assert pooled is not None and pooled.runs == 8
    # the means are read at the level of all arms (55 %: the first step of ref and other)
    assert pooled.means["path"].estimate == pytest.approx(np.mean([3, 4, 5, 6]))
    # the pair (other, ref) is read at the level both reached: 95 %
    assert pooled.diffs["path"].estimate == pytest.approx(-4.0)
    from hqcnbv.experiments.compare import METRICS

    path = next(m for m in METRICS if m.key == "path")
    assert judge(pooled.diffs["path"], path) == "better"
    assert comp.row("ref", POOLED).diffs == {}
