"""The episode record read back: every field of ``episode.json`` checked for its type before an
:class:`~hqcnbv.loop.episode.Episode` is built from it (``hqcnbv view``, the stored sample
episodes of a results table, the episodes of run records)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.validation import (
    check_bool,
    check_int,
    check_mapping,
    check_real,
    check_str,
    check_vector,
)
from hqcnbv.loop.episode import Episode, View
from hqcnbv.loop.teamrecord import TeamRecord

__all__ = ["check_episode_record", "episode_from_record"]

#: The fields a view may have (the derived fields of a record, e.g. ``final_coverage``, are
#: ignored when it is read back, but an unknown view field cannot be built).
_VIEW = {f.name for f in fields(View)}
_VIEW_REQUIRED = ("x", "y", "theta", "coverage", "path_length", "step_length", "fallback",
                  "plan_time_s")


def _missing(d: Mapping[str, Any], keys: tuple[str, ...], src: str | None, where: str) -> None:
    for key in keys:
        if key not in d:
            raise ConfigError(f"not an episode record (no {key!r})", source=src,
                              field=f"{where}{key}" if where else None)


def _unknown(d: Mapping[str, Any], known: set[str], src: str | None, where: str) -> None:
    extra = sorted(set(d) - known)
    if extra:
        raise ConfigError(f"unknown field {extra[0]!r} (known: {', '.join(sorted(known))})",
                          source=src, field=f"{where}{extra[0]}")


def _check_view(v: Any, src: str | None, where: str) -> None:
    check_mapping(v, where.rstrip("."), source=src)
    _missing(v, _VIEW_REQUIRED, src, where)
    _unknown(v, _VIEW, src, where)
    for key in ("x", "y", "theta", "coverage"):
        check_real(v[key], f"{where}{key}", source=src)
    check_real(v["coverage"], f"{where}coverage", low=0.0, high=1.0, source=src)
    for key in ("path_length", "step_length"):
        check_real(v[key], f"{where}{key}", low=0.0, source=src)
    if v["plan_time_s"] is not None:  # a record keeps no non-finite float: null
        check_real(v["plan_time_s"], f"{where}plan_time_s", low=0.0, source=src)
    check_bool(v["fallback"], f"{where}fallback", source=src)
    check_int(v.get("new_cells", 0), f"{where}new_cells", source=src)
    path = v.get("path", [])
    if not isinstance(path, list):
        raise ConfigError(f"expected a list of (x, y) points, got {type(path).__name__}",
                          source=src, field=f"{where}path")
    for i, point in enumerate(path):
        check_vector(point, f"{where}path[{i}]", 2, source=src)
    if v.get("planned") is not None:
        check_vector(v["planned"], f"{where}planned", 3, source=src)
    diagnostics = check_mapping(v.get("diagnostics", {}), f"{where}diagnostics", source=src)
    trace = diagnostics.get("cost_trace")
    if trace is not None and not isinstance(trace, list):
        raise ConfigError(f"expected a list, got {type(trace).__name__}", source=src,
                          field=f"{where}diagnostics.cost_trace")
    for i, c in enumerate(trace or ()):
        check_real(c, f"{where}diagnostics.cost_trace[{i}]", allow_none=True, source=src)
    for key in ("final_energy", "ground_energy"):
        check_real(diagnostics.get(key), f"{where}diagnostics.{key}", allow_none=True,
                   source=src)


def check_episode_record(data: Any, *, source: str | None = None, field: str | None = None
                         ) -> None:
    """Raise :class:`ConfigError` naming ``source`` and the field unless ``data`` is an
    episode record (:meth:`Episode.to_dict`) with every field of its type.

    Parameters
    ----------
    data : Any
        Parsed JSON.
    source : str, optional
        The file, as errors name it.
    field : str, optional
        Key path of the record inside ``source`` (``episodes.<run id>``).
    """
    pre = f"{field}." if field else ""
    if not isinstance(data, dict):
        raise ConfigError("not an episode record (expected a JSON object)", source=source,
                          field=field)
    _missing(data, ("scene", "planner", "seed", "coverage_target", "max_views", "views",
                    "terminated_by", "package_version"), source, pre)
    for key in ("scene", "planner", "settings"):
        check_mapping(data.get(key, {}), f"{pre}{key}", source=source)
    check_str(data["scene"].get("name", ""), f"{pre}scene.name", source=source)
    check_str(data["scene"].get("hash"), f"{pre}scene.hash", allow_none=True, source=source)
    check_str(data["planner"].get("name", ""), f"{pre}planner.name", source=source)
    resolution = data.get("settings", {}).get("resolution")
    if resolution is not None:
        check_real(resolution, f"{pre}settings.resolution", low=0.0, low_open=True,
                   source=source)
    check_int(data["seed"], f"{pre}seed", allow_none=True, source=source)
    check_real(data["coverage_target"], f"{pre}coverage_target", low=0.0, high=1.0,
               source=source)
    check_int(data["max_views"], f"{pre}max_views", minimum=1, source=source)
    check_str(data["terminated_by"], f"{pre}terminated_by", source=source)
    check_str(data["package_version"], f"{pre}package_version", source=source)
    check_real(data.get("wall_time_s"), f"{pre}wall_time_s", allow_none=True, source=source)
    views = data["views"]
    if not isinstance(views, list) or not views:
        raise ConfigError("the episode has no views (expected a non-empty list)",
                          source=source, field=f"{pre}views")
    for i, v in enumerate(views):
        _check_view(v, source, f"{pre}views[{i}].")
    if data.get("team") is not None:
        _check_team(data["team"], len(views), source, f"{pre}team")


def _check_team(team: Any, n_views: int, src: str | None, where: str) -> None:
    """A team block (:mod:`hqcnbv.loop.teamrecord`): its schema, and every view index in
    range."""
    check_mapping(team, where, source=src)
    record = TeamRecord.from_dict(team, source=src or "episode")
    if not (len(record.tracks) == len(record.starts) == record.n_robots >= 1):
        raise ConfigError(f"{record.n_robots} robots but {len(record.tracks)} tracks and "
                          f"{len(record.starts)} starts", source=src, field=f"{where}.tracks")
    for i, track in enumerate(record.tracks):
        if not all(0 <= t < n_views for t in track):
            raise ConfigError(f"track {i} names a view outside 0..{n_views - 1}", source=src,
                              field=f"{where}.tracks[{i}]")
    for i, r in enumerate(record.rounds):
        if len(r.views) != record.n_robots or not all(-1 <= t < n_views for t in r.views):
            raise ConfigError(f"round {i} does not name one view (or -1) per robot",
                              source=src, field=f"{where}.rounds[{i}].views")


def episode_from_record(data: Any, *, source: str | None = None, field: str | None = None
                        ) -> Episode:
    """The :class:`Episode` of a record checked by :func:`check_episode_record`."""
    check_episode_record(data, source=source, field=field)
    return Episode.from_dict(data)
