"""The team part of ``hqcnbv run``: ``--robots K`` and ``--starts``
(:func:`add_team_flags`), a team episode of a team planner (:func:`run_team`), and the
Explore-Bench rows of its summary (:func:`team_summary_rows`)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from hqcnbv.cli.flags import as_flag, parse_start
from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_count
from hqcnbv.loop import Episode, explore_team
from hqcnbv.loop.team import START_RULES, team_starts
from hqcnbv.planners.base import Planner
from hqcnbv.planners.teamplan import is_team_planner
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.pose import Pose
from hqcnbv.world.scene import Scene

__all__ = ["add_team_flags", "check_team", "is_team_run", "parse_starts", "run_team",
           "team_summary_rows"]

MAX_ROBOTS = 64
"""Largest team ``hqcnbv run`` accepts."""


def add_team_flags(p: argparse.ArgumentParser) -> None:
    """Add ``--robots`` and ``--starts``."""
    p.add_argument("--robots", type=int, default=1, metavar="K",
                   help="robots sharing one map, in synchronous rounds (K > 1 needs a team "
                        "planner: independent, coordinated, coordinated-greedy, joint-exact, "
                        "joint-anneal or hqc --formulation team); "
                        "--max-views and --stall-views then count rounds")
    p.add_argument("--starts", default=None, metavar="SPEC",
                   help="the team's starts: 'scene' (around the scene's start, the default), "
                        "'random' (drawn from --seed) or 'x,y,theta;x,y,theta;...' (one per "
                        "robot, two clearances apart)")


def is_team_run(args: argparse.Namespace) -> bool:
    """``--robots`` is not 1 or ``--starts`` is given.

    Notes
    -----
    A team of one with neither is the single-robot run, so its episode is today's.
    """
    return int(args.robots) != 1 or args.starts is not None


def parse_starts(text: str) -> str | tuple[Pose, ...]:
    """A start rule of :data:`~hqcnbv.loop.team.START_RULES` or ``"x,y,theta;..."`` poses.

    Notes
    -----
    Starts come from the scene (``scene``, the default: robot 0 on the scene's start, or on
    ``--start``, the others on the nearest reachable cells two clearances apart), from a list
    ``"x,y,theta;x,y,theta"``, or are drawn at random (``random``: the sweeps' random-start
    rule with the master seed ``--seed``, seed index 0).
    """
    rule = text.strip().lower()
    if rule in START_RULES:
        return rule
    parts = [s for s in text.split(";") if s.strip()]
    if not parts:
        raise ConfigError(f"expected {', '.join(START_RULES)} or x,y,theta;x,y,theta;..., "
                          f"got {text!r}", source="--starts")
    return tuple(parse_start(s, source="--starts") for s in parts)


def check_team(args: argparse.Namespace, scene: Scene, planner: Planner
               ) -> str | tuple[Pose, ...]:
    """Check ``--robots``, ``--starts`` and the planner of a team run; the starts."""
    with as_flag("--robots"):
        check_count(args.robots, "robots", minimum=1)
    if args.robots > MAX_ROBOTS:
        raise ConfigError(f"at most {MAX_ROBOTS} robots, got {args.robots}", source="--robots")
    if not is_team_planner(planner):
        raise ConfigError(f"{planner.name!r} plans one robot; a team needs independent, "
                          "coordinated, coordinated-greedy, joint-exact, joint-anneal or hqc "
                          "--formulation team "
                          "(independent runs "
                          f"--option planner={planner.name} on every robot)",
                          source="--planner")
    starts = parse_starts(args.starts) if args.starts is not None else "scene"
    with as_flag("--starts"):
        team_starts(scene, args.robots, starts, clearance=args.clearance, seed=args.seed)
    return starts


def run_team(args: argparse.Namespace, scene: Scene, planner: Planner, camera: Camera,
             stall: int | None, starts: str | Sequence[Pose]) -> Episode:
    """The team episode of ``hqcnbv run``, with a progress bar by rounds."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from hqcnbv.cli.console import escape

    progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                        TextColumn("coverage {task.fields[coverage]:5.1f} % / "
                                   f"{100 * args.coverage:.0f} %"),
                        TextColumn("round {task.completed:.0f}/{task.total:.0f}"),
                        TimeElapsedColumn(), console=Console(stderr=True), transient=False)
    with progress:
        task = progress.add_task(escape(f"{scene.name} {planner.name} x{args.robots}"),
                                 total=args.max_views - 1, coverage=0.0)

        def callback(n: int, coverage: float) -> None:
            progress.update(task, completed=n, coverage=100.0 * coverage)

        episode = explore_team(scene, planner, robots=args.robots, starts=starts,
                               coverage_target=args.coverage, max_views=args.max_views,
                               seed=args.seed, camera=camera, clearance=args.clearance,
                               stall_views=stall, callback=callback)
    return episode


def team_summary_rows(episode: Episode) -> list[tuple[str, str]]:
    """The team rows of the summary: robots, rounds, makespans, total path, overlap,
    spread."""
    if episode.team is None:
        return []
    m = episode.to_dict()["team"]["metrics"]

    def level(key: str) -> str:
        v = m["makespan_to"][key]
        return "not reached" if v is None else f"{v:.3f} units"

    times = [r.plan_time_s for r in episode.team.rounds[1:]]
    per_round = sum(times) / len(times) if times else 0.0
    return [
        ("robots", f"{episode.team.n_robots} (starts: {episode.team.start_rule})"),
        ("rounds", str(m["n_rounds"])),
        ("makespan", f"{m['makespan']:.3f} units"),
        ("makespan to 90 %", level("0.9")),
        ("makespan to 95 %", level("0.95")),
        ("total path", f"{m['total_path']:.3f} units"),
        ("overlap rate", f"{m['overlap_rate']:.4f}"),
        ("coverage spread", f"{m['coverage_spread']:.4f}"),
        ("blocked goals", str(m["blocked_goals"])),
        ("plan time per round", f"{per_round:.3f} s"),
    ]
