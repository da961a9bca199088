"""Checks of the lookahead formulation's targets (claims 19-22, experiment E8): not the paper's
claims but the targets set for the ``hqc`` planner's lookahead formulation (two views chosen
jointly on two registers), each checked per scene of E8, paired by seed
(:mod:`hqcnbv.experiments.bootstrap`); the step-time target reuses
:func:`~hqcnbv.experiments.claims.objective.step_time`.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from hqcnbv.experiments.bootstrap import Interval, paired_difference
from hqcnbv.experiments.claims.format import compare_check, diff_text, level_text
from hqcnbv.experiments.claims.objective import argmin_rate_beats
from hqcnbv.experiments.claims.rules import (
    Check,
    ClaimData,
    ClaimSpec,
    Finding,
    enough_reach,
    reached,
)

__all__ = ["fewer_views", "argmin_rate_gain", "views_check", "RULE_CENSORED"]

#: How views-to-level checks of this module treat runs that never reach the level.
RULE_CENSORED = ("a run that never reaches the level counts at its view budget (both arms); "
                 "at least half of {a}'s runs reach the level")


def views_check(d: ClaimData, scene: str, a: str, b: str, level: float, *,
                context: bool = False) -> tuple[Check, Interval | None]:
    """The check that ``a`` needs fewer views than ``b`` to reach ``level`` on ``scene``
    (the rule in :func:`fewer_views`), and the paired difference ``a - b`` [views] (``None``
    without pairs)."""
    va, vb = (d.by_seed(x, scene, lambda r: r.views_to_censored(level)) for x in (a, b))
    lv = level_text(level)
    base = compare_check(f"{scene}: {a} needs fewer views than {b} to reach {lv}", (a, va),
                         (b, vb), -1, context=context)
    ra = d.runs(a, scene)
    (ka, na), (kb, nb) = reached(ra, level), reached(d.runs(b, scene), level)
    check = replace(base, passed=enough_reach(base.passed, ra, level),
                    value=f"{base.value}; reached {lv}: {a} {ka}/{na}, {b} {kb}/{nb}",
                    rule=f"{base.rule}; {RULE_CENSORED.format(a=a)}")
    return check, paired_difference(va, vb)


def _data(iv: Interval | None) -> dict[str, Any] | None:
    return None if iv is None else iv.to_dict()


def fewer_views(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(first, second)``: per scene and level of ``targets["levels"]``, ``first`` needs
    fewer views than ``second`` to reach it (paired; censoring in Notes).

    Notes
    -----
    Per scene and per level of ``targets["levels"]``, the first arm needs
    fewer views than the second to reach the level: the paired 95 % interval of the views
    difference lies below 0. A run that never reaches the level within its view budget counts
    at that budget (:meth:`~hqcnbv.experiments.results.RunSeries.views_to_censored`), in both
    arms alike, and the check also needs at least half of the first arm's runs to reach the
    level (:func:`~hqcnbv.experiments.claims.rules.enough_reach`): censoring the first arm's
    runs would understate its views, so a verdict of "fewer" never rests on runs of it that did
    not get there. The runs reaching the level are shown for both arms.
    """
    first, second = spec.arms
    checks, parts = [], []
    values: dict[str, dict[str, object]] = {}
    for s in spec.scenes:
        values[s], texts = {}, []
        for level in (float(x) for x in spec.targets["levels"]):
            check, iv = views_check(d, s, first, second, level)
            checks.append(check)
            values[s][level_text(level)] = _data(iv)
            texts.append(f"to {level_text(level)} {diff_text(iv)}")
        parts.append(f"{s} " + ", ".join(texts))
    return f"views {first} - {second}: " + "; ".join(parts), checks, values


def argmin_rate_gain(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Arms ``(first, second)``: per scene, ``first``'s decision = pair argmin rate exceeds
    ``second``'s (paired), and a context row: ``first`` needs fewer views than ``second`` to
    reach ``targets["level"]`` (the effect and its interval, either way).

    Notes
    -----
    Per scene, the first arm's decision = exact pair argmin rate
    (results column ``decision_is_argmin``: no pair code has a lower ``J``) exceeds the second
    arm's (:func:`~hqcnbv.experiments.claims.objective.argmin_rate_beats`), with a context row
    (never in the verdict) of the effect on views to ``targets["level"]``, shown either way.
    """
    first, second = spec.arms
    level = float(spec.targets["level"])
    lv = level_text(level)
    checks: list[Check] = []
    parts = []
    values: dict[str, object] = {}
    for s in spec.scenes:
        ours, rows, _ = argmin_rate_beats(d, replace(spec, scenes=(s,)))
        view_row, iv = views_check(d, s, first, second, level, context=True)
        checks += [*rows, view_row]
        values[s] = {f"views_to_{lv}": _data(iv)}
        rate = ours.removeprefix(f"{first} - {second}: ").removeprefix(f"{s} ")
        parts.append(f"{s} decision = argmin {rate}, views to {lv} {diff_text(iv)}")
    return f"{first} - {second}: " + "; ".join(parts), checks, values
