"""``hqcnbv scenes``: list the built-in scenes, draw one (``--show S3 --out s3.png``), or
generate one (``--generate rooms --seed 3 --out rooms-3.yaml``)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from hqcnbv.cli.console import plain_console
from hqcnbv.cli.run import add_bag_flags, bag_options
from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import check_output_file
from hqcnbv.world.scene import Scene, builtin_scenes, load_scene

__all__ = ["register", "run", "scene_rows", "image_formats"]


def register(subparsers: Any) -> None:
    """Add the ``scenes`` subcommand."""
    p = subparsers.add_parser(
        "scenes", help="list the built-in scenes, draw one, or generate one",
        description="Without options: a table of the built-in scenes (name, size, grid, "
                    "obstacles, free cells, start, description). With --show: draw a scene "
                    "(obstacles red, area border, start pose) to the --out image. With "
                    "--generate: write a generated scene (connected for the robot's "
                    "clearance) to the --out scene YAML and print its coverage ceiling.")
    p.add_argument("--show", metavar="S", default=None,
                   help="scene to draw: a built-in name (case-insensitive), a scene YAML, "
                        "a ROS map YAML or a ROS 2 bag (.mcap, .db3 or a rosbag2 folder)")
    p.add_argument("--out", metavar="FILE.png", default=None,
                   help="image file to write with --show (format from the suffix: png, pdf, "
                        "svg, jpg, ...; written atomically)")
    p.add_argument("--resolution", type=float, default=None, metavar="R",
                   help="grid cell size [units/cell] for --show (default the scene's own) or "
                        "--generate (default 0.25)")
    p.add_argument("--generate", metavar="KIND", default=None,
                   help="generate a scene: rooms (office floor), maze or clutter (a hall with "
                        "rectangles and polygons); needs --seed and --out FILE.yaml")
    p.add_argument("--seed", type=int, default=None, metavar="N",
                   help="generator seed for --generate (non-negative; same seed, same scene)")
    p.add_argument("--size", default=None, metavar="W,H",
                   help="area size [units] for --generate (default 20,20)")
    p.add_argument("--clearance", type=float, default=None, metavar="UNITS",
                   help="robot clearance radius the generated scene is connected for, and "
                        "the ceiling is computed with (default 0.25)")
    add_bag_flags(p)
    p.set_defaults(func=run)


def scene_rows(scene: Scene) -> list[str]:
    """``[name, size, grid, obstacles, free cells, start, description]`` of a scene."""
    x, y, theta = scene.start
    n_rows, n_cols = scene.shape
    return [scene.name, f"{scene.width:g} x {scene.height:g}",
            f"{n_cols} x {n_rows} @ {scene.resolution:g}",
            str(len(scene.obstacles)) if scene.raster is None else "raster",
            str(scene.n_free), f"({x:g}, {y:g}, {theta:g})", scene.description]


def image_formats() -> tuple[str, ...]:
    """File suffixes (without the dot) that ``--out`` may have: matplotlib's Agg formats but
    ``pgf``, which needs a LaTeX installation at save time."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    return tuple(sorted(set(FigureCanvasAgg.get_supported_filetypes()) - {"pgf"}))


def _check_out(out: Path) -> None:
    """``--out``: an image suffix (none means PNG), not a folder, in a folder that can be
    written."""
    formats = image_formats()
    if out.suffix and out.suffix[1:].lower() not in formats:
        raise ConfigError(f"suffix {out.suffix!r} is not an image format (use one of "
                          f"{', '.join(formats)})", source=str(out), field="--out")
    _check_writable(out)


def _check_writable(out: Path) -> None:
    """``--out``: not a folder, in a folder that can be written."""
    if out.is_dir():
        raise ConfigError("is a directory (give an image file name)", source=str(out),
                          field="--out")
    check_output_file(out, flag="--out")


