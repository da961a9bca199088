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
    sampler: {seed: 0, startup_trials: 8}        # Optuna's TPE sampler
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
- A trial whose options the planner refuses is recorded as failed (Optuna's ``catch``).

Optuna is an optional dependency (``pip install 'hqcnbv[tune]'``), imported only here, by
:func:`run_tuning`.
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.scenes import GEN_PREFIX, MAP_PREFIX, resolve_scene, scene_label
from hqcnbv.experiments.splits import check_tuning_config
from hqcnbv.foundation.io import jsonable
from hqcnbv.foundation.validation import check_choice, check_int, check_real
from hqcnbv.foundation.yamlio import load_yaml_file
from hqcnbv.loop.explore import explore
from hqcnbv.planners import make_planner
from hqcnbv.planners.base import PLANNERS

__all__ = ["TuningConfig", "TuningResult", "load_tuning_config", "parse_tuning_config",
           "trial_options", "run_tuning"]

log = logging.getLogger(__name__)

_KEYS = {"study", "planner", "scenes", "seeds", "max_views", "objective", "fixed", "space",
         "sampler", "loop"}
_METRICS = ("views_to", "coverage")
_PARAM_KINDS = ("float", "int", "choice")


@dataclass(frozen=True)
class TuningConfig:
    """A parsed tuning configuration (see the module notes).

    Attributes
    ----------
    study : str
    planner : str
    scenes : tuple of str
        Scene references, file references made absolute.
    seeds : tuple of int
    max_views : int
    metric : str
        ``"views_to"`` or ``"coverage"``.
    level : float
        Coverage level of ``views_to``.
    views : int
        View count of ``coverage``.
    fixed : dict
        Planner options of every trial.
    space : dict
        Option name (dotted for nested) -> ``{"float"|"int"|"choice": ..., ...}``.
    sampler_seed, startup_trials : int
    clearance : float
    stall_views : int or None
    source : str or None
    """

    study: str
    planner: str
    scenes: tuple[str, ...]
    seeds: tuple[int, ...]
    max_views: int
    metric: str
    level: float
    views: int
    fixed: dict[str, Any] = field(default_factory=dict)
    space: dict[str, dict[str, Any]] = field(default_factory=dict)
    sampler_seed: int = 0
    startup_trials: int = 8
    clearance: float = 0.25
    stall_views: int | None = 10
    source: str | None = None

    @property
    def direction(self) -> str:
        """``"minimize"`` (views) or ``"maximize"`` (coverage)."""
        return "minimize" if self.metric == "views_to" else "maximize"

    def to_dict(self) -> dict[str, Any]:
        """Everything that defines the study's trials (not ``source``)."""
        d = {k: getattr(self, k) for k in ("study", "planner", "scenes", "seeds",
                                           "max_views", "metric", "level", "views", "fixed",
                                           "space", "sampler_seed", "startup_trials",
                                           "clearance", "stall_views")}
        # file references by name: the study may move with its files
        d["scenes"] = [s if s.startswith((GEN_PREFIX, MAP_PREFIX)) else Path(s).name
                       for s in self.scenes]
        return jsonable(d)  # type: ignore[no-any-return]

    def config_hash(self) -> str:
        """SHA-256 (16 hex digits) of :meth:`to_dict` as canonical JSON."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]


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

    def to_dict(self) -> dict[str, Any]:
        return jsonable(self.__dict__)  # type: ignore[no-any-return]


def _mapping(v: Any, src: str | None, fld: str) -> dict[str, Any]:
    if v is None:
        return {}
    if not isinstance(v, Mapping):
        raise ConfigError("expected a mapping", source=src, field=fld)
    return dict(v)


def _unknown(d: Mapping[str, Any], keys: set[str], src: str | None, fld: str) -> None:
    extra = sorted(set(map(str, d)) - keys)
    if extra:
        raise ConfigError(f"unknown key(s) {', '.join(extra)} (known: {', '.join(sorted(keys))})",
                          source=src, field=f"{fld}.{extra[0]}" if fld else extra[0])


def _param(name: str, spec: Any, src: str | None) -> dict[str, Any]:
    """Validate one search-space entry."""
    fld = f"space.{name}"
    spec = _mapping(spec, src, fld)
    kinds = [k for k in _PARAM_KINDS if k in spec]
    if len(kinds) != 1:
        raise ConfigError("needs exactly one of float: [lo, hi], int: [lo, hi], choice: [...]",
                          source=src, field=fld)
    kind = kinds[0]
    _unknown(spec, {kind, "log", "step"} if kind != "choice" else {kind}, src, fld)
    value = spec[kind]
    if kind == "choice":
        if not isinstance(value, list) or not value or not all(
                v is None or isinstance(v, bool | int | float | str) for v in value):
            raise ConfigError("expected a non-empty list of plain values", source=src,
                              field=f"{fld}.choice")
        return {"choice": list(value)}
    if not isinstance(value, list) or len(value) != 2:
        raise ConfigError("expected [low, high]", source=src, field=f"{fld}.{kind}")
    for i, v in enumerate(value):
        if kind == "int":
            check_int(v, f"{fld}.{kind}[{i}]", minimum=-(2**62), source=src)
        else:
            check_real(v, f"{fld}.{kind}[{i}]", source=src)
    lo, hi = value
    if not lo < hi:
        raise ConfigError(f"needs low < high, got {value!r}", source=src, field=f"{fld}.{kind}")
    log_scale = spec.get("log", False)
    if not isinstance(log_scale, bool):
        raise ConfigError("expected true or false", source=src, field=f"{fld}.log")
    if log_scale and lo <= 0:
        raise ConfigError("a log scale needs low > 0", source=src, field=f"{fld}.{kind}")
    out: dict[str, Any] = {kind: [lo, hi], "log": log_scale}
    if "step" in spec:
        if log_scale:
            raise ConfigError("step and log exclude each other", source=src, field=f"{fld}.step")
        step = spec["step"]
        if kind == "int":
            check_int(step, f"{fld}.step", minimum=1, source=src)
        else:
            check_real(step, f"{fld}.step", low=0.0, low_open=True, source=src)
        out["step"] = step
    return out


def _objective(d: Any, max_views: int, src: str | None) -> tuple[str, float, int]:
    obj = _mapping(d, src, "objective")
    metric = obj.get("metric", "views_to")
    check_choice(metric, "objective.metric", _METRICS, source=src)
    _unknown(obj, {"metric", "level"} if metric == "views_to" else {"metric", "views"}, src,
             "objective")
    level = obj.get("level", 0.9)
    check_real(level, "objective.level", low=0.0, low_open=True, high=1.0, source=src)
    views = obj.get("views", max_views)
    check_int(views, "objective.views", minimum=1, maximum=max_views, source=src)
    return str(metric), float(level), int(views)


def _scene_refs(raw: Any, base: Path | None) -> tuple[str, ...]:
    refs = []
    for ref in raw:
        if ref.startswith((GEN_PREFIX, MAP_PREFIX)):
            refs.append(ref)
            continue
        p = Path(ref)
        refs.append(str((base / p).resolve() if base is not None and not p.is_absolute()
                        else p))
    return tuple(refs)


def parse_tuning_config(data: Any, *, source: str | None = None,
                        base: Path | None = None) -> TuningConfig:
    """Check (:func:`check_tuning_config`) and parse a tuning configuration mapping.

    Raises
    ------
    ConfigError
        Naming ``source`` and the field at fault.
    """
    if base is None and source is not None:
        base = Path(source).parent
    check_tuning_config(data, source=source, base=base)
    _unknown(data, _KEYS, source, "")
    for key in ("planner", "scenes", "space"):
        if key not in data:
            raise ConfigError("missing", source=source, field=key)
    planner = data["planner"]
    if planner not in PLANNERS.names():
        raise ConfigError(f"unknown planner {planner!r} (one of {', '.join(PLANNERS.names())})",
                          source=source, field="planner")
    if not data["scenes"]:
        raise ConfigError("needs at least one scene", source=source, field="scenes")
    seeds = data.get("seeds", [0])
    if not isinstance(seeds, list) or not seeds:
        raise ConfigError("expected a non-empty list of seeds", source=source, field="seeds")
    for i, s in enumerate(seeds):
        check_int(s, f"seeds[{i}]", source=source)
    max_views = data.get("max_views", 30)
    check_int(max_views, "max_views", minimum=1, source=source)
    metric, level, views = _objective(data.get("objective"), max_views, source)
    space = _mapping(data["space"], source, "space")
    if not space:
        raise ConfigError("needs at least one option to search", source=source, field="space")
    sampler = _mapping(data.get("sampler"), source, "sampler")
    _unknown(sampler, {"seed", "startup_trials"}, source, "sampler")
    check_int(sampler.get("seed", 0), "sampler.seed", source=source)
    check_int(sampler.get("startup_trials", 8), "sampler.startup_trials", source=source)
    loop = _mapping(data.get("loop"), source, "loop")
    _unknown(loop, {"clearance", "stall_views"}, source, "loop")
    clearance = loop.get("clearance", 0.25)
    check_real(clearance, "loop.clearance", low=0.0, source=source)
    stall = loop.get("stall_views", 10)
    check_int(stall, "loop.stall_views", minimum=1, allow_none=True, source=source)
    study = data.get("study", Path(source).stem if source else "tuning")
    if not isinstance(study, str) or not study:
        raise ConfigError("expected a name", source=source, field="study")
    fixed = _mapping(data.get("fixed"), source, "fixed")
    config = TuningConfig(
        study, str(planner), _scene_refs(data["scenes"], base), tuple(int(s) for s in seeds),
        int(max_views), metric, level, views, fixed,
        {str(k): _param(str(k), v, source) for k, v in space.items()},
        int(sampler.get("seed", 0)), int(sampler.get("startup_trials", 8)), float(clearance),
        None if stall is None else int(stall), source)
    try:
        make_planner(config.planner, config.fixed)
    except ConfigError as exc:
        raise ConfigError(exc.one_line(), source=source, field="fixed") from None
    return config


def load_tuning_config(path: str | Path) -> TuningConfig:
    """Read, check and parse a tuning configuration file."""
    data = load_yaml_file(path)
    return parse_tuning_config(data, source=str(path))


def trial_options(fixed: Mapping[str, Any], params: Mapping[str, Any]) -> dict[str, Any]:
    """The planner options of a trial: ``fixed`` with ``params`` set, dotted names nested.

    Examples
    --------
    >>> trial_options({"weights": {"a": 1}}, {"weights.b": 2, "steps": 3})
    {'weights': {'a': 1, 'b': 2}, 'steps': 3}
    """
    out: dict[str, Any] = json.loads(json.dumps(jsonable(fixed)))
    for name, value in params.items():
        *path, leaf = name.split(".")
        node = out
        for key in path:
            node = node.setdefault(key, {})
            if not isinstance(node, dict):
                raise ConfigError(f"{key!r} is not a mapping of options", field=f"space.{name}")
        node[leaf] = value
    return out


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
        for seed in config.seeds:
            runs[f"{scene_label(ref) if ref.startswith((GEN_PREFIX, MAP_PREFIX)) else Path(ref).stem}"
                 f"/{seed}"] = _run_value(config, ref, options, seed)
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
    check_tuning_config({"scenes": [s for s in config.scenes]}, source=config.source)
    try:
        import optuna
    except ImportError:
        raise ConfigError("needs Optuna: pip install 'hqcnbv[tune]'", source="tune") from None
    path = Path(storage)
    path.parent.mkdir(parents=True, exist_ok=True)
    study = _open_study(optuna, config, path)
    before = len(study.trials)
    sampler = optuna.samplers.TPESampler(seed=config.sampler_seed + before,
                                         n_startup_trials=config.startup_trials)
    study.sampler = sampler
    if trials:
        study.optimize(lambda t: _evaluate(config, t), n_trials=trials, catch=(ConfigError,))
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    best = study.best_trial if complete else None
    return TuningResult(config.study, str(path), config.direction, len(study.trials),
                        len(study.trials) - before, len(complete),
                        None if best is None else float(best.value),
                        {} if best is None else dict(best.params),
                        None if best is None else int(best.number))


def _unused(_: Sequence[str]) -> None:  # pragma: no cover
    return None
