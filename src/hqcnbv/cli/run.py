"""``hqcnbv run``: explore one scene with one planner and write the episode and its figures;
everything is validated before the run starts and before ``--out`` is created, and every file
is written atomically, so a bad input leaves nothing in ``--out``.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import Any

from hqcnbv.cli.console import escape, plain_console
from hqcnbv.cli.flags import as_flag, parse_start
from hqcnbv.cli.team import add_team_flags, check_team, is_team_run, run_team, team_summary_rows
from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import check_output_dir, remove_stale_temporaries
from hqcnbv.foundation.locks import folder_lock
from hqcnbv.foundation.validation import check_positive
from hqcnbv.foundation.yamlio import load_yaml_file, load_yaml_text
from hqcnbv.loop import DEFAULT_MAX_VIEWS, DEFAULT_STALL_VIEWS, Episode, ExplorationEnv, View
from hqcnbv.loop.explore import rollout
from hqcnbv.planners import make_planner
from hqcnbv.planners.base import Planner
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.rosbag import is_bag
from hqcnbv.world.scene import Scene, builtin_scenes, load_scene

__all__ = ["register", "run", "HQC_FLAGS", "add_bag_flags", "add_planner_flags",
           "add_robot_flags", "add_episode_flags", "bag_options", "parse_start",
           "planner_options", "validate", "write_outputs", "summary_rows", "print_summary"]

log = logging.getLogger(__name__)

#: HQC planner flags -> planner option names (only the flags given are set); a dotted name
#: sets a key of a nested mapping (``engine_options.noise``: the aer engine's noise model).
HQC_FLAGS: dict[str, str] = {
    "--formulation": "formulation",
    "--horizon": "lookahead.horizon",
    "--ansatz": "ansatz",
    "--hamiltonian": "hamiltonian",
    "--engine": "engine",
    "--optimizer": "optimizer",
    "--iterations": "iterations",
    "--shots": "shots",
    "--noise": "engine_options.noise",
    "--backend": "engine_options.backend",
}
DEFAULT_COVERAGE = 0.95
#: The files ``run`` writes into ``--out`` (holding a lock on the folder while it writes).
OUTPUT_NAMES: tuple[str, ...] = ("episode.json", "episode.png", "episode.gif", "episode.html")
DEFAULT_CAMERA = Camera()
DEFAULT_CLEARANCE = 0.25


class _Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows defaults, except the empty ones (``None``, ``False``, ``[]``)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default in (None, False, []) or action.default is argparse.SUPPRESS:
            return action.help
        return super()._get_help_string(action)


def register(subparsers: Any) -> None:
    """Add the ``run`` subcommand."""
    p = subparsers.add_parser(
        "run", help="explore a scene with a planner; write episode.json and episode.png",
        description="Explore one scene with one planner (Algorithm 1 of the paper) and write "
                    "DIR/episode.json, DIR/episode.png (and DIR/episode.gif with --gif, "
                    "DIR/episode.html with --html). "
                    "All input is validated before DIR is created.",
        formatter_class=_Formatter)
    add_episode_flags(p)
    p.add_argument("--gif", action="store_true", help="also write DIR/episode.gif (one frame "
                   "per view)")
    p.add_argument("--html", action="store_true", help="also write DIR/episode.html: the "
                   "episode viewer, one self-contained file (see `hqcnbv view`)")
    add_planner_flags(p)
    add_team_flags(p)
    p.set_defaults(func=run)


def add_episode_flags(p: argparse.ArgumentParser) -> None:
    """Add the flags of one episode but the planner's (read by :func:`validate`): the
    scene, its start and resolution, the bag, the camera and motion, the loop's limits and
    ``--out``."""
    p.add_argument("--scene", required=True, metavar="S",
                   help=f"a built-in scene ({', '.join(builtin_scenes())}, case-insensitive), "
                        "a scene YAML file, a ROS map_server YAML file, or a ROS 2 bag (.mcap, "
                        ".db3 or a rosbag2 folder) holding nav_msgs/OccupancyGrid messages")
    p.add_argument("--max-views", type=int, default=DEFAULT_MAX_VIEWS, metavar="N",
                   help="view budget, the start view included (the loop's default)")
    p.add_argument("--coverage", type=float, default=DEFAULT_COVERAGE, metavar="C",
                   help="stop once coverage (observed free / all free cells) reaches C, in (0, 1]")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--start", metavar="x,y,theta", default=None,
                   help="start pose [units, units, rad]; for a ROS map in the map frame (the "
                        "frame of its origin); default the scene's start (ROS maps: the free "
                        "cell with the largest clearance); write --start=-1,2,0 when x is "
                        "negative")
    p.add_argument("--resolution", type=float, default=None, metavar="R",
                   help="grid cell size [units/cell]; default the scene's own (ROS maps are "
                        "resampled conservatively)")
    add_bag_flags(p)
    add_robot_flags(p)
    p.add_argument("--stall-views", default=str(DEFAULT_STALL_VIEWS), metavar="N",
                   help="stop after N consecutive views that observe nothing new ('none': "
                        "never)")


def add_planner_flags(p: argparse.ArgumentParser) -> None:
    """Add ``--planner``, ``--seed``, ``--option``, ``--options`` and the HQC planner flags
    (read by :func:`planner_options`)."""
    p.add_argument("--planner", default="hqc", metavar="NAME",
                   help="planner name: hqc (the paper's HQC-NBV), rhnbv, frontier, greedy or "
                        "random (a baseline), or a team planner (with --robots); an unknown "
                        "name is an error that lists every registered planner")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the planner's random generator (same seed, same episode)")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="set a planner option (VALUE is parsed as YAML); repeatable; "
                        "overrides --options")
    p.add_argument("--options", default=None, metavar="FILE.yaml",
                   help="planner options as a YAML mapping")
    hqc = p.add_argument_group("HQC planner (only with --planner hqc; each sets the planner "
                               "option of the same name, only if given; --noise sets "
                               "engine_options.noise)")
    hqc.add_argument("--formulation", choices=("surrogate", "objective", "lookahead", "team"),
                     default=None,
                     help="surrogate: the paper's section-4.2 Hamiltonian (the default); "
                          "objective: eq. 1, J = -E + lambda_m M + lambda_s S, as a diagonal "
                          "cost over path-planned candidates (planner option objective: "
                          "solver, weights, CVaR, warm start); lookahead: two views chosen "
                          "jointly on two registers, only the first executed (planner "
                          "option lookahead: register sizes, gamma, entanglers); team: a "
                          "team planner, K robots' views jointly on K registers (with "
                          "--robots; planner option team: register sizes, entanglers)")
    hqc.add_argument("--horizon", type=int, default=None, metavar="N",
                     help="views planned jointly by --formulation lookahead (only 2)")
    hqc.add_argument("--ansatz", choices=("FA", "NE", "IG", "EG", "QAOA"), default=None,
                     help="entanglement of the ansatz: FA full bidirectional, NE none, IG "
                          "intra-group only, EG inter-group only; QAOA (objective "
                          "formulation only; --option layers=P)")
    hqc.add_argument("--hamiltonian", choices=("CH", "NC", "SQX"), default=None,
                     help="Hamiltonian: CH complete (X and XX coherence terms), NC no "
                          "coherence terms, SQX single-qubit X coherence terms only")
    hqc.add_argument("--engine", default=None, metavar="NAME",
                     help="circuit engine: statevector, qiskit, aer or ibm; aer-mps (Aer's "
                          "matrix_product_state) for the team formulation")
    hqc.add_argument("--optimizer", default=None, metavar="NAME",
                     help="optimizer: adaptive-spsa, spsa, cobyla, powell or exact")
    hqc.add_argument("--iterations", type=int, default=None, metavar="N",
                     help="optimizer iterations per view")
    hqc.add_argument("--shots", type=int, default=None, metavar="N",
                     help="measurement shots (for the readout's majority vote)")
    hqc.add_argument("--noise", default=None, metavar="SPEC",
                     help="noise model of the aer engine, e.g. p1=0.001,p2=0.01,readout=0.02 "
                          "(the planner option engine_options.noise)")
    hqc.add_argument("--backend", default=None, metavar="NAME",
                     help="IBM backend of the ibm engine (implies --engine ibm): a fake one "
                          "(fake_torino, fake_sherbrooke, fake_brisbane, ...) or a real one "
                          "through the saved QiskitRuntimeService account (the planner option "
                          "engine_options.backend)")


def add_robot_flags(p: argparse.ArgumentParser) -> None:
    """Add the camera and motion flags ``--fov``, ``--range`` and ``--clearance``."""
    p.add_argument("--fov", type=float, default=DEFAULT_CAMERA.fov, metavar="RAD",
                   help="camera field of view [rad], in (0, 2*pi] (the paper: 2*pi/3)")
    p.add_argument("--range", type=float, default=DEFAULT_CAMERA.range, metavar="UNITS",
                   dest="range_", help="camera range [units] (the paper: 8)")
    p.add_argument("--clearance", type=float, default=DEFAULT_CLEARANCE, metavar="UNITS",
                   help="robot clearance radius [units]")


def add_bag_flags(p: argparse.ArgumentParser) -> None:
    """Add ``--topic`` and ``--time``, the flags of a ROS 2 bag scene."""
    p.add_argument("--topic", default=None, metavar="NAME",
                   help="ROS 2 bag scenes: the nav_msgs/OccupancyGrid topic (default /map)")
    p.add_argument("--time", type=float, default=None, metavar="SECONDS",
                   help="ROS 2 bag scenes: read the last map message recorded at or before "
                        "this many seconds after the bag's start (default: the last message)")


def bag_options(args: argparse.Namespace, scene: str) -> tuple[str | None, float | None]:
    """``--topic`` and ``--time`` (checked), which apply only when ``scene`` is a ROS 2 bag."""
    for flag in ("topic", "time"):
        if getattr(args, flag) is not None and not is_bag(scene):
            raise ConfigError("applies only to a ROS 2 bag scene (.mcap, .db3 or a rosbag2 "
                              f"folder), not {scene!r}", source=f"--{flag}")
    with as_flag("--time"):
        bag_time = check_positive(args.time, "time", allow_zero=True) if args.time is not None \
            else None
    return args.topic, bag_time


def planner_options(args: argparse.Namespace) -> dict[str, Any]:
    """The planner options from ``--options``, ``--option`` and the HQC flags, in that order."""
    opts: dict[str, Any] = {}
    if args.options is not None:
        path = Path(args.options)
        data = load_yaml_file(path, error=ConfigError)
        if data is None:
            data = {}
        if not isinstance(data, dict) or not all(isinstance(k, str) for k in data):
            raise ConfigError("expected a mapping of option names to values", source=str(path))
        opts.update(data)
    for item in args.option:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ConfigError(f"expected KEY=VALUE, got {item!r}", source="--option")
        opts[key] = (load_yaml_text(value, source="--option", field=key)
                     if value.strip() else None)
    given = {flag: getattr(args, flag[2:]) for flag in HQC_FLAGS
             if getattr(args, flag[2:], None) is not None}
    if given and args.planner != "hqc":
        flag = next(iter(given))
        raise ConfigError(f"only applies to --planner hqc (got --planner {args.planner})",
                          source=flag)
    for flag, value in given.items():
        key, _, sub = HQC_FLAGS[flag].partition(".")
        if sub:
            nested = opts.get(key)
            if nested is not None and not isinstance(nested, dict):
                raise ConfigError(f"expected a mapping to set {sub} in", source=flag,
                                  field=key)
            opts[key] = {**(nested or {}), sub: value}
        else:
            opts[key] = value
    if "--backend" in given:
        # a device backend means the ibm engine, unless another engine is asked for
        engine = opts.setdefault("engine", "ibm")
        if engine != "ibm":
            raise ConfigError(f"applies to the ibm engine (got engine {engine!r})",
                              source="--backend")
    return opts


def validate(args: argparse.Namespace) -> tuple[ExplorationEnv, Planner | None, Path]:
    """Check every input of ``run`` by building what it runs: the loop's environment, the
    planner (``None`` without ``--planner``) and the output folder; nothing is written."""
    if getattr(args, "seed", 0) < 0:
        raise ConfigError(f"must be a non-negative integer, got {args.seed}", source="--seed")
    with as_flag({"range": "--range", "fov": "--fov"}):
        camera = Camera(fov=args.fov, range=args.range_)
    with as_flag("--resolution"):
        resolution = (None if args.resolution is None
                      else check_positive(args.resolution, "resolution"))
    topic, bag_time = bag_options(args, args.scene)
    stall: int | None = None
    if str(args.stall_views).strip().lower() != "none":
        try:
            stall = int(args.stall_views)
        except ValueError:
            raise ConfigError(f"expected a positive integer or 'none', got "
                              f"{args.stall_views!r}", source="--stall-views") from None
    start = parse_start(args.start) if args.start is not None else None
    out = check_output_dir(args.out, flag="--out")
    planner = None
    if hasattr(args, "planner"):
        with as_flag(_flag_fields(args)):
            planner = make_planner(args.planner, planner_options(args))
    scene = load_scene(args.scene, resolution=resolution, start=start, topic=topic,
                       time=bag_time)
    with as_flag(_ENV_FLAGS):
        env = ExplorationEnv(scene, camera=camera, clearance=args.clearance,
                             coverage_target=args.coverage, max_views=args.max_views,
                             stall_views=stall)
    return env, planner, out


def _flag_fields(args: argparse.Namespace) -> dict[str, str]:
    """The planner option fields the given HQC flags set, each to its flag (a nested option
    also by its own name, as its options class reports it)."""
    fields: dict[str, str] = {}
    for flag, key in HQC_FLAGS.items():
        if getattr(args, flag[2:], None) is not None:
            fields[key] = flag
            if key.startswith("lookahead."):
                fields[key.partition(".")[2]] = flag
    return fields


_ENV_FLAGS = {"coverage": "--coverage", "max_views": "--max-views",
              "stall_views": "--stall-views", "clearance": "--clearance"}
"""The flag of every field the loop's environment checks."""


