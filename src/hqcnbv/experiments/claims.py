"""The paper's eleven quantitative claims, checked against our results.

Every claim is broken into *checks* (one comparison each, written out in the report), and the
verdict follows one rule for all claims (:func:`verdict`): **holds** if every check passes,
**does not hold** if none passes, **partly** otherwise (including when some checks lack data);
**no data** if no check could be evaluated (e.g. a planner is missing).

Comparisons:

- "A exceeds B" (:func:`exceeds`): ``mean(A) - mean(B) > SE_FACTOR * SE`` with
  ``SE = sqrt(s_A^2/n_A + s_B^2/n_B)`` (sample standard deviations over seeds), i.e. the
  difference must be larger than its standard error, not just positive.
- A coverage the paper states is matched within :data:`COVERAGE_TOL_PP` percentage points, a
  view count or a path length within :data:`REL_TOL` relative, a percentage difference
  within :data:`PERCENT_TOL_PP` percentage points, a range of percentages widened by
  :data:`RANGE_TOL_PP` on both ends.
- Views to a coverage level: a run that never reaches it counts at its view budget.
- Path length and efficiency are measured at the first view reaching the suite's
  ``stop_level`` (0.95), or the run's last view.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hqcnbv.experiments.results import GAP_TOL, SMOOTH_WINDOW, Results, RunSeries, Stat, stat

__all__ = [
    "COVERAGE_TOL_PP",
    "REL_TOL",
    "PERCENT_TOL_PP",
    "RANGE_TOL_PP",
    "SE_FACTOR",
    "VERDICTS",
    "Check",
    "ClaimResult",
    "verdict",
    "exceeds",
    "within",
    "evaluate_claims",
    "RULES",
]

COVERAGE_TOL_PP = 3.0
REL_TOL = 0.20
PERCENT_TOL_PP = 15.0
RANGE_TOL_PP = 5.0
SE_FACTOR = 1.0
VERDICTS = ("holds", "partly", "does not hold", "no data")

CLASSICAL = ("RH-NBV", "Frontier")
HQC = "HQC-NBV"


@dataclass(frozen=True)
class Check:
    """One comparison of a claim.

    Attributes
    ----------
    description : str
        What is compared, with the tolerance.
    passed : bool or None
        The outcome; ``None`` when there is no data.
    value : str
        Our number(s) behind the outcome, formatted.
    """

    description: str
    passed: bool | None
    value: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"description": self.description, "passed": self.passed, "value": self.value}


@dataclass(frozen=True)
class ClaimResult:
    """A claim, our numbers and the verdict."""

    number: int
    figure: str
    paper: str
    ours: str
    checks: tuple[Check, ...]
    values: Mapping[str, Any] = field(default_factory=dict)

    @property
    def verdict(self) -> str:
        return verdict(self.checks)

    def to_dict(self) -> dict[str, Any]:
        return {"number": self.number, "figure": self.figure, "paper": self.paper,
                "ours": self.ours, "verdict": self.verdict,
                "checks": [c.to_dict() for c in self.checks], "values": dict(self.values)}


def verdict(checks: Sequence[Check]) -> str:
    """The rule: all pass -> holds; none passes -> does not hold; else partly; no data."""
    evaluated = [c for c in checks if c.passed is not None]
    if not evaluated:
        return "no data"
    n_pass = sum(1 for c in evaluated if c.passed)
    if n_pass == len(checks):
        return "holds"
    if n_pass == 0:
        return "does not hold"
    return "partly"


def exceeds(a: Iterable[float], b: Iterable[float], *, k: float = SE_FACTOR) -> bool | None:
    """Whether ``mean(a)`` exceeds ``mean(b)`` by more than ``k`` standard errors."""
    sa, sb = stat(a), stat(b)
    if sa.n == 0 or sb.n == 0:
        return None
    se = math.sqrt(sa.std ** 2 / sa.n + sb.std ** 2 / sb.n)
    return bool(sa.mean - sb.mean > k * se)


def within(value: float | None, lo: float, hi: float) -> bool | None:
    """``lo <= value <= hi``; ``None`` without a value."""
    if value is None or not math.isfinite(value):
        return None
    return bool(lo - 1e-12 <= value <= hi + 1e-12)


def _m(s: Stat) -> float | None:
    return s.mean if s.n else None


def _pct(x: float | None, digits: int = 1) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}f} %"


def _cov(s: Stat) -> str:
    return s.fmt(1, 100.0, " %")


def _per(runs: Sequence[RunSeries], fn: Callable[[RunSeries], float | None]) -> list[float]:
    out = []
    for r in runs:
        v = fn(r)
        if v is not None and math.isfinite(v):
            out.append(float(v))
    return out


class _Ctx:
    def __init__(self, results: Results, stop_level: float):
        self.r = results
        self.stop = stop_level

    def runs(self, exp: str, arm: str, scene: str) -> list[RunSeries]:
        return self.r.select(exp, arm, scene)

    def vals(self, exp: str, arm: str, scene: str, fn: Callable[[RunSeries], float | None]
             ) -> list[float]:
        return _per(self.runs(exp, arm, scene), fn)


def _c1(c: _Ctx) -> ClaimResult:
    paper = {"S1": 31.58, "S2": 52.63}
    checks, parts, values = [], [], {}
    for s, target in paper.items():
        fa = c.vals("E1", "FA", s, lambda r: r.views_to_censored(0.9))
        ne = c.vals("E1", "NE", s, lambda r: r.views_to_censored(0.9))
        sfa, sne = stat(fa), stat(ne)
        extra = 100.0 * (sne.mean / sfa.mean - 1.0) if sfa.n and sne.n and sfa.mean > 0 else None
        reach = {a: sum(1 for r in c.runs("E1", a, s) if r.views_to(0.9) is not None)
                 for a in ("FA", "NE")}
        checks.append(Check(f"{s}: NE needs more views to 90 % than FA", exceeds(ne, fa),
                            f"NE {sne.fmt()}, FA {sfa.fmt()}"))
        checks.append(Check(f"{s}: NE's extra views within {PERCENT_TOL_PP:g} pp of "
                            f"+{target} %", within(extra, target - PERCENT_TOL_PP,
                                                   target + PERCENT_TOL_PP), _pct(extra)))
        parts.append(f"{s}: NE {'+' if extra and extra >= 0 else ''}{_pct(extra)} "
                     f"(FA {sfa.fmt()}, NE {sne.fmt()} views; reached 90 %: "
                     f"FA {reach['FA']}/{sfa.n}, NE {reach['NE']}/{sne.n})")
        values[s] = {"FA": sfa.to_dict(), "NE": sne.to_dict(), "extra_pct": extra}
    return ClaimResult(1, "Fig. 2", "NE needs 31.58 % (S1) and 52.63 % (S2) more views than "
                       "FA to reach 90 %", "; ".join(parts), tuple(checks), values)


def _mean_curve(r: RunSeries) -> float:
    return float(np.mean(r.curve(r.max_views)))


def _c2(c: _Ctx) -> ClaimResult:
    checks, parts, values = [], [], {}
    for s in ("S1", "S2"):
        v = {a: c.vals("E1", a, s, _mean_curve) for a in ("IG", "EG", "NE")}
        st = {a: stat(x) for a, x in v.items()}
        checks.append(Check(f"{s}: IG's mean coverage over views exceeds EG's",
                            exceeds(v["IG"], v["EG"]), f"IG {_cov(st['IG'])}, EG {_cov(st['EG'])}"))
        checks.append(Check(f"{s}: EG's mean coverage over views exceeds NE's",
                            exceeds(v["EG"], v["NE"]), f"EG {_cov(st['EG'])}, NE {_cov(st['NE'])}"))
        parts.append(f"{s}: mean coverage over views IG {_cov(st['IG'])}, EG {_cov(st['EG'])}, "
                     f"NE {_cov(st['NE'])}")
        values[s] = {a: x.to_dict() for a, x in st.items()}
    return ClaimResult(2, "Fig. 2", "IG beats EG, and EG beats NE, on S1 and S2",
                       "; ".join(parts), tuple(checks), values)


def _c3(c: _Ctx) -> ClaimResult:
    fin = {(a, s): c.vals("E2", a, s, lambda r: r.final_coverage)
           for a in ("CH", "NC", "SQX") for s in ("S1", "S2")}
    st = {k: stat(v) for k, v in fin.items()}
    nc_s1_max = max(fin[("NC", "S1")]) if fin[("NC", "S1")] else None
    nc_s2 = _m(st[("NC", "S2")])
    checks = [
        Check(f"S1: NC's highest coverage (max over runs) <= 86 % + {COVERAGE_TOL_PP:g} pp",
              within(None if nc_s1_max is None else 100 * nc_s1_max, -math.inf,
                     86 + COVERAGE_TOL_PP), _pct(None if nc_s1_max is None else 100 * nc_s1_max)),
        Check(f"S2: NC's mean final coverage within {COVERAGE_TOL_PP:g} pp of 75 %",
              within(None if nc_s2 is None else 100 * nc_s2, 75 - COVERAGE_TOL_PP,
                     75 + COVERAGE_TOL_PP), _cov(st[("NC", "S2")])),
    ]
    for s in ("S1", "S2"):
        checks.append(Check(f"{s}: CH's final coverage exceeds NC's",
                            exceeds(fin[("CH", s)], fin[("NC", s)]),
                            f"CH {_cov(st[('CH', s)])}, NC {_cov(st[('NC', s)])}"))
        m = [_m(st[(a, s)]) for a in ("NC", "SQX", "CH")]
        between = None if any(x is None for x in m) else bool(m[0] < m[1] < m[2])  # type: ignore[operator]
        checks.append(Check(f"{s}: SQX's mean final coverage lies between NC's and CH's",
                            between, f"SQX {_cov(st[('SQX', s)])}"))
    parts = [f"{s}: highest coverage (mean final) CH {_cov(st[('CH', s)])}, "
             f"NC {_cov(st[('NC', s)])}, SQX {_cov(st[('SQX', s)])}" for s in ("S1", "S2")]
    parts.append(f"NC max on S1 {_pct(None if nc_s1_max is None else 100 * nc_s1_max)}")
    values: dict[str, Any] = {f"{a}/{s}": x.to_dict() for (a, s), x in st.items()}
    values["NC_S1_max"] = nc_s1_max
    return ClaimResult(3, "Fig. 3", "NC never exceeds 86 % on S1 and averages 75 % on S2; "
                       "SQX is in between", "; ".join(parts), tuple(checks), values)


def _c4(c: _Ctx) -> ClaimResult:
    checks, parts, values = [], [], {}
    for s in ("S1", "S2"):
        gap = {a: c.vals("E3", a, s, RunSeries.mean_final_gap) for a in ("CH", "NC", "SQX")}
        its = {a: c.vals("E3", a, s, RunSeries.mean_iters_to_tol) for a in ("CH", "NC", "SQX")}
        sg = {a: stat(v) for a, v in gap.items()}
        si = {a: stat(v) for a, v in its.items()}
        for other in ("NC", "SQX"):
            checks.append(Check(f"{s}: CH's normalised final gap is lower than {other}'s",
                                exceeds(gap[other], gap["CH"]),
                                f"CH {sg['CH'].fmt(3)}, {other} {sg[other].fmt(3)}"))
            checks.append(Check(f"{s}: CH needs fewer iterations than {other} to get within "
                                f"{100 * GAP_TOL:g} % of the initial gap",
                                exceeds(its[other], its["CH"]),
                                f"CH {si['CH'].fmt()}, {other} {si[other].fmt()}"))
        parts.append(f"{s}: final gap CH {sg['CH'].fmt(3)}, NC {sg['NC'].fmt(3)}, "
                     f"SQX {sg['SQX'].fmt(3)}; iterations to {100 * GAP_TOL:g} % CH "
                     f"{si['CH'].fmt()}, NC {si['NC'].fmt()}, SQX {si['SQX'].fmt()}")
        values[s] = {"final_gap": {a: x.to_dict() for a, x in sg.items()},
                     "iters_to_tol": {a: x.to_dict() for a, x in si.items()}}
    return ClaimResult(4, "Fig. 4 (left)", "CH reaches a lower final cost in fewer iterations "
                       f"than NC and SQX (ours: gap to each Hamiltonian's exact ground energy "
                       f"normalised by the initial gap, per-run mean over all planning steps; "
                       f"smoothing window {SMOOTH_WINDOW})", "; ".join(parts), tuple(checks),
                       values)


def _reached(runs: Sequence[RunSeries], level: float) -> tuple[int, int]:
    return sum(1 for r in runs if r.views_to(level) is not None), len(runs)


def _views_check(ok: bool | None, runs: Sequence[RunSeries], level: float) -> bool | None:
    """A views-to-level check also needs at least half the runs to reach the level."""
    k, n = _reached(runs, level)
    return None if ok is None else bool(ok and 2 * k >= n)


def _c5(c: _Ctx) -> ClaimResult:
    scenes = ("S1", "S2", "S3", "S4")
    runs = {s: c.runs("E4", HQC, s) for s in scenes}
    st = {s: stat(r.views_to_censored(0.9) for r in runs[s]) for s in scenes}
    reach = {s: "{}/{} reached".format(*_reached(runs[s], 0.9)) for s in scenes}
    checks = [Check(f"{s}: HQC-NBV reaches 90 % within 15 views (mean; at least half the runs "
                    "reach 90 %)", _views_check(within(_m(st[s]), 0, 15), runs[s], 0.9),
                    f"{st[s].fmt()}, {reach[s]}") for s in ("S1", "S2", "S3")]
    checks.append(Check(f"S4: views to 90 % within {100 * REL_TOL:g} % of 56 (at least half the "
                        "runs reach 90 %)",
                        _views_check(within(_m(st["S4"]), 56 * (1 - REL_TOL),
                                            56 * (1 + REL_TOL)), runs["S4"], 0.9),
                        f"{st['S4'].fmt()}, {reach['S4']}"))
    small = [st[s].mean for s in ("S1", "S2", "S3") if st[s].n]
    ratio = (st["S4"].mean / float(np.mean(small))
             if st["S4"].n and len(small) == 3 else None)
    checks.append(Check("S4 needs 4 +/- 1 times the mean views of S1-S3", within(ratio, 3, 5),
                        "n/a" if ratio is None else f"{ratio:.2f}x"))
    ours = "; ".join(f"{s}: {st[s].fmt()} views to 90 % ({reach[s]})" for s in st) + (
        f"; ratio S4/S1-S3 {ratio:.2f}x" if ratio is not None else "")
    return ClaimResult(5, "Fig. 4 (right)", "S1-S3 are explored within 15 views; S4 needs 56 "
                       "views, about 4x (ours: 'explored' = 90 % coverage)", ours, tuple(checks),
                       {s: x.to_dict() for s, x in st.items()} | {"ratio": ratio})


def _c6(c: _Ctx) -> ClaimResult:
    s, n = "S1", 16
    h = c.vals("E5", HQC, s, lambda r: r.coverage_at(n))
    cl = {a: c.vals("E5", a, s, lambda r: r.coverage_at(n)) for a in CLASSICAL}
    sh, sc = stat(h), {a: stat(x) for a, x in cl.items()}
    best = max((x.mean for x in sc.values() if x.n), default=None)
    checks = [
        Check(f"S1: HQC-NBV's coverage after 16 views within {COVERAGE_TOL_PP:g} pp of 95.8 %",
              within(None if sh.n == 0 else 100 * sh.mean, 95.8 - COVERAGE_TOL_PP,
                     95.8 + COVERAGE_TOL_PP), _cov(sh)),
        Check(f"S1: the best classical mean after 16 views within {COVERAGE_TOL_PP:g} pp of "
              "80.6 %", within(None if best is None else 100 * best, 80.6 - COVERAGE_TOL_PP,
                               80.6 + COVERAGE_TOL_PP), _pct(None if best is None else 100 * best)),
    ]
    checks += [Check(f"S1: HQC-NBV's coverage after 16 views exceeds {a}'s", exceeds(h, cl[a]),
                     f"{a} {_cov(sc[a])}") for a in CLASSICAL]
    ours = f"after 16 views: HQC-NBV {_cov(sh)}; " + ", ".join(
        f"{a} {_cov(sc[a])}" for a in CLASSICAL)
    return ClaimResult(6, "Fig. 6 (a)", "S1: 95.8 % within 16 views, where the classical "
                       "methods reach at most 80.6 % with 16", ours, tuple(checks),
                       {"HQC-NBV": sh.to_dict(), **{a: x.to_dict() for a, x in sc.items()}})


def _c7(c: _Ctx) -> ClaimResult:
    s = "S2"
    h11 = c.vals("E5", HQC, s, lambda r: r.coverage_at(11))
    r11 = c.vals("E5", "RH-NBV", s, lambda r: r.coverage_at(11))
    rruns = c.runs("E5", "RH-NBV", s)
    rv = _per(rruns, lambda r: r.views_to_censored(0.824))
    sh, sr, srv = stat(h11), stat(r11), stat(rv)
    lo, hi = 22 * (1 - REL_TOL), 22 * (1 + REL_TOL)
    checks = [
        Check(f"S2: HQC-NBV's coverage after 11 views within {COVERAGE_TOL_PP:g} pp of 95.5 %",
              within(None if sh.n == 0 else 100 * sh.mean, 95.5 - COVERAGE_TOL_PP,
                     95.5 + COVERAGE_TOL_PP), _cov(sh)),
        Check(f"S2: RH-NBV's views to 82.4 % within {100 * REL_TOL:g} % of 22 (twice 11; at "
              "least half the runs reach 82.4 %)",
              _views_check(within(_m(srv), lo, hi), rruns, 0.824),
              "{} ({}/{} reached)".format(srv.fmt(), *_reached(rruns, 0.824))),
        Check("S2: HQC-NBV's coverage after 11 views exceeds RH-NBV's", exceeds(h11, r11),
              f"HQC-NBV {_cov(sh)}, RH-NBV {_cov(sr)}"),
    ]
    ours = (f"after 11 views: HQC-NBV {_cov(sh)}, RH-NBV {_cov(sr)}; RH-NBV views to 82.4 %: "
            f"{srv.fmt()}")
    return ClaimResult(7, "Fig. 6 (b)", "S2: 95.5 % in 11 views, where RH-NBV needs almost "
                       "twice the views for 82.4 %", ours, tuple(checks),
                       {"HQC-NBV@11": sh.to_dict(), "RH-NBV@11": sr.to_dict(),
                        "RH-NBV_views_to_82.4": srv.to_dict()})


def _c8(c: _Ctx) -> ClaimResult:
    s = "S3"
    fr = c.runs("E5", "Frontier", s)
    ffin = _per(fr, lambda r: r.final_coverage)
    hfin = c.vals("E5", HQC, s, lambda r: r.final_coverage)
    h13 = c.vals("E5", HQC, s, lambda r: r.coverage_at(13))
    sf, sh, sh13 = stat(ffin), stat(hfin), stat(h13)
    early = [r.terminated_by in ("planner_done", "stalled") and r.n_views < r.max_views
             for r in fr]
    frac = sum(early) / len(early) if early else None
    checks = [
        Check(f"S3: Frontier's mean final coverage within {COVERAGE_TOL_PP:g} pp of 83.6 %",
              within(None if sf.n == 0 else 100 * sf.mean, 83.6 - COVERAGE_TOL_PP,
                     83.6 + COVERAGE_TOL_PP), _cov(sf)),
        Check("S3: Frontier stops early (most runs end before the view budget, by the planner "
              "or stalling)", None if frac is None else frac > 0.5,
              "n/a" if frac is None else f"{sum(early)}/{len(early)} runs"),
        Check(f"S3: HQC-NBV's coverage after 13 views within {COVERAGE_TOL_PP:g} pp of 92.2 %",
              within(None if sh13.n == 0 else 100 * sh13.mean, 92.2 - COVERAGE_TOL_PP,
                     92.2 + COVERAGE_TOL_PP), _cov(sh13)),
        Check("S3: HQC-NBV's final coverage exceeds Frontier's", exceeds(hfin, ffin),
              f"HQC-NBV {_cov(sh)}, Frontier {_cov(sf)}"),
    ]
    ours = (f"Frontier final {_cov(sf)} (stopped early: "
            f"{'n/a' if frac is None else f'{sum(early)}/{len(early)}'}); HQC-NBV after 13 "
            f"views {_cov(sh13)}, final {_cov(sh)}")
    return ClaimResult(8, "Fig. 6 (c)", "S3: frontier stops early, near 83.6 %; HQC reaches "
                       "92.2 % within 13 views", ours, tuple(checks),
                       {"Frontier_final": sf.to_dict(), "HQC-NBV@13": sh13.to_dict(),
                        "HQC-NBV_final": sh.to_dict(), "frontier_early_fraction": frac})


def _c9(c: _Ctx) -> ClaimResult:
    lo, hi = 20.2 - RANGE_TOL_PP, 42.8 + RANGE_TOL_PP
    checks, parts, values = [], [], {}
    for s in ("S1", "S2", "S3"):
        h = c.vals("E5", HQC, s, lambda r: r.path_at_stop(c.stop))
        rh = c.vals("E5", "RH-NBV", s, lambda r: r.path_at_stop(c.stop))
        sh, sr = stat(h), stat(rh)
        red = 100.0 * (1.0 - sh.mean / sr.mean) if sh.n and sr.n and sr.mean > 0 else None
        checks.append(Check(f"{s}: HQC-NBV's path is shorter than RH-NBV's", exceeds(rh, h),
                            f"HQC-NBV {sh.fmt()}, RH-NBV {sr.fmt()} units"))
        checks.append(Check(f"{s}: the reduction lies in [{lo:g}, {hi:g}] %", within(red, lo, hi),
                            _pct(red)))
        parts.append(f"{s}: HQC-NBV {sh.fmt()} vs RH-NBV {sr.fmt()} units ({_pct(red)} shorter)")
        values[s] = {"HQC-NBV": sh.to_dict(), "RH-NBV": sr.to_dict(), "reduction_pct": red}
        if s == "S2":
            checks.append(Check(f"S2: HQC-NBV's path within {100 * REL_TOL:g} % of 32 units",
                                within(_m(sh), 32 * (1 - REL_TOL), 32 * (1 + REL_TOL)),
                                sh.fmt()))
            checks.append(Check(f"S2: RH-NBV's path within {100 * REL_TOL:g} % of 56 units",
                                within(_m(sr), 56 * (1 - REL_TOL), 56 * (1 + REL_TOL)),
                                sr.fmt()))
    return ClaimResult(9, "Fig. 7 (a)", "Path length 20.2-42.8 % shorter than RH-NBV "
                       f"(S2: 32 against 56 units) (ours: path up to {100 * c.stop:g} % coverage "
                       "or the end of the run)", "; ".join(parts), tuple(checks), values)


def _c10(c: _Ctx) -> ClaimResult:
    lo, hi = 7.9 - RANGE_TOL_PP, 49.2 + RANGE_TOL_PP
    checks, parts = [], []
    values: dict[str, dict[str, Any]] = {}
    for s in ("S1", "S2", "S3"):
        h = c.vals("E5", HQC, s, lambda r: r.efficiency(c.stop))
        sh = stat(h)
        values[s] = {"HQC-NBV": sh.to_dict()}
        for a in CLASSICAL:
            o = c.vals("E5", a, s, lambda r: r.efficiency(c.stop))
            so = stat(o)
            gain = 100.0 * (sh.mean / so.mean - 1.0) if sh.n and so.n and so.mean > 0 else None
            checks.append(Check(f"{s}: HQC-NBV's efficiency exceeds {a}'s", exceeds(h, o),
                                f"HQC-NBV {sh.fmt(2)}, {a} {so.fmt(2)} %/unit"))
            checks.append(Check(f"{s}: the gain over {a} lies in [{lo:g}, {hi:g}] %",
                                within(gain, lo, hi), _pct(gain)))
            parts.append(f"{s} vs {a}: {_pct(gain)}")
            values[s][a] = so.to_dict()
            values[s][f"gain_vs_{a}_pct"] = gain
    return ClaimResult(10, "Fig. 7 (b)", "Exploration efficiency (coverage per unit of path) "
                       "7.9-49.2 % higher than the classical methods", "; ".join(parts),
                       tuple(checks), values)


def _c11(c: _Ctx) -> ClaimResult:
    def spread(exp: str, arm: str, s: str) -> float | None:
        runs = c.runs(exp, arm, s)
        if len(runs) < 2:
            return None
        cov = np.asarray([[r.coverage_at(k) for k in range(5, 11)] for r in runs])
        return float(np.mean(np.std(cov, axis=0, ddof=1)))

    def pct(x: float | None) -> str:
        return _pct(None if x is None else 100 * x, 2)

    checks, parts = [], []
    values: dict[str, dict[str, float | None]] = {}
    for s in ("S1", "S2", "S3"):
        hs = spread("E5", HQC, s)
        values[s] = {HQC: hs}
        for a in CLASSICAL:
            os_ = spread("E5", a, s)
            values[s][a] = os_
            ok = None if hs is None or os_ is None else bool(hs < os_)
            checks.append(Check(f"{s}: HQC-NBV's std of coverage over seeds (mean over views "
                                f"5-10) is lower than {a}'s", ok, f"{pct(hs)} vs {pct(os_)}"))
        parts.append(f"{s}: std HQC-NBV {pct(hs)}, "
                     + ", ".join(f"{a} {pct(values[s][a])}" for a in CLASSICAL))
    same = sorted({a for s in values for a in CLASSICAL if values[s].get(a) == 0.0})
    if same:
        parts.append(f"{', '.join(same)}: identical runs across seeds (deterministic for a "
                     "fixed start pose)")
    return ClaimResult(11, "Fig. 6", "HQC varies less across runs in views 5-10",
                       "; ".join(parts), tuple(checks), values)


_CLAIMS: tuple[Callable[[_Ctx], ClaimResult], ...] = (
    _c1, _c2, _c3, _c4, _c5, _c6, _c7, _c8, _c9, _c10, _c11)

RULES: tuple[str, ...] = (
    "Verdict: **holds** if every check of the claim passes, **does not hold** if none "
    "passes, **partly** otherwise (also when some checks have no data), **no data** when no "
    "check could be evaluated (an experiment not run or a planner missing).",
    f"'A exceeds B' / 'A is lower than B': the difference of the means over seeds is larger "
    f"than {SE_FACTOR:g} standard error, sqrt(s_A^2/n_A + s_B^2/n_B) (sample std).",
    f"A coverage the paper states: within {COVERAGE_TOL_PP:g} percentage points (pp); a view "
    f"count or path length: within {100 * REL_TOL:g} %; a percentage difference: within "
    f"{PERCENT_TOL_PP:g} pp; a range of percentages: widened by {RANGE_TOL_PP:g} pp each side.",
    "Views to a coverage level: runs that never reach the level count at their view budget "
    "(the number of runs reaching it is shown); a check that the paper's view count is met "
    "also needs at least half the runs to reach the level.",
    "Coverage after n views: the run's final coverage if it stopped earlier (the coverage "
    "target was 1.0, so runs stop only at the budget, by stalling or when the planner is done).",
    "Path length and efficiency (coverage in % per unit of path): at the first view reaching "
    "the stop level, or the run's last view if it never does.",
    f"Convergence (claim 4): per planning step, normalised gap g_i = (c_i - E0)/(c_0 - E0) to "
    f"that Hamiltonian's exact ground energy E0; final gap from the step's final energy; "
    f"iterations to converge = first iteration where the trailing {SMOOTH_WINDOW}-iteration "
    f"moving average of g is <= {GAP_TOL:g} (never: the trace length); averaged over the "
    f"steps of a run, then over runs.",
)


def evaluate_claims(results: Results, *, stop_level: float = 0.95) -> list[ClaimResult]:
    """Check the eleven claims against ``results``."""
    ctx = _Ctx(results, stop_level)
    return [fn(ctx) for fn in _CLAIMS]
