"""The paper's eleven quantitative claims, checked against our results.

- :mod:`~hqcnbv.experiments.claims.rules`: the claim records, the verdict rule and the
  comparisons (tolerances, "A exceeds B" by more than a standard error);
- :mod:`~hqcnbv.experiments.claims.checks`: one check function per kind of statement;
- :mod:`~hqcnbv.experiments.claims.table`: the claims table and :func:`evaluate_claims`.
"""

from __future__ import annotations

from hqcnbv.experiments.claims.rules import (
    COVERAGE_TOL_PP,
    PERCENT_TOL_PP,
    RANGE_TOL_PP,
    REL_TOL,
    RULES,
    SE_FACTOR,
    VERDICTS,
    Check,
    ClaimResult,
    ClaimSpec,
    exceeds,
    verdict,
    within,
)
from hqcnbv.experiments.claims.table import CLAIMS, evaluate_claims

__all__ = [
    "COVERAGE_TOL_PP",
    "REL_TOL",
    "PERCENT_TOL_PP",
    "RANGE_TOL_PP",
    "SE_FACTOR",
    "VERDICTS",
    "RULES",
    "CLAIMS",
    "Check",
    "ClaimResult",
    "ClaimSpec",
    "verdict",
    "exceeds",
    "within",
    "evaluate_claims",
]
