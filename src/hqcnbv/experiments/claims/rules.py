"""How a claim is judged: the records of a claim, the verdict rule (:func:`verdict`) and the
comparisons (written out once in :data:`RULES`, at the top of the report).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from hqcnbv.experiments import bootstrap
from hqcnbv.experiments.bootstrap import excludes_zero, paired_difference
from hqcnbv.experiments.compare import scene_levels
from hqcnbv.experiments.metrics import LEVEL_STEP
from hqcnbv.experiments.results import Results, RunSeries
from hqcnbv.experiments.stats import GAP_TOL, SMOOTH_WINDOW, Stat

__all__ = [
    "COVERAGE_TOL_PP",
    "REL_TOL",
    "PERCENT_TOL_PP",
    "RANGE_TOL_PP",
    "VERDICTS",
    "RULES",
    "RULE_EXCEEDS",
    "Check",
    "ClaimResult",
    "ClaimData",
    "ClaimSpec",
    "Finding",
    "verdict",
    "failed_checks",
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
VERDICTS = ("holds", "partly", "does not hold", "no data")

#: The rule of "A exceeds B", as a check's rule column names it.
RULE_EXCEEDS = "paired 95 % CI of A - B > 0"

RULES: tuple[str, ...] = (
    "Verdict: a claim **holds** only if every one of its checks passes; **partly** if some "
    "pass and others fail or have no data (the failing checks are named); **does not hold** "
    "if none passes; **no data** when no check could be evaluated (an experiment not run or "
    "a planner missing). Rows marked *context* (arms the paper does not name, such as our "
    "Greedy) are shown but never enter a verdict.",
    f"'A exceeds B' / 'A is lower than B': runs are paired by seed (same start, same random "
    f"numbers); A exceeds B when the {100 * bootstrap.CONFIDENCE:g} % percentile-bootstrap "
    f"interval of the mean paired difference A - B lies above 0 ({bootstrap.RESAMPLES:,} "
    f"resamples of the pairs, drawn by numpy.random.default_rng({bootstrap.SEED}); at least "
    f"{bootstrap.MIN_PAIRS} pairs, else no data). Intervals are written [low, high].",
    f"A coverage the paper states: the mean within {COVERAGE_TOL_PP:g} percentage points "
    f"(pp); a view count or path length: within {100 * REL_TOL:g} %; a percentage difference: "
    f"within {PERCENT_TOL_PP:g} pp; a range of percentages: widened by {RANGE_TOL_PP:g} pp "
    "each side.",
    "Views to a coverage level: runs that never reach the level count at their view budget "
    "(the number of runs reaching it is shown); a check that the paper's view count is met "
    "also needs at least half the runs to reach the level.",
    "Coverage after n views: the run's final coverage if it stopped earlier (the coverage "
    "target was 1.0, so runs stop only at the budget, by stalling or when the planner is done).",
    f"Path length and efficiency (coverage in % per unit of path) are read at the common "
    f"coverage level of each comparison: the lowest final coverage over every run of every "
    f"arm compared on that scene, floored to {100 * LEVEL_STEP:g} pp and capped at the stop "
    "level, so that every run did the same work. Beside them, the mean coverage over the "
    "common path (the area under coverage against path up to the shortest total path of the "
    "comparison, divided by that path).",
    f"Convergence (claim 4): per planning step, normalised gap g_i = (c_i - E0)/(c_0 - E0) to "
    f"that Hamiltonian's exact ground energy E0; final gap from the step's final energy; "
    f"iterations to converge = first iteration where the trailing {SMOOTH_WINDOW}-iteration "
    f"moving average of g is <= {GAP_TOL:g} (never: the trace length); averaged over the "
    f"steps of a run, then over runs.",
)


@dataclass(frozen=True)
class Check:
    """One comparison of a claim (one row of the report).

    Attributes
    ----------
    description : str
        What is compared.
    passed : bool or None
        The outcome; ``None`` when there is no data.
    value : str
        Our number(s) behind the outcome, formatted.
    rule : str
        The rule applied (e.g. :data:`RULE_EXCEEDS`, ``"within 3 pp of 95.8 %"``).
    context : bool
        A context row: shown, never part of the verdict.
    id : str
        ``"<claim>.<k>"``, set by :class:`ClaimResult`.
    """

    description: str
    passed: bool | None
    value: str = ""
    rule: str = ""
    context: bool = False
    id: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"id": self.id, "description": self.description, "passed": self.passed,
                "value": self.value, "rule": self.rule, "context": self.context}


@dataclass(frozen=True)
class ClaimResult:
    """A claim, our numbers and the verdict (checks are numbered ``<number>.<k>``).

    ``experiment`` is the experiment it reads, ``subject`` the arm it is a claim about (the
    paper's planner for the paper's experiments).
    """

    number: int
    figure: str
    paper: str
    ours: str
    checks: tuple[Check, ...]
    values: Mapping[str, Any] = field(default_factory=dict)
    experiment: str = ""
    subject: str = ""

    def __post_init__(self) -> None:
        numbered = tuple(c if c.id else replace(c, id=f"{self.number}.{k}")
                         for k, c in enumerate(self.checks, start=1))
        object.__setattr__(self, "checks", numbered)

    @property
    def verdict(self) -> str:
        return verdict(self.checks)

    @property
    def failed(self) -> tuple[Check, ...]:
        """The checks that keep the claim from holding (failed or without data)."""
        return failed_checks(self.checks)

    def to_dict(self) -> dict[str, Any]:
        return {"number": self.number, "figure": self.figure, "paper": self.paper,
                "experiment": self.experiment, "subject": self.subject,
                "ours": self.ours, "verdict": self.verdict,
                "failed": [c.id for c in self.failed],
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
        Cap of the common coverage level of a comparison.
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

    def by_seed(self, arm: str, scene: str, fn: Callable[[RunSeries], float | None]
                ) -> dict[int, float]:
        """The finite values of ``fn`` over the runs of ``arm`` on ``scene``, by seed index."""
        out = {}
        for r in self.runs(arm, scene):
            v = fn(r)
            if v is not None and math.isfinite(v):
                out[r.seed_index] = float(v)
        return out

    def levels(self, arms: Iterable[str], scene: str) -> tuple[float | None, float | None]:
        """The common coverage level and common path of ``arms`` on ``scene``."""
        lv = scene_levels([r for a in arms for r in self.runs(a, scene)], self.stop)
        return lv.level, lv.path


@dataclass(frozen=True)
class ClaimSpec:
    """One row of the claims table.

    Attributes
    ----------
    number : int
        The claim's number (1 ... 26; 1-11 are the paper's).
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
        The paper's numbers, or the targets beyond the paper (and the view counts and levels
        they are stated at).
    check : callable
        ``check(data, spec) -> Finding`` (:mod:`hqcnbv.experiments.claims.checks`).
    context : tuple of str
        Arms compared in context rows (not in the paper, e.g. ``"Greedy"``).
    subject : str
        The arm the claim is about; default the paper's planner for an experiment of the
        paper (one with a figure), else the first arm.

    Notes
    -----
    Every check reads one row: the experiment, the arms and scenes it compares (in the order its
    docstring names) and the numbers (``targets``). It returns a :data:`Finding`: our numbers in
    words, the checks (one row each) and our numbers as data.
    """

    number: int
    figure: str
    paper: str
    experiment: str
    arms: tuple[str, ...]
    scenes: tuple[str, ...]
    targets: Mapping[str, Any]
    check: Callable[[ClaimData, ClaimSpec], Finding]
    context: tuple[str, ...] = ()
    subject: str = ""

    def statement(self, stop_level: float) -> str:
        """:attr:`paper` with the stop level and the smoothing window filled in."""
        return self.paper.format(stop_pct=f"{100 * stop_level:g}", smooth_window=SMOOTH_WINDOW)


def verdict(checks: Sequence[Check]) -> str:
    """The rule: all pass -> holds; none passes -> does not hold; else partly; no data.

    Context rows are left out.

    Notes
    -----
    Every claim is broken into *checks* (one comparison each, a row of the report with its
    numbers, its rule and pass or fail), and the verdict follows one rule for all claims:
    **holds** if every check passes, **does not hold** if none passes, **partly** otherwise,
    naming the checks that failed (a check without data cannot pass); **no data** if no check
    could be evaluated (e.g. a planner is missing). *Context* rows (``Check.context``: comparisons
    with arms the paper does not name, such as our ``greedy``) are shown beside the checks but do
    not enter the verdict.

    The comparisons (:data:`RULES`):

    - "A exceeds B" (:func:`exceeds`): runs are paired by seed, and the 95 % percentile-bootstrap
      interval of the mean paired difference ``A - B`` (:mod:`hqcnbv.experiments.bootstrap`)
      lies above 0.
    - A coverage the paper states is matched within :data:`COVERAGE_TOL_PP` percentage points, a
      view count or a path length within :data:`REL_TOL` relative, a percentage difference
      within :data:`PERCENT_TOL_PP` percentage points, a range of percentages widened by
      :data:`RANGE_TOL_PP` on both ends (all on the mean over seeds).
    - Views to a coverage level: a run that never reaches it counts at its view budget.
    - Path length and efficiency are read at the comparison's common coverage level
      (:mod:`hqcnbv.experiments.metrics`), with the area under coverage against path beside them.
    """
    counted = [c for c in checks if not c.context]
    evaluated = [c for c in counted if c.passed is not None]
    if not evaluated:
        return "no data"
    n_pass = sum(1 for c in evaluated if c.passed)
    if n_pass == len(counted):
        return "holds"
    if n_pass == 0:
        return "does not hold"
    return "partly"


def failed_checks(checks: Sequence[Check]) -> tuple[Check, ...]:
    """The counted checks that did not pass (failed or without data)."""
    return tuple(c for c in checks if not c.context and c.passed is not True)


def exceeds(a: Mapping[int, float] | Sequence[float], b: Mapping[int, float] | Sequence[float]
            ) -> bool | None:
    """Whether ``a`` exceeds ``b``: the paired interval of ``a - b`` lies above 0.

    ``a`` and ``b`` are values by seed index (a sequence is indexed by position); only seeds
    both have are paired. ``None`` with fewer than :data:`~.bootstrap.MIN_PAIRS` pairs.
    """
    return excludes_zero(paired_difference(a, b), 1)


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
