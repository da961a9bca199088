"""A sweep that extends an earlier one: ``DIR/base.parquet``, the results table of an earlier
sweep, whose finished runs the sweep takes instead of running them again (``hqcnbv reproduce
--base FILE``), so that a suite grown by an experiment runs only the new tasks; runs are matched
by their configuration hash, which covers options, scene and seed but not the code, so a base is
sound only for runs whose planners behave as they did when it was made."""

from __future__ import annotations

import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.store import read_parquet, table_to_rows
from hqcnbv.experiments.tasks import TaskSpec
from hqcnbv.foundation.io import atomic_path

__all__ = ["BASE_PARQUET", "Base", "adopt_base", "load_base", "merge_rows"]

#: The earlier results table inside a sweep folder.
BASE_PARQUET = "base.parquet"


@dataclass(frozen=True)
class Base:
    """The finished runs of an earlier sweep, as a sweep that extends it reads them.

    Attributes
    ----------
    rows : Mapping of str to list of dict
        The results-table rows of every finished (``"ok"``) run, by run id.
    sessions : tuple of dict
        The earlier sweep's sessions.
    episodes : Mapping of str to dict
        Its stored sample episodes, by run id.
    """

    rows: Mapping[str, list[dict[str, Any]]] = field(default_factory=dict)
    sessions: tuple[dict[str, Any], ...] = ()
    episodes: Mapping[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def done(self) -> frozenset[str]:
        """The run ids the base finished."""
        return frozenset(self.rows)

    def rows_for(self, task: TaskSpec) -> list[dict[str, Any]]:
        """The base's rows of ``task`` with the memberships of the current suite (a run
        shared by an experiment the base did not have gains that membership)."""
        members = " ".join(f"{e}:{a}" for e, a in task.memberships)
        return [{**r, "memberships": members} for r in self.rows.get(task.id, ())]


def adopt_base(out_dir: str | Path, results_file: str | Path) -> Path:
    """Copy ``results_file`` (a ``results.parquet``) into ``out_dir`` as its base.

    Raises
    ------
    ConfigError
        The file is not a readable results table, or ``out_dir`` already extends a different
        one.
    """
    src = Path(results_file)
    read_parquet(src)  # a usable table, or the one-line error naming the file
    dest = Path(out_dir) / BASE_PARQUET
    if dest.exists():
        if dest.read_bytes() != src.read_bytes():
            raise ConfigError(f"{dest} holds another base table; use a new folder",
                              source="--base")
        return dest
    with atomic_path(dest) as tmp:
        shutil.copyfile(src, tmp)
    return dest


def load_base(out_dir: str | Path) -> Base:
    """The base of ``out_dir`` (empty without ``base.parquet``)."""
    path = Path(out_dir) / BASE_PARQUET
    if not path.exists():
        return Base()
    table, stored = read_parquet(path)
    rows: dict[str, list[dict[str, Any]]] = {}
    for r in table_to_rows(table):
        if r.get("status") == "ok":
            rows.setdefault(str(r["run_id"]), []).append(r)
    return Base(rows, tuple(stored.sessions), dict(stored.episodes))


def merge_rows(tasks: Sequence[TaskSpec], base: Base,
               own: Mapping[str, list[dict[str, Any]]]) -> list[dict[str, Any]]:
    """The rows of ``tasks`` in task order: a task's own rows (``own``, by run id) where it
    ran in this folder, else the base's."""
    out: list[dict[str, Any]] = []
    for t in tasks:
        out += own[t.id] if t.id in own else base.rows_for(t)
    return out
