"""The sweep directory that ``hqcnbv reproduce --out DIR`` writes, and reading it back:
``suite.json`` (the suite configuration), ``tasks.json`` (the task list of the last sweep),
``sweep.json`` (the sweep sessions), ``runs/<id>.json`` (one record per run,
:mod:`hqcnbv.experiments.records`) and, rebuilt from them, ``results.csv``, ``claims.json`` and
``REPORT.md`` with its PNG figures (:mod:`hqcnbv.experiments.report`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec
from hqcnbv.foundation.io import write_json_atomic
from hqcnbv.foundation.readers import read_json_file
from hqcnbv.foundation.validation import check_int

__all__ = [
    "save_suite",
    "load_suite",
    "save_tasks",
    "load_tasks",
    "append_session",
    "load_sessions",
]


def save_suite(out_dir: str | Path, suite: SuiteConfig) -> None:
    """Write ``DIR/suite.json``."""
    write_json_atomic(Path(out_dir) / "suite.json", suite.to_dict())


def load_suite(out_dir: str | Path) -> SuiteConfig:
    """Read ``DIR/suite.json``."""
    path = Path(out_dir) / "suite.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError:
        raise ConfigError("not a reproduction directory (no suite.json; run `hqcnbv "
                          "reproduce --out DIR` first)", source=str(path)) from None
    except ValueError as exc:
        raise ConfigError(f"malformed JSON ({exc})", source=str(path)) from None
    return SuiteConfig.from_dict(data)


def save_tasks(out_dir: str | Path, tasks: Sequence[TaskSpec]) -> None:
    """Write ``DIR/tasks.json`` (the report uses exactly these tasks)."""
    write_json_atomic(Path(out_dir) / "tasks.json",
                      [{"id": t.id, "config": dict(t.config),
                        "memberships": [list(m) for m in t.memberships]} for t in tasks])


def load_tasks(out_dir: str | Path) -> list[TaskSpec] | None:
    """Read ``DIR/tasks.json``; ``None`` if absent."""
    path = Path(out_dir) / "tasks.json"
    if not path.exists():
        return None
    data = read_json_file(path)
    if not isinstance(data, list):
        raise ConfigError("malformed task list (expected a JSON list)", source=str(path))
    return [task_from_json(d, source=str(path), field=f"[{i}]") for i, d in enumerate(data)]


def task_from_json(d: Any, *, source: str, field: str) -> TaskSpec:
    """A :class:`TaskSpec` from its JSON form (``tasks.json``, a results table's metadata),
    its id, config, seed index and memberships checked, or :class:`ConfigError` naming
    ``source`` and ``field``."""
    if not isinstance(d, dict) or not isinstance(d.get("config"), dict):
        raise ConfigError("malformed task (expected a mapping with a config mapping)",
                          source=source, field=field)
    check_int(d["config"].get("seed_index", 0), f"{field}.config.seed_index", source=source)
    try:
        return TaskSpec(str(d["id"]), dict(d["config"]),
                        tuple((str(e), str(a)) for e, a in d["memberships"]))
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"malformed task ({exc!r})", source=source, field=field) from None


def append_session(out_dir: str | Path, session: Mapping[str, Any]) -> None:
    """Append one sweep session to ``DIR/sweep.json``."""
    sessions = load_sessions(out_dir)
    sessions.append(dict(session))
    write_json_atomic(Path(out_dir) / "sweep.json", {"sessions": sessions})


def load_sessions(out_dir: str | Path) -> list[dict[str, Any]]:
    """The sweep sessions in ``DIR/sweep.json`` (none if it is absent or unreadable)."""
    try:
        data = json.loads((Path(out_dir) / "sweep.json").read_text(encoding="utf-8"))
        return [dict(s) for s in data["sessions"]]
    except (OSError, ValueError, KeyError, TypeError):
        return []
