"""What the browser viewer shows, computed from a scene and an episode (nothing here renders):
the per-cell history of the robot's map, the views and the episode's summary.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import jsonable
from hqcnbv.loop.episode import Episode, View
from hqcnbv.loop.explore import replay
from hqcnbv.plotting._base import TEAM_COLOURS
from hqcnbv.plotting.episode import check_episode_scene
from hqcnbv.plotting.viewer.codec import encode_runs
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.scene import Scene

__all__ = ["viewer_payload", "cell_history", "CellHistory", "FORMAT", "HIGHLIGHT_KEYS",
           "MAP_CODES"]

log = logging.getLogger(__name__)

#: Version tag of the payload the page's script reads.
FORMAT = "hqcnbv-viewer/1"
#: The page's per-cell map codes.
MAP_CODES: Mapping[str, int] = {"unknown": 0, "free": 1, "occupied": 2}
#: Diagnostics keys shown first and highlighted when present: a dotted path (``ranked.code``)
#: or a last key (``probability`` matches ``decoded.probability``). For ``hqc``: the energy
#: reached, the chosen code and its probability.
HIGHLIGHT_KEYS: tuple[str, ...] = (
    "final_energy", "ground_energy", "energy", "bitstring", "code", "probability",
    "frequency",
)
#: Tolerance on the replayed coverage against the recorded one.
_COVERAGE_TOL = 1e-9


class CellHistory:
    """When each cell became known and observed over an episode's views.

    Attributes
    ----------
    known_at : ndarray of int64, shape (rows, cols)
        The view (from 1) after which the cell is known in the robot's map; 0 = never.
    observed_at : ndarray of int64, shape (rows, cols)
        The view (from 1) whose camera first observed the cell; 0 = never.
    final : ndarray of int64, shape (rows, cols)
        The map code after the last view (:data:`MAP_CODES`).
    coverage : ndarray of float64, shape (n_views,)
        Coverage after each view, from the replayed cells.
    """

    def __init__(self, known_at: NDArray[np.int64], observed_at: NDArray[np.int64],
                 final: NDArray[np.int64], coverage: NDArray[np.float64]):
        self.known_at = known_at
        self.observed_at = observed_at
        self.final = final
        self.coverage = coverage


def cell_history(scene: Scene, episode: Episode, *, camera: Camera | None = None,
                 clearance: float | None = None) -> CellHistory:
    """Replay ``episode`` on ``scene`` (:func:`hqcnbv.loop.replay`) into a :class:`CellHistory`.

    Parameters
    ----------
    scene : Scene
        The scene the episode was recorded on.
    episode : Episode
        The record (at least one view).
    camera, clearance : optional
        As in :func:`~hqcnbv.loop.replay` (default: the episode's settings).

    Notes
    -----
    The map after view ``k`` is not stored ``k`` times. Each cell is written once with the view at
    which it first became known in the robot's map (``known_at``, 0 = never) and at which the camera
    first observed it (``observed_at``); a cell's value never changes once known (the sensor writes
    ground truth), so its final map code (``final``: 0 unknown, 1 free, 2 occupied) completes the
    history. The page rebuilds the map after view ``k`` as ``0 < known_at <= k``. The four grids are
    run-length coded (:mod:`hqcnbv.plotting.viewer.codec`).
    """
    shape = scene.shape
    known_at = np.zeros(shape, dtype=np.int64)
    observed_at = np.zeros(shape, dtype=np.int64)
    coverage = np.zeros(len(episode.views), dtype=np.float64)
    worlds = replay(scene, episode, camera=camera, clearance=clearance)
    for k, world in enumerate(worlds, start=1):
        known_at[(known_at == 0) & (world.map != UNKNOWN)] = k
        observed_at[(observed_at == 0) & world.observed] = k
        coverage[k - 1] = world.coverage
    last = worlds[-1].map
    final = np.where(last == UNKNOWN, MAP_CODES["unknown"],
                     np.where(last == OCCUPIED, MAP_CODES["occupied"], MAP_CODES["free"]))
    return CellHistory(known_at, observed_at, final.astype(np.int64), coverage)


def _view_record(v: View) -> dict[str, Any]:
    return jsonable({
        "x": v.x, "y": v.y, "theta": v.theta, "coverage": v.coverage,
        "path_length": v.path_length, "step_length": v.step_length,
        "fallback": bool(v.fallback), "plan_time_s": v.plan_time_s, "new_cells": v.new_cells,
        "path": [list(p) for p in v.path],
        "planned": None if v.planned is None else list(v.planned),
        "diagnostics": v.diagnostics,
    })


def _team_record(episode: Episode) -> dict[str, Any] | None:
    """A team's robot of every view, its start views and the robots' colours; ``None`` for
    one robot."""
    team = episode.team
    if team is None:
        return None
    robot, start = [0] * len(episode.views), [False] * len(episode.views)
    for r, track in enumerate(team.tracks):
        for i in track:
            robot[i] = r
        if track:
            start[track[0]] = True
    return {"n_robots": team.n_robots, "robot": robot, "start": start,
            "colours": list(TEAM_COLOURS)}


def _coverage_warnings(episode: Episode, replayed: Sequence[float]) -> list[str]:
    bad = [i + 1 for i, (v, c) in enumerate(zip(episode.views, replayed, strict=True))
           if not math.isclose(v.coverage, c, rel_tol=0.0, abs_tol=_COVERAGE_TOL)]
    if not bad:
        return []
    k = bad[0]
    msg = (f"the replayed map differs from the record at {len(bad)} view(s), first view {k}: "
           f"coverage {100 * replayed[k - 1]:.3f} % replayed, "
           f"{100 * episode.views[k - 1].coverage:.3f} % recorded (other camera or clearance "
           "settings?)")
    log.warning("%s", msg)
    return [msg]


def viewer_payload(scene: Scene, episode: Episode, *, title: str | None = None,
                   camera: Camera | None = None,
                   clearance: float | None = None) -> dict[str, Any]:
    """The viewer's data for ``episode`` on ``scene``: plain JSON values.

    Parameters
    ----------
    scene : Scene
        The scene the episode was recorded on (checked by its geometry hash).
    episode : Episode
        The record; it must have at least one view.
    title : str, optional
        The page's title (default: scene, planner and seed).
    camera, clearance : optional
        Override the episode's camera and clearance for the replay.

    Returns
    -------
    dict
        ``format``, ``title``, ``scene``, ``camera``, ``episode`` (summary), ``grids`` (the run-
        length coded :class:`CellHistory` and ground truth), ``views`` (every view with its
        path, planned pose and diagnostics), ``team`` (a team's robot of every view, its
        start views and colours; ``None`` for one robot), ``replayed_coverage``,
        ``highlight`` and ``warnings``.

    Raises
    ------
    ConfigError
        The episode was recorded on another scene, or has no views.
    """
    check_episode_scene(scene, episode)
    if not episode.views:
        raise ConfigError("the episode has no views", field="views")
    hist = cell_history(scene, episode, camera=camera, clearance=clearance)
    cam = camera if camera is not None else Camera.from_dict(
        dict(episode.settings.get("camera") or {}))
    rows, cols = scene.shape
    name = episode.planner.get("name", "?")
    return {
        "format": FORMAT,
        "title": title or f"{scene.name} | {name} | seed {episode.seed}",
        "scene": {"name": scene.name, "hash": scene.geometry_hash, "width": scene.width,
                  "height": scene.height, "resolution": scene.resolution, "rows": rows,
                  "cols": cols, "n_free": scene.n_free, "description": scene.description},
        "camera": {"fov": cam.fov, "range": cam.range},
        "episode": jsonable({
            "planner": dict(episode.planner), "seed": episode.seed,
            "coverage_target": episode.coverage_target, "max_views": episode.max_views,
            "terminated_by": episode.terminated_by, "n_views": len(episode.views),
            "final_coverage": episode.final_coverage,
            "total_path_length": episode.total_path_length,
            "efficiency": episode.efficiency, "settings": dict(episode.settings),
            "package_version": episode.package_version,
        }),
        "grids": {
            "truth": encode_runs(scene.occupancy.astype(np.int64)),
            "known_at": encode_runs(hist.known_at),
            "observed_at": encode_runs(hist.observed_at),
            "final": encode_runs(hist.final),
        },
        "views": [_view_record(v) for v in episode.views],
        "team": _team_record(episode),
        "replayed_coverage": hist.coverage.tolist(),
        "highlight": list(HIGHLIGHT_KEYS),
        "warnings": _coverage_warnings(episode, hist.coverage.tolist()),
    }
