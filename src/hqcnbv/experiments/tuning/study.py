"""Tuning studies: Optuna trials over a tuning configuration, stored and resumable (see
:mod:`hqcnbv.experiments.tuning`)."""

from __future__ import annotations

import contextlib
import logging
import sqlite3
import urllib.parse
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.scenes import GEN_PREFIX, MAP_PREFIX, resolve_scene, scene_label
from hqcnbv.experiments.splits import check_tuning_config
from hqcnbv.experiments.tuning.config import TuningConfig, default_params, trial_options
from hqcnbv.foundation.io import check_output_file, jsonable
from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.locks import folder_lock
from hqcnbv.foundation.readers import check_input_file
from hqcnbv.foundation.validation import check_int
from hqcnbv.loop.explore import explore
from hqcnbv.planners import make_planner
from hqcnbv.world.scene import Scene

__all__ = ["TuningResult", "run_tuning", "check_trials"]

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


def _run_value(config: TuningConfig, scene: Scene, options: Mapping[str, Any],
               seed: int) -> float:
    """The objective's value of one run."""
    planner = make_planner(config.planner, options)
    if config.metric == "views_to":
        ep = explore(scene, planner, coverage_target=config.level, max_views=config.max_views,
                     seed=seed, clearance=config.clearance, stall_views=config.stall_views)
        n = ep.views_to(config.level)
        return float(config.max_views + 1 if n is None else n)
    ep = explore(scene, planner, coverage_target=1.0, max_views=config.views, seed=seed,
                 clearance=config.clearance, stall_views=config.stall_views)
    return float(ep.coverage_after(config.views))


def _space_points(config: TuningConfig) -> list[dict[str, Any]]:
    """The search space's corners, one option at a time: every choice, and both ends of
    every range (the other options at their planner's values)."""
    points = []
    for name, spec in config.space.items():
        values = spec["choice"] if "choice" in spec else spec.get("int", spec.get("float"))
        points += [{name: v} for v in values or ()]
    return points


def check_trials(config: TuningConfig) -> dict[str, Scene]:
    """Build what every trial needs before the study starts: each scene (loaded or generated
    once, within the limits), the loop's budget, and the planner at every corner of the
    search space; a trial can then fail only on a combination of options.

    Returns
    -------
    dict of str to Scene
        The scenes by reference.

    Raises
    ------
    ConfigError
        Naming the configuration file and the field (``scenes[i]``, ``max_views``,
        ``space.<option>``).
    """
    src = config.source
    check_count(config.max_views, "max_views", minimum=1, limit="max_views")
    scenes: dict[str, Scene] = {}
    for i, ref in enumerate(config.scenes):
        try:
            scenes[ref] = resolve_scene(ref)
        except ConfigError as exc:
            raise ConfigError(exc.one_line(), source=src, field=f"scenes[{i}]") from None
    for point in _space_points(config):
        (name, value), = point.items()
        try:
            make_planner(config.planner, trial_options(config.fixed, point))
        except ConfigError as exc:
            raise ConfigError(f"the planner refuses {value!r}: {exc.one_line()}", source=src,
                              field=f"space.{name}") from None
    return scenes


def _evaluate(config: TuningConfig, trial: Any, scenes: Mapping[str, Scene]) -> float:
    params = {name: _suggest(trial, name, spec) for name, spec in config.space.items()}
    options = trial_options(config.fixed, params)
    make_planner(config.planner, options)  # a refused option fails the trial here
    runs: dict[str, float] = {}
    for ref in config.scenes:
        label = scene_label(ref) if ref.startswith((GEN_PREFIX, MAP_PREFIX)) else Path(ref).stem
        for seed in config.seeds:
            runs[f"{label}/{seed}"] = _run_value(config, scenes[ref], options, seed)
    trial.set_user_attr("runs", runs)
    value = float(np.mean(list(runs.values())))
    log.info("trial %d: %s = %.4g with %s", trial.number, config.metric, value, params)
    return value


