"""Run records (``DIR/runs/<id>.json``, schema ``hqcnbv.run/1``): reading them back with a schema
check, so that a sweep never trusts a record that fails it.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.tasks import config_hash
from hqcnbv.foundation.limits import show_number
from hqcnbv.foundation.validation import check_int, check_mapping, check_real, check_str
from hqcnbv.loop.episode import Episode
from hqcnbv.loop.recordcheck import check_episode_record

__all__ = ["RUN_SCHEMA", "RecordRead", "check_record", "read_record"]

RUN_SCHEMA = "hqcnbv.run/1"


@dataclass(frozen=True)
class RecordRead:
    """What :func:`read_record` found.

    Attributes
    ----------
    record : dict, optional
        The record, if it passed the check.
    problem : ConfigError, optional
        Why the file is unusable (``source`` the file, ``field`` the field at fault);
        ``None`` if the record is good or the file is missing.
    """

    record: dict[str, Any] | None
    problem: ConfigError | None = None

    @property
    def missing(self) -> bool:
        """No file (the task has not run)."""
        return self.record is None and self.problem is None


def _bad(field: str, want: str, value: Any) -> ConfigError:
    return ConfigError(f"expected {want}, got {type(value).__name__} {show_number(value)}"
                       if value is not None else f"expected {want}, got null", field=field)


def _check_config(config: Mapping[str, Any], task_id: str) -> str:
    kind = config.get("kind")
    if kind not in ("episode", "bound"):
        raise _bad("config.kind", "'episode' or 'bound'", kind)
    check_str(config.get("scene"), "config.scene")
    check_str(config.get("planner"), "config.planner")
    check_mapping(config.get("options"), "config.options")
    if kind == "episode":
        check_int(config.get("seed_index"), "config.seed_index")
        check_int(config.get("max_views"), "config.max_views", minimum=1)
        seed = check_mapping(config.get("seed"), "config.seed")
        check_int(seed.get("entropy"), "config.seed.entropy")
        keys = seed.get("spawn_key")
        if not isinstance(keys, list):
            raise _bad("config.seed.spawn_key", "a list", keys)
        for i, k in enumerate(keys):
            check_int(k, f"config.seed.spawn_key[{i}]")
    if config_hash(config) != task_id:
        raise ConfigError(f"does not hash to the run id {task_id!r} (edited by hand?)",
                          field="config")
    return str(kind)


def _check_episode(episode: Any) -> None:
    ep = check_mapping(episode, "episode")
    views = ep.get("views")
    if not isinstance(views, list) or not views:
        raise _bad("episode.views", "a non-empty list of views", views)
    check_str(ep.get("terminated_by"), "episode.terminated_by")
    check_episode_record(ep, field="episode")
    try:
        Episode.from_dict(ep)
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"not an episode record ({type(exc).__name__}: {exc})",
                          field="episode") from None


def _check_bound(bound: Any) -> None:
    levels = check_mapping(bound, "bound").get("levels")
    if not isinstance(levels, list):
        raise _bad("bound.levels", "a list", levels)
    for i, item in enumerate(levels):
        lv = check_mapping(item, f"bound.levels[{i}]")
        check_real(lv.get("level"), f"bound.levels[{i}].level", low=0.0, high=1.0)
        for name in ("best_views", "lower_bound"):
            check_int(lv.get(name), f"bound.levels[{i}].{name}", allow_none=True)


def check_record(data: Any, task_id: str) -> dict[str, Any]:
    """``data`` as a run record of task ``task_id``, or :class:`ConfigError` naming the field.

    Parameters
    ----------
    data : Any
        The parsed JSON.
    task_id : str
        The run id the record must be of (its file's stem).

    Notes
    -----
    A sweep trusts a record only if it passes :func:`check_record`: a file that is missing, empty,
    truncated, not JSON, a directory, or valid JSON with bad content (``episode: null``, views as a
    string, a coverage of ``"abc"``, a missing field, a non-integer ``seed_index``, a config that
    does not hash to the run id) is *unreadable*. ``hqcnbv reproduce`` reruns such a task (never
    trusting its ``status``), and ``hqcnbv report`` counts it as not run and says which file and
    field is at fault.

    The record (schema ``hqcnbv.run/1``)::

        {"schema": "hqcnbv.run/1", "id": <hash of config>, "config": {...},
         "status": "ok" | "failed",
         "episode": <the Episode record that `hqcnbv run` writes> | null,
         "bound": <OracleBound.to_dict()> | null,       # kind "bound" only
         "error": {"type", "message", "traceback"} | null,
         "wall_time_s": <float>, "cpu_time_s": <float> (the worker's CPU time),
         "package_version": <str>}

    The check covers every field the report and the sweep read; other fields are free.
    """
    rec = check_mapping(data, "record")
    if rec.get("schema") != RUN_SCHEMA:
        raise ConfigError(f"expected {RUN_SCHEMA!r}, got {show_number(rec.get('schema'))}",
                          field="schema")
    if rec.get("id") != task_id:
        raise ConfigError(f"expected the run id {task_id!r}, got {show_number(rec.get('id'))}",
                          field="id")
    kind = _check_config(check_mapping(rec.get("config"), "config"), task_id)
    status = rec.get("status")
    if status not in ("ok", "failed"):
        raise _bad("status", "'ok' or 'failed'", status)
    check_real(rec.get("wall_time_s"), "wall_time_s", allow_none=True, low=0.0)
    check_real(rec.get("cpu_time_s"), "cpu_time_s", allow_none=True, low=0.0)
    if rec.get("package_version") is not None:
        check_str(rec.get("package_version"), "package_version")
    if status == "failed":
        if rec.get("error") is not None:
            check_mapping(rec.get("error"), "error")
    elif kind == "bound":
        _check_bound(rec.get("bound"))
    else:
        _check_episode(rec.get("episode"))
    return dict(rec)


def read_record(path: str | Path) -> RecordRead:
    """Read and check the run record at ``path`` (its stem is the run id).

    Never raises for a bad file: a missing file is :attr:`RecordRead.missing`; an empty,
    truncated, non-JSON, non-UTF-8 or directory entry, or a record failing
    :func:`check_record`, is a :attr:`RecordRead.problem`.
    """
    path = Path(path)
    src = str(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return RecordRead(None)
    except IsADirectoryError:
        return RecordRead(None, ConfigError("a directory, not a record file", source=src))
    except OSError as exc:
        return RecordRead(None, ConfigError(f"cannot read: {exc.strerror or exc}", source=src))
    if not raw.strip():
        return RecordRead(None, ConfigError("empty file", source=src))
    try:
        data = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        return RecordRead(None, ConfigError("not UTF-8 text", source=src))
    except json.JSONDecodeError as exc:
        return RecordRead(None, ConfigError(f"not valid JSON, truncated or garbage ({exc.msg}, "
                                            f"line {exc.lineno} column {exc.colno})",
                                            source=src))
    try:
        return RecordRead(check_record(data, path.stem))
    except ConfigError as exc:
        return RecordRead(None, ConfigError(exc.message, source=src, field=exc.field))
