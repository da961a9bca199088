"""Tuning studies: Optuna trials over a tuning configuration, stored and resumable (see
:mod:`hqcnbv.experiments.tuning`)."""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.scenes import GEN_PREFIX, MAP_PREFIX, resolve_scene, scene_label
from hqcnbv.experiments.splits import check_tuning_config
from hqcnbv.experiments.tuning.config import TuningConfig, default_params, trial_options
from hqcnbv.foundation.io import jsonable
from hqcnbv.foundation.validation import check_int
from hqcnbv.loop.explore import explore
from hqcnbv.planners import make_planner

__all__ = ["TuningResult", "run_tuning"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TuningResult:
    """What :func:`run_tuning` did.

    Attributes
    ----------
    study : str
    storage : str
        The SQLite file.
    direction : str
    n_trials : int
        Trials in the study now (every state).
    n_new : int
        Trials this call ran.
    n_complete : int
        Completed trials in the study.
    best_value : float or None
    best_params : dict
    best_trial : int or None
        Number of the best trial.
    reference_value : float or None
        The value of trial 0 with ``sampler.defaults_first`` (the planner's own values), if
        complete.
    """

    study: str
    storage: str
    direction: str
    n_trials: int
    n_new: int
    n_complete: int
    best_value: float | None
    best_params: dict[str, Any]
    best_trial: int | None
    reference_value: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return jsonable(self.__dict__)  # type: ignore[no-any-return]


def _suggest(trial: Any, name: str, spec: Mapping[str, Any]) -> Any:
    if "choice" in spec:
        return trial.suggest_categorical(name, spec["choice"])
    if "int" in spec:
        lo, hi = spec["int"]
        return trial.suggest_int(name, lo, hi, step=spec.get("step", 1), log=spec["log"])
    lo, hi = spec["float"]
    return trial.suggest_float(name, lo, hi, step=spec.get("step"), log=spec["log"])


def _run_value(config: TuningConfig, ref: str, options: Mapping[str, Any], seed: int) -> float:
    """The objective's value of one run."""
    scene = resolve_scene(ref)
    planner = make_planner(config.planner, options)
    if config.metric == "views_to":
        ep = explore(scene, planner, coverage_target=config.level, max_views=config.max_views,
                     seed=seed, clearance=config.clearance, stall_views=config.stall_views)
        n = ep.views_to(config.level)
        return float(config.max_views + 1 if n is None else n)
    ep = explore(scene, planner, coverage_target=1.0, max_views=config.views, seed=seed,
                 clearance=config.clearance, stall_views=config.stall_views)
    return float(ep.coverage_after(config.views))


def _evaluate(config: TuningConfig, trial: Any) -> float:
    params = {name: _suggest(trial, name, spec) for name, spec in config.space.items()}
    options = trial_options(config.fixed, params)
    make_planner(config.planner, options)  # a refused option fails the trial here
    runs: dict[str, float] = {}
    for ref in config.scenes:
        label = scene_label(ref) if ref.startswith((GEN_PREFIX, MAP_PREFIX)) else Path(ref).stem
        for seed in config.seeds:
            runs[f"{label}/{seed}"] = _run_value(config, ref, options, seed)
    trial.set_user_attr("runs", runs)
    value = float(np.mean(list(runs.values())))
    log.info("trial %d: %s = %.4g with %s", trial.number, config.metric, value, params)
    return value


def _open_study(optuna: Any, config: TuningConfig, storage_path: Path) -> Any:
    storage = optuna.storages.RDBStorage(url=f"sqlite:///{storage_path.resolve()}")
    study = optuna.create_study(study_name=config.study, storage=storage,
                                direction=config.direction, load_if_exists=True)
    want = config.config_hash()
    have = study.user_attrs.get("config_hash")
    if have is None and not study.trials:
        study.set_user_attr("config_hash", want)
        study.set_user_attr("config", config.to_dict())
    elif have != want:
        raise ConfigError(f"holds the study {config.study!r} made from another configuration "
                          f"(hash {have} here, {want} now); give another --study file or "
                          f"study name", source=str(storage_path), field="--study")
    if study.direction.name.lower() != config.direction:  # pragma: no cover - in the hash
        raise ConfigError("the study optimises the other way", source=str(storage_path))
    return study


def run_tuning(config: TuningConfig, storage: str | Path, *, trials: int) -> TuningResult:
    """Run ``trials`` more trials of ``config``'s study in the SQLite file ``storage``.

    Parameters
    ----------
    config : TuningConfig
        Checked by :func:`check_tuning_config` again here (its scenes).
    storage : str or Path
        The SQLite file of the study (created if missing; its folder too).
    trials : int
        Trials to add (0: only report the study).

    Raises
    ------
    ConfigError
        An evaluation-only scene, a study of another configuration in ``storage``, or Optuna
        missing.
    """
    check_int(trials, "trials", minimum=0)
    check_tuning_config({"scenes": list(config.scenes)}, source=config.source)
    try:
        import optuna
    except ImportError:
        raise ConfigError("needs Optuna: pip install 'hqcnbv[tune]'", source="tune") from None
    path = Path(storage)
    path.parent.mkdir(parents=True, exist_ok=True)
    study = _open_study(optuna, config, path)
    before = len(study.trials)
    if config.defaults_first and before == 0:
        study.enqueue_trial(default_params(config))
    sampler = optuna.samplers.TPESampler(seed=config.sampler_seed + before,
                                         n_startup_trials=config.startup_trials)
    study.sampler = sampler
    if trials:
        study.optimize(lambda t: _evaluate(config, t), n_trials=trials, catch=(ConfigError,))
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    best = study.best_trial if complete else None
    first = study.trials[0] if study.trials else None
    reference = (float(first.value) if config.defaults_first and first is not None
                 and first.state == optuna.trial.TrialState.COMPLETE else None)
    return TuningResult(config.study, str(path), config.direction, len(study.trials),
                        len(study.trials) - before, len(complete),
                        None if best is None else float(best.value),
                        {} if best is None else dict(best.params),
                        None if best is None else int(best.number), reference)
