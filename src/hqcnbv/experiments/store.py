"""``results.parquet``: the results table, typed and compressed, with what a report needs.

The table holds the rows of :mod:`hqcnbv.experiments.rows` with typed columns
(:data:`~hqcnbv.experiments.rows.COLUMN_KINDS`; strings dictionary-encoded, zstd
compression). Its schema metadata (key ``hqcnbv``, zlib-compressed JSON, base64) holds the
suite, the task list, the sweep sessions and the few episodes the sample panels draw, so that
``hqcnbv report --results FILE`` rebuilds the report and its figures from this file alone.

pyarrow is a dependency of the package (the reproduction writes this file on every run); it
is imported only when a table is built or read.
"""

from __future__ import annotations

import base64
import json
import math
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.rows import COLUMN_KINDS, OPTIONAL_COLUMNS, TABLE_COLUMNS
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec
from hqcnbv.foundation.io import atomic_path

__all__ = [
    "STORE_SCHEMA",
    "Stored",
    "arrow",
    "rows_to_table",
    "table_to_rows",
    "write_parquet",
    "read_parquet",
]

#: Version tag of the metadata layout.
STORE_SCHEMA = "hqcnbv.results/1"
_META_KEY = b"hqcnbv"


def arrow() -> Any:
    """The ``pyarrow`` module, with a clear error if it is missing."""
    try:
        import pyarrow
        import pyarrow.parquet  # noqa: F401 - registers pyarrow.parquet
    except ImportError:
        raise ConfigError("pyarrow is needed for results.parquet (a dependency of hqcnbv; "
                          "install it with `pip install pyarrow`)",
                          source="results.parquet") from None
    return pyarrow


def _types(pa: Any) -> dict[str, Any]:
    return {"str": pa.string(), "int": pa.int64(), "float": pa.float64(), "bool": pa.bool_(),
            "floats": pa.list_(pa.float64())}


def _parse(kind: str, v: Any) -> Any:
    if kind == "floats":
        return None if v is None else [float(x) for x in v]
    if v is None or v == "":
        return None if kind != "str" else ""
    if kind == "int":
        return int(v)
    if kind == "float":
        f = float(v)
        return f if math.isfinite(f) else None
    if kind == "bool":
        return v in ("1", "True", "true", True, 1)
    return str(v)


def rows_to_table(rows: Sequence[Mapping[str, Any]]) -> Any:
    """A pyarrow Table of rows of :func:`~hqcnbv.experiments.rows.results_rows` (or of
    ``results.csv``): one typed column per :data:`~hqcnbv.experiments.rows.TABLE_COLUMNS`."""
    pa = arrow()
    types = _types(pa)
    arrays = []
    for col in TABLE_COLUMNS:
        kind = COLUMN_KINDS[col]
        arr = pa.array([_parse(kind, r.get(col)) for r in rows], type=types[kind])
        arrays.append(arr.dictionary_encode() if kind == "str" else arr)
    return pa.Table.from_arrays(arrays, names=list(TABLE_COLUMNS))


def _text(kind: str, v: Any) -> Any:
    if kind == "floats":
        return v
    if v is None:
        return ""
    if kind == "float":
        return repr(float(v))
    if kind == "bool":
        return "1" if v else "0"
    return str(v)


def table_to_rows(table: Any) -> list[dict[str, Any]]:
    """The rows of a table, as text (the inverse of :func:`rows_to_table`)."""
    cols = {c: table.column(c).to_pylist() for c in TABLE_COLUMNS if c in table.column_names}
    n = table.num_rows
    return [{c: _text(COLUMN_KINDS[c], cols[c][i]) for c in cols} for i in range(n)]


@dataclass(frozen=True)
class Stored:
    """What ``results.parquet`` holds besides the table.

    Attributes
    ----------
    suite : SuiteConfig
        The suite of the sweep.
    tasks : tuple of TaskSpec
        Its tasks (those without rows were not run or not finished).
    sessions : tuple of dict
        The sweep sessions (``sweep.json``).
    episodes : Mapping of str to dict
        The episodes of the sample panels, by run id (no diagnostics).
    """

    suite: SuiteConfig
    tasks: tuple[TaskSpec, ...]
    sessions: tuple[dict[str, Any], ...] = ()
    episodes: Mapping[str, dict[str, Any]] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"schema": STORE_SCHEMA, "suite": self.suite.to_dict(),
                "tasks": [{"id": t.id, "config": dict(t.config),
                           "memberships": [list(m) for m in t.memberships]} for t in self.tasks],
                "sessions": list(self.sessions), "episodes": dict(self.episodes)}

    @classmethod
    def from_json(cls, d: Mapping[str, Any], source: str) -> Stored:
        if d.get("schema") != STORE_SCHEMA:
            raise ConfigError(f"unknown results schema {d.get('schema')!r} (expected "
                              f"{STORE_SCHEMA!r})", source=source)
        try:
            tasks = tuple(TaskSpec(str(t["id"]), dict(t["config"]),
                                   tuple((str(e), str(a)) for e, a in t["memberships"]))
                          for t in d["tasks"])
            return cls(SuiteConfig.from_dict(d["suite"]), tasks,
                       tuple(dict(s) for s in d.get("sessions") or ()),
                       {str(k): dict(v) for k, v in (d.get("episodes") or {}).items()})
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"malformed metadata ({exc!r})", source=source) from None


def write_parquet(path: str | Path, table: Any, stored: Stored) -> Path:
    """Write ``table`` with ``stored`` as metadata, zstd-compressed, atomically."""
    pa = arrow()
    meta = base64.b64encode(zlib.compress(json.dumps(stored.to_json(), sort_keys=True,
                                                     separators=(",", ":")).encode(), 9))
    table = table.replace_schema_metadata({_META_KEY: meta})
    path = Path(path)
    with atomic_path(path) as tmp:
        pa.parquet.write_table(table, tmp, compression="zstd", compression_level=9,
                               use_dictionary=True)
    return path


def read_parquet(path: str | Path) -> tuple[Any, Stored]:
    """The table and the metadata of ``results.parquet``.

    Raises
    ------
    ConfigError
        The file is missing, not Parquet, or has no hqcnbv metadata.
    """
    pa = arrow()
    src = str(path)
    try:
        # ParquetFile, not read_table: the dataset layer would import pandas for nothing
        with pa.parquet.ParquetFile(path) as fh:
            table = fh.read()
    except (OSError, pa.ArrowException) as exc:
        raise ConfigError(f"cannot read a results table ({exc})", source=src) from None
    raw = (table.schema.metadata or {}).get(_META_KEY)
    if raw is None:
        raise ConfigError("not an hqcnbv results table (no 'hqcnbv' metadata)", source=src)
    try:
        meta = json.loads(zlib.decompress(base64.b64decode(raw)))
    except (ValueError, zlib.error) as exc:
        raise ConfigError(f"malformed metadata ({exc})", source=src) from None
    missing = [c for c in TABLE_COLUMNS
               if c not in table.column_names and c not in OPTIONAL_COLUMNS]
    if missing:
        raise ConfigError(f"missing column(s) {', '.join(missing)}", source=src)
    return table.replace_schema_metadata(None), Stored.from_json(meta, src)
