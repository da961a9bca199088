"""``hqcnbv view EPISODE``: write the episode viewer, one self-contained HTML file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import check_output_file
from hqcnbv.foundation.readers import read_json_file
from hqcnbv.loop import Episode
from hqcnbv.loop.recordcheck import episode_from_record
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene, builtin_scenes, load_scene

__all__ = ["register", "run", "load_episode", "episode_scene", "output_path"]

EPISODE_FILE = "episode.json"
HTML_FILE = "episode.html"


def register(subparsers: Any) -> None:
    """Add the ``view`` subcommand."""
    p = subparsers.add_parser(
        "view", help="write an episode viewer: one self-contained HTML file",
        description="Write the episode viewer for a recorded episode: one HTML file that "
                    "loads nothing from the network. It shows the map as known after each "
                    "view, every field of view, the executed path, the planned poses the "
                    "fallback moved, the coverage against views and each view's planner "
                    "diagnostics; a slider and play/pause step through the views (open "
                    "FILE.html#view=N to start at view N).")
    p.add_argument("episode", metavar="EPISODE",
                   help=f"an {EPISODE_FILE} written by `hqcnbv run`, or its folder")
    p.add_argument("--out", default=None, metavar="FILE.html",
                   help=f"the HTML file to write (a folder: FOLDER/{HTML_FILE}); default "
                        f"{HTML_FILE} next to the episode")
    p.add_argument("--scene", default=None, metavar="S",
                   help="the scene the episode was recorded on: a built-in name, a scene YAML "
                        "or a ROS map_server YAML; default the episode's scene name (built-in "
                        "scenes only)")
    p.add_argument("--title", default=None, help="the page's title (default: scene, planner "
                   "and seed)")
    p.set_defaults(func=run)


def load_episode(path: str | Path) -> tuple[Episode, Path]:
    """Read an episode record (a file, or a folder holding ``episode.json``).

    Raises
    ------
    ConfigError
        Naming the file (and the field): missing, not a regular file, unreadable, not
        JSON, nested too deeply, or not an episode record with every field of its type
        (:func:`~hqcnbv.loop.recordcheck.check_episode_record`).
    """
    path = Path(path)
    if path.is_dir():
        path = path / EPISODE_FILE
    src = str(path)
    episode = episode_from_record(read_json_file(path), source=src)
    return episode, path


def episode_scene(episode: Episode, scene: str | None, *, source: str) -> Scene:
    """The scene ``episode`` was recorded on, at its resolution and start pose.

    Raises
    ------
    ConfigError
        No ``scene`` was given and the record's scene is not built in; or the scene's geometry
        differs from the record's (its hash).

    Notes
    -----
    The scene is found from the record: a built-in scene by its name, or the scene YAML / ROS map
    given with ``--scene``; its geometry must match the record's hash. The episode's own start
    pose and grid resolution are used, so a run with ``--start`` or ``--resolution`` needs neither
    here.
    """
    name = str(episode.scene.get("name", ""))
    if scene is None:
        if name.lower() not in {n.lower() for n in builtin_scenes()}:
            raise ConfigError(f"the episode's scene {name!r} is not built in; give the scene "
                              "YAML or ROS map it was recorded on with --scene", source=source,
                              field="scene")
        scene = name
    resolution = episode.settings.get("resolution")
    loaded = load_scene(scene, resolution=None if resolution is None else float(resolution))
    want = episode.scene.get("hash")
    first = episode.views[0]
    start = Pose(first.x, first.y, first.theta)
    if want is not None and want != loaded.geometry_hash and tuple(loaded.start) != start:
        # A run with --start: the same geometry from the episode's own start pose.
        try:
            loaded = loaded.with_start(start)
        except ConfigError:
            pass  # the start is not even free here: another scene, reported below
    if want is not None and want != loaded.geometry_hash:
        raise ConfigError(f"the episode was recorded on scene {name!r} (hash {want}), not on "
                          f"{scene!r} (hash {loaded.geometry_hash})", source=source,
                          field="scene")
    return loaded


def output_path(out: str | None, episode_path: Path, *, inputs: tuple[Path, ...] = ()
                ) -> Path:
    """Where to write: ``out`` (a folder: ``out/episode.html``), default next to the episode;
    checked like every ``--out`` (:func:`~hqcnbv.foundation.io.check_output_file`), and
    never the episode or another of the ``inputs``."""
    target: str | Path
    if out is None:
        target = episode_path.with_name(HTML_FILE)
    elif out.strip() and Path(out).is_dir():
        target = Path(out) / HTML_FILE
    else:
        target = out  # an empty name is refused by the check
    return check_output_file(target, flag="--out", inputs=(episode_path, *inputs))


def run(args: argparse.Namespace) -> int:
    """Run ``hqcnbv view``; returns the exit code."""
    from hqcnbv.plotting.viewer import write_episode_html

    episode, path = load_episode(args.episode)
    scene_file = Path(args.scene) if args.scene is not None else None
    out = output_path(args.out, path, inputs=() if scene_file is None else (scene_file,))
    if not out.parent.exists():
        raise ConfigError("no such folder", source=str(out.parent), field="--out")
    scene = episode_scene(episode, args.scene, source=str(path))
    write_episode_html(scene, episode, out, title=args.title)
    size = out.stat().st_size
    sys.stdout.write(f"wrote {out} ({size / 1e6:.2f} MB, {len(episode.views)} views)\n")
    return 0
