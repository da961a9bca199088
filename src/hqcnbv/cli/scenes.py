"""``hqcnbv scenes``: list the built-in scenes, or draw one (``--show S3 --out s3.png``)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.world.scene import Scene, builtin_scenes, load_scene

__all__ = ["register", "run", "scene_rows", "image_formats"]


def register(subparsers: Any) -> None:
    """Add the ``scenes`` subcommand."""
    p = subparsers.add_parser(
        "scenes", help="list the built-in scenes, or draw one",
        description="Without options: a table of the built-in scenes (name, size, grid, "
                    "obstacles, free cells, start, description). With --show: draw a scene "
                    "(obstacles red, area border, start pose) to the --out image.")
    p.add_argument("--show", metavar="S", default=None,
                   help="scene to draw: a built-in name (case-insensitive), a scene YAML or "
                        "a ROS map YAML")
    p.add_argument("--out", metavar="FILE.png", default=None,
                   help="image file to write with --show (format from the suffix: png, pdf, "
                        "svg, jpg, ...; written atomically)")
    p.add_argument("--resolution", type=float, default=None, metavar="R",
                   help="grid cell size [units/cell] for --show (default the scene's own)")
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
    if out.is_dir():
        raise ConfigError("is a directory (give an image file name)", source=str(out),
                          field="--out")
    anc = out.parent
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir() or not os.access(anc, os.W_OK | os.X_OK):
        raise ConfigError(f"cannot create or write in {str(anc)!r}", source=str(out),
                          field="--out")


def run(args: argparse.Namespace) -> int:
    """Run ``hqcnbv scenes``; returns the exit code."""
    from rich.console import Console
    from rich.table import Table

    console = Console()
    if args.show is None:
        if args.out is not None:
            raise ConfigError("needs --show", source="--out")
        if args.resolution is not None:
            raise ConfigError("needs --show", source="--resolution")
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
    out = Path(args.out)
    _check_out(out)
    scene = load_scene(args.show, resolution=args.resolution)
    from hqcnbv.plotting import plot_scene, save_figure

    artists = plot_scene(scene)
    fig = artists[0].figure
    assert fig is not None
    save_figure(fig, out)  # type: ignore[arg-type]
    console.print(f"wrote {out}")
    return 0
