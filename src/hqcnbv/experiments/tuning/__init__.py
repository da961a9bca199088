"""Planner tuning with Optuna on the tuning scenes only, in a stored, resumable study.

A tuning configuration (YAML, read with :func:`hqcnbv.foundation.yamlio.load_yaml_file`) names
the planner, the scenes, the seeds, the objective and the search space; it is checked by
:func:`hqcnbv.experiments.splits.check_tuning_config` before anything else happens. Example
(``benchmarks/tuning/greedy.yaml``)::

    study: greedy                 # the study's name in the storage (default: the file's stem)
    planner: greedy
    scenes: [../tuning_scenes/T1.yaml, gen:rooms:0, gen:maze:0:12x12]
    seeds: [0, 1]                 # planner seeds, each scene
    max_views: 30
    objective: {metric: views_to, level: 0.9}   # or {metric: coverage, views: 20}
    fixed: {n_headings: 16}       # planner options of every trial
    space:                        # the options searched; dotted names reach nested options
      distance_weight: {float: [0.05, 5.0], log: true}
      n_candidates: {int: [16, 96], step: 16}
      utility: {choice: [difference, exponential]}
    sampler: {seed: 0, startup_trials: 8, defaults_first: true}  # Optuna's TPE sampler
    loop: {clearance: 0.25, stall_views: 10}

Notes
-----
- *Objective.* ``views_to``: the mean over scenes and seeds of the views needed to reach
  ``level`` coverage, a run that never does counting ``max_views + 1`` (minimised; the loop
  stops at ``level``). ``coverage``: the mean coverage after ``views`` views (maximised).
  Each trial stores the value of every run as the user attribute ``runs``.
- *Storage.* An Optuna RDB storage in an SQLite file. Running again with the same file and
  configuration continues the study: ``N`` more trials. The configuration's hash is stored
  with the study, and a study made from another configuration is refused.
- *Determinism.* The runs are deterministic; the TPE sampler is seeded with
  ``sampler.seed`` plus the number of trials already in the study, so a resumed study does
  not replay the random start-up suggestions of the first run.
- *Reference.* With ``sampler.defaults_first``, a new study's first trial is the planner's
  own values of the searched options (its defaults, or ``fixed``), so the study shows what
  tuning gained.
- A trial whose options the planner refuses is recorded as failed (Optuna's ``catch``).

Optuna is an optional dependency (``pip install 'hqcnbv[tune]'``), imported only by
:func:`~hqcnbv.experiments.tuning.study.run_tuning`. The configuration is in
:mod:`~hqcnbv.experiments.tuning.config`, the study in :mod:`~hqcnbv.experiments.tuning.study`.
"""

from __future__ import annotations

from hqcnbv.experiments.tuning.config import (
    TuningConfig,
    default_params,
    load_tuning_config,
    parse_tuning_config,
    trial_options,
)
from hqcnbv.experiments.tuning.study import TuningResult, run_tuning

__all__ = ["TuningConfig", "TuningResult", "load_tuning_config", "parse_tuning_config",
           "trial_options", "run_tuning", "default_params"]
