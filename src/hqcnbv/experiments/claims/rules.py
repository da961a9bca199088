"""How a claim is judged: the records of a claim, the verdict rule and the comparisons.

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

from hqcnbv.experiments.results import Results, RunSeries
from hqcnbv.experiments.stats import GAP_TOL, SMOOTH_WINDOW, Stat, stat

__all__ = [
    "COVERAGE_TOL_PP",
    "REL_TOL",
    "PERCENT_TOL_PP",
    "RANGE_TOL_PP",
    "SE_FACTOR",
    "VERDICTS",
    "RULES",
    "Check",
    "ClaimResult",
    "ClaimData",
    "ClaimSpec",
    "Finding",
    "verdict",
    "exceeds",
    "within",
    "near",
    "reached",
    "enough_reach",
    "finite_values",
]

COVERAGE_TOL_PP = 3.0
REL_TOL = 0.20
PERCENT_TOL_PP = 15.0
RANGE_TOL_PP = 5.0
SE_FACTOR = 1.0
VERDICTS = ("holds", "partly", "does not hold", "no data")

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


#: What a claim's check finds: our numbers in words, the checks, our numbers as data.
Finding = tuple[str, Sequence[Check], Mapping[str, Any]]


class ClaimData:
    """The runs of one experiment, as a claim's check reads them.

    Parameters
    ----------
    results : Results
        The results table.
    experiment : str
        The experiment whose runs are read.
    stop_level : float
        Coverage at which path length and efficiency are measured.
    """

    def __init__(self, results: Results, experiment: str, stop_level: float):
        self.results = results
        self.experiment = experiment
        self.stop = stop_level

    def runs(self, arm: str, scene: str) -> list[RunSeries]:
        """Finished runs of ``arm`` on ``scene``, by seed index."""
        return self.results.select(self.experiment, arm, scene)

    def vals(self, arm: str, scene: str, fn: Callable[[RunSeries], float | None]
             ) -> list[float]:
        """The finite values of ``fn`` over the runs of ``arm`` on ``scene``."""
        return finite_values(self.runs(arm, scene), fn)


@dataclass(frozen=True)
class ClaimSpec:
    """One row of the claims table.

    Attributes
    ----------
    number : int
        The claim's number (1 ... 11).
    figure : str
        The paper's figure it is read from (e.g. ``"Fig. 2"``).
    paper : str
        The paper's statement, with our reading in parentheses; ``{stop_pct}`` (the suite's
        stop level [%]) and ``{smooth_window}`` are filled in.
    experiment : str
        The experiment whose runs the check reads (an id of the experiment table).
    arms : tuple of str
        The arm labels it compares, in the order its check documents.
    scenes : tuple of str
        The scenes it reads, in the order its check documents.
    targets : Mapping
        The paper's numbers (and the view counts and levels they are stated at).
    check : callable
        ``check(data, spec) -> Finding`` (:mod:`hqcnbv.experiments.claims.checks`).
    """

    number: int
    figure: str
    paper: str
    experiment: str
    arms: tuple[str, ...]
    scenes: tuple[str, ...]
    targets: Mapping[str, Any]
    check: Callable[[ClaimData, ClaimSpec], Finding]

    def statement(self, stop_level: float) -> str:
        """:attr:`paper` with the stop level and the smoothing window filled in."""
        return self.paper.format(stop_pct=f"{100 * stop_level:g}", smooth_window=SMOOTH_WINDOW)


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


def near(s: Stat, target: float) -> bool | None:
    """Whether a mean coverage is within :data:`COVERAGE_TOL_PP` of ``target`` [%]."""
    return within(None if s.n == 0 else 100 * s.mean, target - COVERAGE_TOL_PP,
                  target + COVERAGE_TOL_PP)


def finite_values(runs: Sequence[RunSeries], fn: Callable[[RunSeries], float | None]
                  ) -> list[float]:
    """The finite values of ``fn`` over ``runs``."""
    out = []
    for r in runs:
        v = fn(r)
        if v is not None and math.isfinite(v):
            out.append(float(v))
    return out


def reached(runs: Sequence[RunSeries], level: float) -> tuple[int, int]:
    """How many of ``runs`` reach coverage ``level``, and how many runs there are."""
    return sum(1 for r in runs if r.views_to(level) is not None), len(runs)


def enough_reach(ok: bool | None, runs: Sequence[RunSeries], level: float) -> bool | None:
    """A views-to-level check also needs at least half the runs to reach the level."""
    k, n = reached(runs, level)
    return None if ok is None else bool(ok and 2 * k >= n)