def run(args: argparse.Namespace) -> int:
    """Run ``hqcnbv scenes``; returns the exit code."""
    from rich.table import Table

    console = plain_console()
    if args.generate is not None:
        return _generate(args, console)
    for flag in ("seed", "size", "clearance"):
        if getattr(args, flag) is not None:
            raise ConfigError("needs --generate", source=f"--{flag}")
    if args.show is None:
        if args.out is not None:
            raise ConfigError("needs --show", source="--out")
        for flag in ("resolution", "topic", "time"):
            if getattr(args, flag) is not None:
                raise ConfigError("needs --show", source=f"--{flag}")
        table = Table(title="built-in scenes")
        for col in ("name", "size [units]", "grid (cols x rows @ res)", "obstacles",
                    "free cells", "start (x, y, theta)", "description"):
            table.add_column(col)
        for name in builtin_scenes():
            table.add_row(*scene_rows(load_scene(name)))
        console.print(table)
        return 0
    if args.out is None:
        raise ConfigError("--show needs --out FILE.png", source="--out")
    if args.resolution is not None and not (args.resolution > 0 and args.resolution < float("inf")):
        raise ConfigError(f"must be a positive number, got {args.resolution!r}",
                          source="--resolution")
    topic, bag_time = bag_options(args, args.show)
    out = Path(args.out)
    _check_out(out)
    scene = load_scene(args.show, resolution=args.resolution, topic=topic, time=bag_time)
    from hqcnbv.plotting import plot_scene, save_figure

    artists = plot_scene(scene)
    fig = artists[0].figure
    assert fig is not None
    save_figure(fig, out)  # type: ignore[arg-type]
    console.print(f"wrote {out}")
    return 0


def _size(text: str | None) -> tuple[float, float]:
    if text is None:
        return (20.0, 20.0)
    parts = text.split(",")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        values = []
    if len(values) != 2:
        raise ConfigError(f"expected W,H (two numbers), got {text!r}", source="--size")
    return (values[0], values[1])


def _generate_flag(args: argparse.Namespace, field: str | None) -> str:
    """The flag behind a generator error's ``field``: a grid or clearance measured in cells
    depends on ``--resolution`` too, which is named when it was given and the other was
    not (the defaults are not the user's doing)."""
    flag = {"kind": "--generate", "seed": "--seed", "resolution": "--resolution",
            "clearance": "--clearance"}.get(field or "", "--size")
    given = {"--size": args.size, "--clearance": args.clearance}
    if flag in given and given[flag] is None and args.resolution is not None:
        return "--resolution"
    return flag


def _generate(args: argparse.Namespace, console: Any) -> int:
    """``--generate KIND --seed N [--size W,H] --out FILE.yaml``."""
    from hqcnbv.sensor.ceiling import ceiling
    from hqcnbv.world.generate import generate, write_scene_yaml

    if args.show is not None:
        raise ConfigError("give --show or --generate, not both", source="--generate")
    for flag in ("topic", "time"):
        if getattr(args, flag, None) is not None:
            raise ConfigError("not used with --generate", source=f"--{flag}")
    if args.seed is None:
        raise ConfigError("--generate needs --seed N", source="--seed")
    if args.out is None:
        raise ConfigError("--generate needs --out FILE.yaml", source="--out")
    out = Path(args.out)
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise ConfigError(f"a generated scene is a scene YAML: give a .yaml file, not "
                          f"{out.suffix or 'no suffix'!r}", source=str(out), field="--out")
    _check_writable(out)
    clearance = 0.25 if args.clearance is None else args.clearance
    resolution = 0.25 if args.resolution is None else args.resolution
    try:
        gen = generate(args.generate, args.seed, size=_size(args.size), resolution=resolution,
                       clearance=clearance)
    except ConfigError as exc:
        raise ConfigError(exc.message, source=_generate_flag(args, exc.field)) from None
    result = ceiling(gen.scene, clearance=clearance)
    write_scene_yaml(gen.scene, out)
    console.print(f"wrote {out}: {gen.scene.description}")
    console.print(f"coverage ceiling {100.0 * result.ceiling:.2f} % ({result.n_visible} of "
                  f"{result.n_free} free cells visible from a reachable pose; camera range "
                  f"8 units, clearance {clearance:g})")
    return 0
