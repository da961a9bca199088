"""``results.parquet``: the results table, typed and compressed, with what a report needs, so
that ``hqcnbv report --results FILE`` rebuilds the report and its figures from this file alone
(pyarrow, a dependency of the package, is imported only when a table is built or read).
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
from hqcnbv.experiments.directory import task_from_json
from hqcnbv.experiments.rows import COLUMN_KINDS, OPTIONAL_COLUMNS, TABLE_COLUMNS
from hqcnbv.experiments.tasks import SuiteConfig, TaskSpec
from hqcnbv.foundation.io import atomic_path
from hqcnbv.foundation.limits import Limits, active_limits
from hqcnbv.foundation.readers import check_input_file, inflate, parse_json
from hqcnbv.loop.recordcheck import check_episode_record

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
        for run_id, episode in (d.get("episodes") or {}).items():
            check_episode_record(episode, source=source, field=f"hqcnbv.episodes.{run_id}")
        try:
            tasks = tuple(task_from_json(t, source=source, field=f"hqcnbv.tasks[{i}]")
                          for i, t in enumerate(d["tasks"]))
            return cls(SuiteConfig.from_dict(d["suite"]), tasks,
                       tuple(dict(s) for s in d.get("sessions") or ()),
                       {str(k): dict(v) for k, v in (d.get("episodes") or {}).items()})
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"malformed metadata ({exc!r})", source=source) from None


def write_parquet(path: str | Path, table: Any, stored: Stored) -> Path:
    """Write ``table`` with ``stored`` as metadata, zstd-compressed, atomically.

    Notes
    -----
    The table holds the rows of :mod:`hqcnbv.experiments.rows` with typed columns
    (:data:`~hqcnbv.experiments.rows.COLUMN_KINDS`; strings dictionary-encoded, zstd
    compression). Its schema metadata (key ``hqcnbv``, zlib-compressed JSON, base64) holds the
    suite, the task list, the sweep sessions and the few episodes the sample panels draw.
    """
    pa = arrow()
    meta = base64.b64encode(zlib.compress(json.dumps(stored.to_json(), sort_keys=True,
                                                     separators=(",", ":")).encode(), 9))
    table = table.replace_schema_metadata({_META_KEY: meta})
    path = Path(path)
    with atomic_path(path) as tmp:
        pa.parquet.write_table(table, tmp, compression="zstd", compression_level=9,
                               use_dictionary=True)
    return path


def _base_type(pa: Any, t: Any) -> Any:
    return t.value_type if pa.types.is_dictionary(t) else t


def _type_ok(pa: Any, kind: str, t: Any) -> bool:
    """Whether a column of arrow type ``t`` holds values of ``kind`` (an all-null column
    holds none)."""
    t = _base_type(pa, t)
    if pa.types.is_null(t):
        return True
    if kind == "str":
        return bool(pa.types.is_string(t) or pa.types.is_large_string(t))
    if kind == "int":
        return bool(pa.types.is_integer(t))
    if kind == "float":
        return bool(pa.types.is_floating(t) or pa.types.is_integer(t))
    if kind == "bool":
        return bool(pa.types.is_boolean(t))
    return bool((pa.types.is_list(t) or pa.types.is_large_list(t))
                and (pa.types.is_floating(t.value_type) or pa.types.is_null(t.value_type)))


def _longest_string(pa: Any, column: Any) -> int:
    """The longest string of a string column [characters], computed by arrow on the distinct
    values of a dictionary column (never converted to Python strings)."""
    import pyarrow.compute as pc

    most = 0
    for chunk in column.chunks:
        values = chunk.dictionary if pa.types.is_dictionary(chunk.type) else chunk
        if len(values):
            longest = pc.max(pc.utf8_length(values)).as_py()
            most = max(most, int(longest or 0))
    return most


def _check_columns(pa: Any, table: Any, src: str, lim: Limits) -> None:
    """Every column of :data:`TABLE_COLUMNS` present (those of :data:`OPTIONAL_COLUMNS` may be
    missing), of its kind, with bounded strings."""
    missing = [c for c in TABLE_COLUMNS
               if c not in table.column_names and c not in OPTIONAL_COLUMNS]
    if missing:
        raise ConfigError(f"missing column(s) {', '.join(missing)}", source=src)
    for col in (c for c in TABLE_COLUMNS if c in table.column_names):
        kind, column = COLUMN_KINDS[col], table.column(col)
        if not _type_ok(pa, kind, column.type):
            raise ConfigError(f"expected a column of {_KIND_NAMES[kind]}, got "
                              f"{_base_type(pa, column.type)}", source=src, field=col)
        if kind == "str" and not pa.types.is_null(_base_type(pa, column.type)):
            longest = _longest_string(pa, column)
            if longest > lim.max_string_chars:
                raise ConfigError(f"a string of {longest} characters, above the limit of "
                                  f"{lim.max_string_chars} (Limits.max_string_chars)",
                                  source=src, field=col)


_KIND_NAMES = {"str": "strings", "int": "integers", "float": "numbers", "bool": "booleans",
               "floats": "lists of numbers"}


def _metadata(raw: bytes, src: str, lim: Limits) -> Mapping[str, Any]:
    """The ``hqcnbv`` metadata: base64 of zlib-compressed JSON, inflated within
    ``Limits.max_record_bytes`` and parsed within the depth and string limits."""
    try:
        packed = base64.b64decode(raw, validate=True)
    except ValueError as exc:
        raise ConfigError(f"malformed metadata ({exc})", source=src, field="hqcnbv") from None
    meta = parse_json(inflate(packed, source=src, field="hqcnbv", limits=lim), source=src,
                      field="hqcnbv", limits=lim)
    if not isinstance(meta, dict):
        raise ConfigError(f"malformed metadata (expected a JSON object, got "
                          f"{type(meta).__name__})", source=src, field="hqcnbv")
    return meta


def read_parquet(path: str | Path, *, limits: Limits | None = None) -> tuple[Any, Stored]:
    """The table and the metadata of ``results.parquet``.

    The file must be a regular file; its metadata is inflated and parsed within the limits
    (``max_record_bytes``, ``max_json_depth``, ``max_string_chars``) and every column is
    checked for its kind and its strings' length before any value is converted.

    Raises
    ------
    ConfigError
        The file is missing, not a regular file, not Parquet, has no (or malformed, or too
        large) hqcnbv metadata, or a column of the wrong kind.
    """
    pa = arrow()
    src = str(path)
    lim = active_limits() if limits is None else limits
    if Path(path).exists():  # a missing file: "cannot read" below
        check_input_file(path)
    try:
        # ParquetFile, not read_table: the dataset layer would import pandas for nothing
        with pa.parquet.ParquetFile(path) as fh:
            raw = (fh.schema_arrow.metadata or {}).get(_META_KEY)
            if raw is None:
                raise ConfigError("not an hqcnbv results table (no 'hqcnbv' metadata)",
                                  source=src)
            if len(raw) > lim.max_record_bytes:
                raise ConfigError(f"{len(raw)} bytes of metadata, above the limit of "
                                  f"{lim.max_record_bytes} (Limits.max_record_bytes)",
                                  source=src, field="hqcnbv")
            meta = _metadata(raw, src, lim)
            table = fh.read()
    except (OSError, pa.ArrowException) as exc:
        raise ConfigError(f"cannot read a results table ({exc})", source=src) from None
    _check_columns(pa, table, src, lim)
    return table.replace_schema_metadata(None), Stored.from_json(meta, src)
