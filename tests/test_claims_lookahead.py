"""The lookahead formulation's claims (19-22, experiment E8) on synthetic results: views to
90 % and 95 % against the one-view objective planner and greedy (censored runs included),
the decision = pair argmin rate with and without the inter-register entanglers with its
context row, and the step time."""

from __future__ import annotations

from collections.abc import Sequence

import pytest

from hqcnbv.experiments import evaluate_claims
from hqcnbv.experiments.claims import CLAIMS
from hqcnbv.experiments.experiment_table import EXPERIMENTS, GREEDY, LOOKAHEAD_ID
from hqcnbv.experiments.results import Results
from hqcnbv.experiments.rows import CSV_COLUMNS
from hqcnbv.experiments.store import rows_to_table

E8 = next(e for e in EXPERIMENTS if e.id == LOOKAHEAD_ID)
BY_NUMBER = {c.number: c for c in CLAIMS}
BUDGET = 12


def _curve(to90: int | None, to95: int | None, n: int = BUDGET) -> list[float]:
    """Coverage after views 1..n: 0.9 first at view ``to90``, 0.95 at ``to95`` (``None``:
    never), rising slowly before."""
    out = []
    for v in range(1, n + 1):
        c = 0.5 + 0.02 * v
        if to90 is not None and v >= to90:
            c = 0.92
        if to95 is not None and v >= to95:
            c = 0.96
        out.append(min(c, 0.89) if to90 is None or v < to90 else c)
    return out


def _rows(arm: str, scene: str, seed: int, coverage: Sequence[float],
          argmin: Sequence[bool] | None = None, plan_s: float = 0.1) -> list[dict[str, str]]:
    rows = []
    rid = f"{arm}-{scene}-{seed}"
    for view, c in enumerate(coverage, start=1):
        row = dict.fromkeys(CSV_COLUMNS, "")
        flag = "" if view == 1 or argmin is None else str(int(argmin[(view - 2) % len(argmin)]))
        row.update(run_id=rid, status="ok", kind="episode", scene=scene, planner="hqc",
                   engine="statevector", options="{}", memberships=f"{LOOKAHEAD_ID}:{arm}",
                   seed_index=str(seed), max_views=str(BUDGET), n_views=str(len(coverage)),
                   terminated_by="max_views", view=str(view), coverage=f"{c:.6f}",
                   path_length=str(float(view)), step_length="1", fallback="0",
                   plan_time_s="0" if view == 1 else str(plan_s), decision_is_argmin=flag)
        rows.append(row)
    return rows


def _results(runs: dict[str, list[tuple[list[float], Sequence[bool] | None, float]]]
             ) -> Results:
    """``runs[arm]``: per seed ``(coverage, argmin flags, planning time [s])``, the same on
    every scene of E8."""
    rows = [r for arm, per_seed in runs.items() for s in E8.scenes
            for seed, (cov, flags, t) in enumerate(per_seed)
            for r in _rows(arm, s, seed, cov, flags, t)]
    return Results.from_rows(rows, table=rows_to_table(rows))


def _claim(results: Results, number: int):  # noqa: ANN202
    (c,) = evaluate_claims(results, claims=[BY_NUMBER[number]])
    return c


def test_the_claims_read_e8_and_its_scenes() -> None:
    assert [c.number for c in CLAIMS][-8:] == [19, 20, 21, 22, 23, 24, 25, 26]
    # the held-out claims read H on all its scenes
    for n in (23, 24):
        assert BY_NUMBER[n].experiment == "H" and len(BY_NUMBER[n].scenes) == 38
    for n in (19, 20, 21):
        assert BY_NUMBER[n].experiment == LOOKAHEAD_ID and BY_NUMBER[n].scenes == E8.scenes
        assert BY_NUMBER[n].subject == "LA-inter"
    assert BY_NUMBER[20].arms == ("LA-inter", GREEDY)
    assert BY_NUMBER[22].scenes == ("S1",) and BY_NUMBER[22].targets == {"ms": 500}