def summary_rows(episode: Episode) -> list[tuple[str, str]]:
    """The summary table's rows: ``(quantity, value)``."""
    def views_to(level: float) -> str:
        n = episode.views_to(level)
        return "not reached" if n is None else str(n)

    eff = episode.efficiency
    return [
        ("scene", f"{episode.scene.get('name')} (hash {episode.scene.get('hash')})"),
        ("planner", str(episode.planner.get("name"))),
        ("seed", str(episode.seed)),
        ("views", str(len(episode.views))),
        ("coverage", f"{100 * episode.final_coverage:.2f} %"),
        ("path length", f"{episode.total_path_length:.3f} units"),
        ("efficiency", "n/a (no movement)" if eff is None else f"{eff:.3f} %/unit"),
        ("views to 90 %", views_to(0.9)),
        ("views to 95 %", views_to(0.95)),
        ("fallbacks", str(sum(v.fallback for v in episode.views))),
        ("terminated by", episode.terminated_by),
        ("time", f"{episode.wall_time_s:.2f} s"),
        *team_summary_rows(episode),
    ]


def write_outputs(scene: Scene, episode: Episode, out: Path, *, gif: bool,
                  html: bool = False) -> list[Path]:
    """Write ``episode.json``, ``episode.png`` (and ``episode.gif``, ``episode.html``)
    atomically into ``out``."""
    from hqcnbv.plotting import plot_episode, save_figure, save_gif

    with folder_lock(out, wait=True, what="the output folder", marker=False):
        # under the lock no other run writes here: a killed run's temporaries can go
        remove_stale_temporaries(out, OUTPUT_NAMES)
        written = [out / "episode.json"]
        episode.save(written[0])
        artists = plot_episode(scene, episode)
        fig = artists[0].figure
        assert fig is not None
        written.append(save_figure(fig, out / "episode.png"))  # type: ignore[arg-type]
        if gif:
            written.append(save_gif(scene, episode, out / "episode.gif"))
        if html:
            from hqcnbv.plotting.viewer import write_episode_html

            written.append(write_episode_html(scene, episode, out / "episode.html"))
    return written


