"""Tuning harness of the objective formulation's defaults (tuning scenes T1-T3 only).

Never S1-S4: every run here is on ``benchmarks/tuning_scenes`` T1-T3, from the scene's own
start and from random start poses drawn on them (``--starts``; the exact control is
deterministic, so new starts are what gives it more than one trajectory per scene). Each
configuration is compared with ``greedy`` on the same starts and seeds: coverage after
``--views`` views and path length to 90 % coverage, paired.

    python benchmarks/tune_objective.py --grid lambda_m=0.05,0.1,0.2 --solver exact
    python benchmarks/tune_objective.py --set cvar_alpha=0.1 --set readout=lowest --seeds 3
    python benchmarks/tune_objective.py --solver exact --grid "ring_radii=[2,4];[1.5,3,5]"

Options under ``objective`` are set with ``--set KEY=VALUE`` / ``--grid KEY=V1,V2`` (``;``
between values that hold commas); the planner-level ones (``readout``, ``optimizer``,
``iterations``, ``layers``, ``shots``, ``ansatz``, ``optimizer_options``) go to the planner.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy import ndimage

from hqcnbv.experiments.bootstrap import paired_difference
from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.world import Pose, load_scene
from hqcnbv.world.scenemodel import Scene

HERE = Path(__file__).parent / "tuning_scenes"
PLANNER_KEYS = {"readout", "optimizer", "iterations", "layers", "shots", "ansatz",
                "optimizer_options", "engine", "engine_options", "init_scale"}


def start_poses(scene: Scene, n: int, seed: int) -> list[Pose]:
    """The scene's start, then ``n - 1`` random poses at least 0.75 units from every
    obstacle and 1 unit from the border (one generator per scene and seed)."""
    res = scene.resolution
    clear = ndimage.distance_transform_edt(~scene.occupancy) * res
    rows, cols = np.nonzero(clear >= 0.75)
    x, y = (cols + 0.5) * res, (rows + 0.5) * res
    ok = (x >= 1.0) & (x <= scene.width - 1.0) & (y >= 1.0) & (y <= scene.height - 1.0)
    rows, cols = rows[ok], cols[ok]
    rng = np.random.default_rng([seed, n])
    out = [scene.start]
    for k in rng.choice(rows.size, size=n - 1, replace=False):
        out.append(Pose(float((cols[k] + 0.5) * res), float((rows[k] + 0.5) * res),
                        float(rng.uniform(-math.pi, math.pi))))
    return out


def options_of(settings: dict[str, Any]) -> dict[str, Any]:
    """Planner options of the objective formulation from flat ``KEY: VALUE`` settings."""
    opts: dict[str, Any] = {"formulation": "objective", "objective": {}}
    for k, v in settings.items():
        if k in PLANNER_KEYS:
            opts[k] = v
        else:
            opts["objective"][k] = v
    return opts


def run(planner: str, options: dict[str, Any], scenes: list[str], starts: int, seeds: int,
        views: int) -> dict[str, list[float]]:
    """Coverage after ``views`` views and path to 90 % (NaN if never) per run."""
    cov: list[float] = []
    p90: list[float] = []
    rate: list[float] = []
    for name in scenes:
        base = load_scene(HERE / f"{name}.yaml")
        for start in start_poses(base, starts, 0):
            scene = load_scene(HERE / f"{name}.yaml", start=start)
            for seed in range(seeds):
                ep = explore(scene, make_planner(planner, options), max_views=3 * views,
                             seed=seed)
                cov.append(ep.coverage_after(views))
                k = ep.views_to(0.9)
                p90.append(ep.views[k - 1].path_length if k else math.nan)
                st = [v.diagnostics for v in ep.views[1:views]
                      if "decision_is_argmin" in v.diagnostics]
                rate.append(float(np.mean([d["decision_is_argmin"] for d in st]))
                            if st else math.nan)
    return {"coverage": cov, "p90": p90, "rate": rate}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="+", default=["T1", "T2", "T3"])
    ap.add_argument("--starts", type=int, default=4, help="start poses per scene")
    ap.add_argument("--seeds", type=int, default=1, help="seeds per start")
    ap.add_argument("--views", type=int, default=16, help="view budget compared")
    ap.add_argument("--solver", default=None, help="objective.solver")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,...")
    args = ap.parse_args(argv)
    if any(s.upper().startswith("S") for s in args.scenes):
        ap.error("tune on the tuning scenes only (T1-T3), never S1-S4")
    fixed = {k: yaml.safe_load(v) for k, _, v in (s.partition("=") for s in args.set)}
    if args.solver:
        fixed["solver"] = args.solver
    axes = [(k, [yaml.safe_load(x) for x in v.split(";" if ";" in v else ",")])
            for k, _, v in (g.partition("=") for g in args.grid)]
    t = time.perf_counter()
    ref = run("greedy", {}, args.scenes, args.starts, args.seeds, args.views)
    print(f"greedy: coverage {100 * np.mean(ref['coverage']):.1f} %, path to 90 % "
          f"{np.nanmean(ref['p90']):.1f} ({time.perf_counter() - t:.0f} s)", flush=True)
    for values in itertools.product(*[v for _, v in axes]) if axes else [()]:
        settings = {**fixed, **{k: v for (k, _), v in zip(axes, values, strict=True)}}
        t = time.perf_counter()
        r = run("hqc", options_of(settings), args.scenes, args.starts, args.seeds, args.views)
        dc = paired_difference(r["coverage"], ref["coverage"])
        dp = paired_difference(r["p90"], ref["p90"])
        print(f"{json.dumps(settings)}: coverage {100 * np.mean(r['coverage']):.1f} % "
              f"(vs greedy {dc.fmt(1, 100, ' pp', signed=True) if dc else 'n/a'}), path to "
              f"90 % {np.nanmean(r['p90']):.1f} (vs greedy "
              f"{dp.fmt(1, signed=True) if dp else 'n/a'}), decision = argmin "
              f"{np.nanmean(r['rate']):.2f} ({time.perf_counter() - t:.0f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
