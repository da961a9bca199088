"""``hqcnbv bound``: the oracle lower bound on the number of views (reads the ground truth)."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from hqcnbv.cli.flags import as_flag
from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import check_output_file, write_json_atomic
from hqcnbv.foundation.limits import active_limits
from hqcnbv.foundation.validation import check_real
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.oracle import GROUND_TRUTH_NOTE, OracleBound, OracleOptions, oracle_bound
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.scene import Scene, load_scene

__all__ = ["register", "run", "validate", "format_table"]


def _levels(text: str) -> tuple[float, ...]:
    """The ``--levels`` flag as numbers (their range is checked by :class:`OracleOptions`)."""
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise ConfigError(f"expected comma-separated numbers, got {text!r}",
                          source="--levels") from None


def register(subparsers: Any) -> None:
    """Add the ``bound`` subcommand."""
    p = subparsers.add_parser(
        "bound", help="oracle lower bound on the views needed (reads the ground truth)",
        description="Minimum number of views (start view included) whose union reaches each "
                    "coverage level, by exact partial set cover over a lattice of viewpoints. "
                    "Uses the ground truth; connectivity and path length are ignored.")
    p.add_argument("--scene", required=True, help="built-in scene name (S1..S4) or YAML path")
    p.add_argument("--levels", default="0.9,0.95",
                   help="comma-separated coverage levels (default: 0.9,0.95)")
    p.add_argument("--spacing", type=float, default=0.5,
                   help="lattice spacing of candidate positions [units] (default 0.5)")
    p.add_argument("--headings", type=int, default=16,
                   help="candidate headings per position (default 16)")
    p.add_argument("--clearance", type=float, default=0.25,
                   help="robot clearance radius [units] (default 0.25)")
    p.add_argument("--fov", type=float, default=120.0,
                   help="camera field of view [deg] (default 120)")
    p.add_argument("--range", dest="cam_range", type=float, default=8.0,
                   help="camera range [units] (default 8)")
    p.add_argument("--time-limit", type=float, default=60.0,
                   help="HiGHS's own wall-clock limit per level [s] (default 60)")
    p.add_argument("--node-limit", type=int, default=None,
                   help="HiGHS's branch-and-bound node limit per level (default none)")
    p.add_argument("--lagrange-iterations", type=int, default=300,
                   help="subgradient steps of the Lagrangian lower bound (default 300; 0 off)")
    p.add_argument("--json", default=None, help="also write the result as JSON here")
    p.set_defaults(func=run)


def format_table(b: OracleBound) -> str:
    """The bound as a plain-text table."""
    st = b.stats
    lines = [f"{GROUND_TRUTH_NOTE}",
             f"scene {b.scene} ({b.scene_hash}): {st['n_free']} free cells, start view sees "
             f"{st['start_cells']}; {st['candidates']} candidates "
             f"({st['positions']} positions x {b.settings['headings']} headings), "
             f"{st['candidates_after_pruning']} after dominance pruning, "
             f"{st['elements']} merged elements",
             f"{'level':>6} {'best':>5} {'lower':>5} {'opt':>4} {'greedy':>6} {'source':>7} "
             f"{'bound by':>10} {'status':>10} {'solve[s]':>8}"]

    def s(v: object) -> str:
        return "-" if v is None else str(v)

    for lb in b.levels:
        lines.append(f"{lb.level:>6.3f} {s(lb.best_views):>5} {s(lb.lower_bound):>5} "
                     f"{'yes' if lb.optimal else 'no':>4} {s(lb.greedy_views):>6} "
                     f"{lb.source:>7} {lb.lower_bound_source:>10} {lb.status:>10} "
                     f"{lb.solve_time_s:>8.1f}")
    lines.append("best: views of the best cover found; lower: proven lower bound; both count "
                 "the start view. time limit is HiGHS's own.")
    return "\n".join(lines) + "\n"


#: OracleOptions and Camera fields -> the flags that set them.
_FLAGS = {"levels": "--levels", "spacing": "--spacing", "headings": "--headings",
          "clearance": "--clearance", "time_limit": "--time-limit", "node_limit": "--node-limit",
          "lagrange_iterations": "--lagrange-iterations", "range": "--range", "fov": "--fov"}


def validate(args: argparse.Namespace) -> tuple[Scene, OracleOptions]:
    """Check every input of ``bound`` before any work (nothing is written)."""
    if args.json is not None:
        check_output_file(args.json, flag="--json")
    scene = load_scene(args.scene)
    with as_flag("--fov"):
        check_real(args.fov, "fov", low=0.0, low_open=True, high=360.0)
    with as_flag(_FLAGS):
        camera = Camera(fov=math.radians(args.fov), range=args.cam_range)
        options = OracleOptions(levels=_levels(args.levels), spacing=args.spacing,
                                headings=args.headings, camera=camera,
                                clearance=args.clearance, time_limit=args.time_limit,
                                node_limit=args.node_limit,
                                lagrange_iterations=args.lagrange_iterations)
    with as_flag("--clearance"):  # the oracle builds it again; its limits are checked now
        MotionModel(scene.width, scene.height, scene.resolution, args.clearance)
    positions = math.ceil(scene.width / args.spacing) * math.ceil(scene.height / args.spacing)
    limit = active_limits().max_candidates
    if positions * args.headings > limit:
        raise ConfigError(f"{positions} positions at spacing {args.spacing:g} x "
                          f"{args.headings} headings = {positions * args.headings} candidates, "
                          f"above the limit of {limit} (Limits.max_candidates)",
                          source="--spacing")
    return scene, options


def run(args: argparse.Namespace) -> int:
    """Compute and print the bound."""
    scene, options = validate(args)
    b = oracle_bound(scene, options=options)
    sys.stdout.write(format_table(b))
    if args.json is not None:
        write_json_atomic(args.json, b.to_dict())
    return 0
