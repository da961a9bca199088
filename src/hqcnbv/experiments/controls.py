"""The random controls at three budgets beside the circuit's decisions, from the results table."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from hqcnbv.experiments.bootstrap import mean_interval
from hqcnbv.experiments.compare import kind_of
from hqcnbv.experiments.experiment_table import Arm, Experiment
from hqcnbv.experiments.noise import step_values
from hqcnbv.experiments.results import Results, RunSeries

__all__ = ["CONTROL_COLUMNS", "control_arms", "control_lines"]

#: The per-step columns of the three budgets, in the table's order.
CONTROL_COLUMNS: tuple[str, ...] = ("control_p_samples", "control_p_evaluations",
                                    "control_p_time")
_FORMULATIONS = ("objective", "lookahead")


def control_arms(exp: Experiment) -> list[Arm]:
    """The arms of ``exp`` whose steps record the in-step controls (the ``hqc`` planner's
    objective and lookahead formulations)."""
    return [a for a in exp.arms if a.planner == "hqc"
            and str(dict(a.options).get("formulation", "")) in _FORMULATIONS]


def _run_means(runs: Sequence[RunSeries], steps: Mapping[str, Mapping[str, list[float]]]
               ) -> dict[str, list[float]]:
    """Per column, each run's mean over its steps (runs without the column left out)."""
    cols = ("decision_is_argmin", *CONTROL_COLUMNS)
    out: dict[str, list[float]] = {c: [] for c in cols}
    for r in runs:
        per = steps.get(r.run_id) or {}
        for c in cols:
            v = per.get(c) or []
            if v:
                out[c].append(float(np.mean(v)))
    return out


def _cell(values: Sequence[float]) -> str:
    iv = mean_interval(list(values))
    return "no data" if iv is None else iv.fmt(1, 100.0)


def control_lines(results: Results, exp: Experiment) -> list[str]:
    """The Markdown table of the circuit's decisions against the random controls of the same
    steps (empty when ``exp`` has no arm that records them).

    Notes
    -----
    Per scene kind (generated kinds, ``map``, ``S``) and pooled over every scene, for each
    arm of :func:`control_arms`: the share of steps whose decision is a minimum of that step's
    ``J`` (column ``decision_is_argmin``) beside the probability that the best of ``N``
    uniformly random used codes is one, for the three counts ``N`` of the objective
    formulation's in-step controls (columns ``control_p_samples``, ``control_p_evaluations``,
    ``control_p_time``): the circuit's readout shots, its cost evaluations times the shots,
    and its cost evaluations times the draws that cost as much time as one evaluation. Each
    cell is the mean over scenes of the scene's mean over its runs of the run's mean over its
    steps, with the percentile-bootstrap interval over scenes (the scene is the unit of
    replication, as in the pooled comparison rows).
    """
    arms = control_arms(exp)
    if not arms:
        return []
    steps = step_values(results)
    head = ["| scenes | arm | scenes (runs) | decision = argmin J [%] | random, equal samples "
            "[%] | random, equal evaluations [%] | random, equal time [%] |",
            "|---|---|---|---|---|---|---|"]
    rows: list[str] = []
    groups: dict[str, list[str]] = {}
    for s in exp.scenes:
        groups.setdefault(kind_of(s), []).append(s)
    if len(groups) > 1:
        groups["pooled"] = list(exp.scenes)
    any_control = False
    for name, scenes in groups.items():
        for arm in arms:
            per_scene: dict[str, list[float]] = {c: [] for c in ("decision_is_argmin",
                                                                  *CONTROL_COLUMNS)}
            n_runs = 0
            for s in scenes:
                runs = results.select(exp.id, arm.label, s)
                n_runs += len(runs)
                for c, v in _run_means(runs, steps).items():
                    if v:
                        per_scene[c].append(float(np.mean(v)))
            any_control |= any(per_scene[c] for c in CONTROL_COLUMNS)
            n_sc = len(per_scene["decision_is_argmin"])
            rows.append(f"| {name} | {arm.label} | {n_sc} ({n_runs}) | "
                        + " | ".join(_cell(per_scene[c]) for c in ("decision_is_argmin",
                                                                    *CONTROL_COLUMNS)) + " |")
    intro = ("The circuit's decisions against random controls on the same steps' `J`: the "
             "probability that the best of N uniformly random used codes is a minimum of "
             "`J`, at N = the readout shots, = evaluations x shots, and = evaluations x the "
             "draws that cost one evaluation's time (means over scenes of per-run step "
             "means, bootstrap interval over scenes).")
    if not any_control:
        return [intro + " The runs of this table predate the in-step control record: the "
                "control columns have no data.", "", *head, *rows]
    return [intro, "", *head, *rows]