def run(args: argparse.Namespace) -> int:
    """Run ``hqcnbv run``; returns the exit code."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    env, planner, out = validate(args)
    scene = env.scene
    assert planner is not None
    if is_team_run(args):
        episode = run_team(args, scene, planner, env.camera, env.stall_views,
                           check_team(args, scene, planner))
        written = write_outputs(scene, episode, out, gif=args.gif, html=args.html)
        print_summary(f"hqcnbv run: {scene.name} / {planner.name} x{args.robots}", episode,
                      written)
        return 0
    log.info("scene %s (%s), planner %s %s", scene.name, scene.description, planner.name,
             planner.options)
    err = Console(stderr=True)
    progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                        TextColumn("coverage {task.fields[coverage]:5.1f} % / "
                                   f"{100 * args.coverage:.0f} %"),
                        TextColumn("view {task.completed:.0f}/{task.total:.0f}"),
                        TimeElapsedColumn(), console=err, transient=False)
    with progress:
        task = progress.add_task(escape(f"{scene.name} {planner.name}"), total=args.max_views,
                                 coverage=0.0)

        def callback(n: int, view: View) -> None:
            progress.update(task, completed=n, coverage=100.0 * view.coverage)

        episode = rollout(env, planner, seed=args.seed, callback=callback)
        progress.update(task, total=len(episode.views), completed=len(episode.views))
    written = write_outputs(scene, episode, out, gif=args.gif, html=args.html)
    print_summary(f"hqcnbv run: {scene.name} / {planner.name}", episode, written)
    return 0


def print_summary(title: str, episode: Episode, written: list[Path]) -> None:
    """Print the summary table (:func:`summary_rows`) and the files written to stdout."""
    from rich.table import Table

    table = Table("quantity", "value", title=title)
    table.columns[1].justify = "right"
    for k, v in summary_rows(episode):
        table.add_row(k, v)
    console = plain_console()
    console.print(table)
    for path in written:
        console.print(f"wrote {path}")
