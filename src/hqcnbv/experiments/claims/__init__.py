"""The 26 claims checked against the results: the paper's eleven quantitative claims (1-11) and
the targets set beyond it for the objective formulation (12-18), the lookahead formulation
(19-22), the held-out scenes (23-24) and team exploration (25-26), with the verdict rule of
:mod:`~hqcnbv.experiments.claims.rules` and the table of
:mod:`~hqcnbv.experiments.claims.claim_table`.
"""

from __future__ import annotations

from hqcnbv.experiments.claims.claim_table import CLAIMS, evaluate_claims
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
