"""The device-noise experiment's own table: decisions against the noiseless argmin, and the
fast path's steps re-run on the faithful path.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, cast

import numpy as np

from hqcnbv.experiments.bootstrap import mean_interval
from hqcnbv.experiments.experiment_table import Experiment
from hqcnbv.experiments.results import Results

__all__ = ["NOISE_COLUMNS", "STEP_COLUMNS", "noise_lines", "step_values"]

#: The results-table columns this table reads.
NOISE_COLUMNS: tuple[str, ...] = ("decision_is_argmin", "device_same_majority", "device_tvd")
#: The per-step columns :func:`step_values` reads (the in-step controls' columns may be missing
#: from a table written before them).
STEP_COLUMNS: tuple[str, ...] = (*NOISE_COLUMNS, "control_p_samples", "control_p_evaluations",
                                 "control_p_time")


#: The table :func:`step_values` last read and its values (the claims ask for every run's
#: values many times over one results table).
_LAST: list[Any] = [None, {}]


def step_values(results: Results) -> dict[str, dict[str, list[float]]]:
    """Per run id, the non-missing values of :data:`STEP_COLUMNS` over its views (a column the
    table lacks: none; do not mutate: the values of the last table read are kept and handed
    out again)."""
    table = results.table
    if table is None or any(c not in table.column_names for c in NOISE_COLUMNS):
        return {}
    if _LAST[0] is not table:
        _LAST[:] = [table, _step_values(table)]
    return cast(dict[str, dict[str, list[float]]], _LAST[1])


def _step_values(table: Any) -> dict[str, dict[str, list[float]]]:
    ids = table.column("run_id").to_pylist()
    cols = {c: table.column(c).to_pylist() for c in STEP_COLUMNS if c in table.column_names}
    out: dict[str, dict[str, list[float]]] = {}
    for i, rid in enumerate(ids):
        per = out.setdefault(str(rid), {c: [] for c in STEP_COLUMNS})
        for c in cols:
            v = _value(cols[c][i])
            if v is not None:
                per[c].append(v)
    return out


def _value(v: Any) -> float | None:
    if v is None or v == "":
        return None
    if isinstance(v, str):
        return float(v)
    return float(v)


def _cell(values: Sequence[float], digits: int = 1, scale: float = 100.0) -> str:
    iv = mean_interval(list(values))
    return "no data" if iv is None else iv.fmt(digits, scale)


def noise_lines(results: Results, exp: Experiment) -> list[str]:
    """The Markdown table of the noise experiment.

    Notes
    -----
    Experiment ``N`` (:mod:`hqcnbv.experiments.experiment_table`) runs HQC-NBV through the
    ``ibm`` engine's fast path: ideal (the compiled circuit without noise), two fake devices of
    different families, one device's noise scaled x0.5 and x2, and that device with readout
    mitigation, then the objective formulation ideal, on both devices and with x2 noise. Its
    coverage against views is the usual comparison table; this table adds, per scene and arm and
    read from the results table:

    - the rate at which a step's decision (the bitstring read out) equals the noiseless classical
      minimum of that step's cost (column ``decision_is_argmin``), the mean over runs of each
      run's rate with its bootstrap interval;
    - the steps re-run on the faithful path (the engine's ``faithful_check``): how many, the share
      whose majority vote is the same on both paths (``device_same_majority``) and the mean
      total-variation distance of the two paths' distributions (``device_tvd``).
    """
    steps = step_values(results)
    lines = ["Decisions and the faithful re-runs (the fast path's steps re-run on the faithful "
             "path: Aer with the device's noise model):", "",
             "| scene | arm | runs | decision = noiseless argmin [%] (steps) | re-run steps | "
             "same majority vote [%] | mean TVD fast-faithful |",
             "|---|---|---|---|---|---|---|"]
    for scene in exp.scenes:
        for arm in exp.arms:
            runs = results.select(exp.id, arm.label, scene)
            if not runs:
                lines.append(f"| {scene} | {arm.label} | 0 | no data | | | |")
                continue
            vals = [steps.get(r.run_id, {c: [] for c in STEP_COLUMNS}) for r in runs]
            rates = [float(np.mean(v["decision_is_argmin"])) for v in vals
                     if v["decision_is_argmin"]]
            n_steps = sum(len(v["decision_is_argmin"]) for v in vals)
            same = [x for v in vals for x in v["device_same_majority"]]
            tvd = [x for v in vals for x in v["device_tvd"]]
            checked = (f"{100 * np.mean(same):.0f}" if same else "")
            lines.append(f"| {scene} | {arm.label} | {len(runs)} | {_cell(rates)} ({n_steps}) "
                         f"| {len(same)} | {checked} | "
                         f"{f'{np.mean(tvd):.3f}' if tvd else ''} |")
    return lines
