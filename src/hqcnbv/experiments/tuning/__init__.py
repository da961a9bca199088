"""Planner tuning with Optuna (an optional dependency, ``pip install 'hqcnbv[tune]'``, imported
only by :func:`~hqcnbv.experiments.tuning.study.run_tuning`) on the tuning scenes only, in a
stored, resumable study of a :class:`~hqcnbv.experiments.tuning.config.TuningConfig`.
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
