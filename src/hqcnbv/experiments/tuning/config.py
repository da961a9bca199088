"""Tuning configurations: the YAML file of a study, checked and parsed (see
:mod:`hqcnbv.experiments.tuning`)."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.scenes import GEN_PREFIX, MAP_PREFIX
from hqcnbv.experiments.splits import check_tuning_config
from hqcnbv.foundation.io import jsonable
from hqcnbv.foundation.validation import check_bool, check_choice, check_int, check_real
from hqcnbv.foundation.yamlio import load_yaml_file
from hqcnbv.planners import make_planner
from hqcnbv.planners.base import PLANNERS

__all__ = ["TuningConfig", "load_tuning_config", "parse_tuning_config", "trial_options",
           "default_params"]

_KEYS = {"study", "planner", "scenes", "seeds", "max_views", "objective", "fixed", "space",
         "sampler", "loop"}
_METRICS = ("views_to", "coverage")
_PARAM_KINDS = ("float", "int", "choice")


@dataclass(frozen=True)
class TuningConfig:
    """A parsed tuning configuration.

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
    defaults_first : bool
        A new study's first trial tries the planner's defaults of the searched options.
    clearance : float
    stall_views : int or None
    source : str or None

    Notes
    -----
    A configuration (YAML, read with :func:`hqcnbv.foundation.yamlio.load_yaml_file`) names
    the planner, the scenes, the seeds, the objective and the search space; it is checked by
    :func:`hqcnbv.experiments.splits.check_tuning_config` before anything else happens.
    Example (``benchmarks/tuning/greedy.yaml``)::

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
    defaults_first: bool = False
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
                                           "defaults_first", "clearance", "stall_views")}
        # file references by name: the study may move with its files
        d["scenes"] = [s if s.startswith((GEN_PREFIX, MAP_PREFIX)) else Path(s).name
                       for s in self.scenes]
        return jsonable(d)  # type: ignore[no-any-return]

    def config_hash(self) -> str:
        """SHA-256 (16 hex digits) of :meth:`to_dict` as canonical JSON."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]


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
    _unknown(sampler, {"seed", "startup_trials", "defaults_first"}, source, "sampler")
    check_int(sampler.get("seed", 0), "sampler.seed", source=source)
    check_int(sampler.get("startup_trials", 8), "sampler.startup_trials", source=source)
    check_bool(sampler.get("defaults_first", False), "sampler.defaults_first", source=source)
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
        int(sampler.get("seed", 0)), int(sampler.get("startup_trials", 8)),
        bool(sampler.get("defaults_first", False)), float(clearance),
        None if stall is None else int(stall), source)
    try:
        make_planner(config.planner, config.fixed)
    except ConfigError as exc:
        raise ConfigError(exc.one_line(), source=source, field="fixed") from None
    if config.defaults_first:
        default_params(config)
    return config


def default_params(config: TuningConfig) -> dict[str, Any]:
    """The planner's values (``fixed`` over its defaults) of the searched options.

    Raises
    ------
    ConfigError
        A default that lies outside its search range.
    """
    options = make_planner(config.planner, config.fixed).options.to_dict()
    out: dict[str, Any] = {}
    for name, spec in config.space.items():
        value: Any = options
        for key in name.split("."):
            if not isinstance(value, Mapping) or key not in value:
                raise ConfigError(f"the planner {config.planner!r} has no option {name!r}",
                                  source=config.source, field=f"space.{name}")
            value = value[key]
        lo, hi = spec.get("float", spec.get("int", [None, None]))
        inside = value in spec["choice"] if "choice" in spec else (
            isinstance(value, int | float) and lo <= value <= hi)
        if not inside:
            raise ConfigError(f"the default {value!r} is outside the search space (with "
                              f"sampler.defaults_first)", source=config.source,
                              field=f"space.{name}")
        out[name] = value
    return out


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
