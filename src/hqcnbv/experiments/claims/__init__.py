"""The paper's eleven quantitative claims, checked against our results.

- :mod:`~hqcnbv.experiments.claims.rules`: the claim records, the verdict rule and the
  comparisons (tolerances, "A exceeds B" by a paired bootstrap interval above 0);
- :mod:`~hqcnbv.experiments.claims.checks`: one check function per kind of statement
  (:mod:`~.ablations` for claims 1-5, :mod:`~.versus` for 6-11); beyond the paper,
  :mod:`~.objective` for the objective formulation's targets (12-18) and :mod:`~.lookahead`
  for the lookahead formulation's (19-22);
- :mod:`~hqcnbv.experiments.claims.table`: the claims table and :func:`evaluate_claims`.
"""

from __future__ import annotations

from hqcnbv.experiments.claims.rules import (
    COVERAGE_TOL_PP,
    PERCENT_TOL_PP,
    RANGE_TOL_PP,
    REL_TOL,
    RULE_EXCEEDS,
    RULES,
    VERDICTS,
    Check,
    ClaimResult,
    ClaimSpec,
    exceeds,
    failed_checks,
    verdict,
    within,
)
from hqcnbv.experiments.claims.table import CLAIMS, evaluate_claims

__all__ = [
    "COVERAGE_TOL_PP",
    "REL_TOL",
    "PERCENT_TOL_PP",
    "RANGE_TOL_PP",
    "RULE_EXCEEDS",
    "VERDICTS",
    "RULES",
    "CLAIMS",
    "Check",
    "ClaimResult",
    "ClaimSpec",
    "verdict",
    "failed_checks",
    "exceeds",
    "within",
    "evaluate_claims",
]