@pytest.mark.parametrize(("number", "other"), [(19, "Objective"), (20, GREEDY)])
def test_fewer_views_to_90_and_95(number: int, other: str) -> None:
    seeds = range(6)
    better = _results({"LA-inter": [(_curve(4 + k % 2, 6 + k % 2), None, 0.1) for k in seeds],
                       other: [(_curve(7 + k % 2, 9 + k % 2), None, 0.1) for k in seeds]})
    c = _claim(better, number)
    assert c.verdict == "holds" and len(c.checks) == 2 * len(E8.scenes)
    first = c.checks[0]
    assert first.description == f"{E8.scenes[0]}: LA-inter needs fewer views than {other} " \
                                "to reach 90 %"
    assert "diff -3.0 [-3.0, -3.0]" in first.value and "reached 90 %: LA-inter 6/6" in first.value
    assert "counts at its view budget" in first.rule and "at least half" in first.rule
    assert c.values[E8.scenes[0]]["95 %"]["estimate"] == pytest.approx(-3.0)
    # the same views: the interval is [0, 0], which does not exclude 0
    same = _results({"LA-inter": [(_curve(5, 8), None, 0.1)] * 6,
                     other: [(_curve(5, 8), None, 0.1)] * 6})
    assert _claim(same, number).verdict == "does not hold"
    # lower at 90 % only: partly, the 95 % checks named
    mixed = _results({"LA-inter": [(_curve(4, 9 + k % 2), None, 0.1) for k in seeds],
                      other: [(_curve(7, 8 + k % 2), None, 0.1) for k in seeds]})
    c = _claim(mixed, number)
    assert c.verdict == "partly"
    assert all("95 %" in ch.description for ch in c.failed)


def test_censored_runs_count_at_the_budget_and_need_half_reaching() -> None:
    # neither arm ever reaches 95 %: both at the budget, no difference
    never = _results({"LA-inter": [(_curve(4, None), None, 0.1)] * 4,
                      "Objective": [(_curve(8, None), None, 0.1)] * 4})
    c = _claim(never, 19)
    c95 = [ch for ch in c.checks if "95 %" in ch.description]
    assert all(ch.passed is False for ch in c95)
    assert all(f"LA-inter {BUDGET}.0" in ch.value and "LA-inter 0/4" in ch.value for ch in c95)
    assert all(ch.passed for ch in c.checks if "90 %" in ch.description)
    # LA-inter reaches 95 % in 4 of 10 seeds (Objective in none): the paired interval is
    # below 0, but most of LA-inter's runs are censored, so the check fails
    la = [(_curve(3, 3), None, 0.1)] * 4 + [(_curve(3, None), None, 0.1)] * 6
    few = _results({"LA-inter": la, "Objective": [(_curve(5, None), None, 0.1)] * 10})
    ch = next(x for x in _claim(few, 19).checks if "95 %" in x.description)
    assert "diff -3.6" in ch.value and "LA-inter 4/10" in ch.value
    assert ch.passed is False
    # with 5 of 10 the same lead passes
    la = [(_curve(3, 3), None, 0.1)] * 5 + [(_curve(3, None), None, 0.1)] * 5
    half = _results({"LA-inter": la, "Objective": [(_curve(5, None), None, 0.1)] * 10})
    assert next(x for x in _claim(half, 19).checks if "95 %" in x.description).passed is True


def test_entanglers_raise_the_pair_argmin_rate_with_a_views_context_row() -> None:
    seeds = range(5)
    inter = [(_curve(5, 7), [True, True, True, k % 2 == 0], 0.1) for k in seeds]
    intra = [(_curve(6, 8), [True, False, False, False], 0.1) for k in seeds]
    c = _claim(_results({"LA-inter": inter, "LA-intra": intra}), 21)
    assert c.verdict == "holds"
    counted = [ch for ch in c.checks if not ch.context]
    context = [ch for ch in c.checks if ch.context]
    assert len(counted) == len(context) == len(E8.scenes)
    assert counted[0].description == f"{E8.scenes[0]}: LA-inter's decision = argmin rate " \
                                     "exceeds LA-intra's"
    assert context[0].description == f"{E8.scenes[0]}: LA-inter needs fewer views than " \
                                     "LA-intra to reach 90 %"
    assert context[0].passed is True and "diff -1.0" in context[0].value
    assert c.values[E8.scenes[0]]["views_to_90 %"]["estimate"] == pytest.approx(-1.0)
    assert "decision = argmin diff +" in c.ours and "views to 90 % diff -1.0" in c.ours
    # the rates swapped: the claim fails; the views row is context and never decides it
    pairs = list(zip(inter, intra, strict=True))
    c = _claim(_results({"LA-inter": [(x[0], y[1], 0.1) for x, y in pairs],
                         "LA-intra": [(y[0], x[1], 0.1) for x, y in pairs]}), 21)
    assert c.verdict == "does not hold"
    assert all(ch.passed for ch in c.checks if ch.context)


def test_step_time_target() -> None:
    fast = _results({"LA-inter": [(_curve(5, 7), None, 0.3)] * 2})
    c = _claim(fast, 22)
    assert c.verdict == "holds" and "300.0 ms over 22 steps" in c.checks[0].value
    assert _claim(_results({"LA-inter": [(_curve(5, 7), None, 0.7)] * 2}), 22).verdict == \
        "does not hold"
    assert _claim(_results({"Objective": [(_curve(5, 7), None, 0.3)]}), 22).verdict == \
        "no data"