_SQLITE_MAGIC = b"SQLite format 3\x00"


def _check_study_file(path: Path) -> None:
    """``--study``: a file that can be created, or an SQLite file that is empty or an Optuna
    study (never another program's database, which Optuna would add its tables to)."""
    check_output_file(path, flag="--study")
    if not path.exists():
        return
    check_input_file(path, field="--study")
    with open(path, "rb") as fh:
        head = fh.read(len(_SQLITE_MAGIC))
    if not head:
        return  # an empty file: a new database
    if head != _SQLITE_MAGIC:
        raise ConfigError("not an SQLite file (give an Optuna study file, or a new name)",
                          source=str(path), field="--study")
    uri = "file:" + urllib.parse.quote(str(path.resolve())) + "?mode=ro"
    try:
        with contextlib.closing(sqlite3.connect(uri, uri=True)) as db:
            tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master "
                                               "WHERE type = 'table'")}
    except sqlite3.Error as exc:
        raise ConfigError(f"cannot read the SQLite file ({exc})", source=str(path),
                          field="--study") from None
    if tables and "studies" not in tables:
        shown = ", ".join(sorted(tables)[:5])
        raise ConfigError(f"an SQLite file of another program (tables {shown}), not an "
                          "Optuna study", source=str(path), field="--study")


@contextlib.contextmanager
def _storage_errors(path: Path) -> Iterator[None]:
    """The errors of Optuna's storage (SQLAlchemy, SQLite, the file system) as one
    :class:`ConfigError` naming the study file."""
    from optuna.exceptions import OptunaError
    from sqlalchemy.exc import SQLAlchemyError

    try:
        yield
    except (SQLAlchemyError, OptunaError, sqlite3.Error, OSError) as exc:
        orig = getattr(exc, "orig", None) or exc
        text = str(orig).strip().splitlines()[0] if str(orig).strip() else type(orig).__name__
        raise ConfigError(f"cannot use the study file ({text})", source=str(path),
                          field="--study") from None


def _study_url(path: Path) -> str:
    """The SQLAlchemy URL of the SQLite file ``path``, its name escaped (``x?mode=ro.db`` is
    a file name, not a query)."""
    from sqlalchemy.engine import URL

    return str(URL.create("sqlite", database=str(path.resolve())).render_as_string(
        hide_password=False))


def _open_study(optuna: Any, config: TuningConfig, storage_path: Path) -> Any:
    _check_study_file(storage_path)
    storage_path.parent.mkdir(parents=True, exist_ok=True)
    # one creator at a time: two tuners starting one new study would race on its tables
    with folder_lock(storage_path.parent, wait=True, marker=False), \
            _storage_errors(storage_path):
        storage = optuna.storages.RDBStorage(url=_study_url(storage_path))
        study = optuna.create_study(study_name=config.study, storage=storage,
                                    direction=config.direction, load_if_exists=True)
        return _check_study(study, config, storage_path)


def _check_study(study: Any, config: TuningConfig, storage_path: Path) -> Any:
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
    """
    check_int(trials, "trials", minimum=0)
    check_tuning_config({"scenes": list(config.scenes)}, source=config.source)
    try:
        import optuna
    except ImportError:
        raise ConfigError("needs Optuna: pip install 'hqcnbv[tune]'", source="tune") from None
    path = Path(storage)
    scenes = check_trials(config)
    study = _open_study(optuna, config, path)
    before = len(study.trials)
    if config.defaults_first and before == 0:
        study.enqueue_trial(default_params(config))
    sampler = optuna.samplers.TPESampler(seed=config.sampler_seed + before,
                                         n_startup_trials=config.startup_trials)
    study.sampler = sampler
    if trials:
        with _storage_errors(path):
            study.optimize(lambda t: _evaluate(config, t, scenes), n_trials=trials,
                           catch=(ConfigError,))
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
