"""Tune the ``hqc`` planner's free parameters on the tuning scenes (never on S1-S4).

The paper gives no values for its lambdas, gamma, decode tables or feature definitions. This
script scores candidate settings on ``benchmarks/tuning_scenes/*.yaml`` (scenes made for
tuning, disjoint from S1-S4) and prints a ranked table.

Objective (higher is better): mean over scenes and seeds of the coverage after ``--views``
views, minus ``0.002`` per view needed to reach 90 % coverage (``--views`` + 1 when not
reached); a tie-breaker favouring fast exploration.

Search: ``--mode grid`` runs the named grid below (one axis at a time around the defaults,
then the product of the best values is printed); ``--mode random --trials N`` samples the
whole space. ``--optimizer exact`` (default, fast: the exact ground state of H is sampled)
or ``adaptive-spsa`` (the full VQE).

Examples
--------
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/tune_hqc.py --seeds 0 1 --views 16
    .venv/bin/python benchmarks/tune_hqc.py --axis steps --optimizer adaptive-spsa
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.loop.explore import explore
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene

HERE = Path(__file__).resolve().parent
SCENES = sorted((HERE / "tuning_scenes").glob("*.yaml"))

OFFSETS = (math.pi / 4, -math.pi / 8, math.pi / 8, 0.0)  # the planner's default offsets

# one axis at a time around the defaults; each value is a partial options mapping
AXES: dict[str, list[dict[str, Any]]] = {
    "steps": [{"decode": {"steps": list(s), "offsets": list(OFFSETS)}} for s in
              ((1.0, 2.0, 3.0, 4.0), (1.5, 3.0, 4.5, 6.0), (2.0, 4.0, 6.0, 8.0))],
    "margin": [{"features": {"margin": v}} for v in (0.0, 1.0, 2.0)],
    "unknown_decay": [{"features": {"unknown_decay": v}} for v in (None, 1.0, 2.0, 4.0)],
    "l_orient_x": [{"weights": {"l_orient_x": v}} for v in (0.1, 0.3, 0.6)],
    "l_coh": [{"weights": {"l_coh": v, "l_coh_x": v / 2}} for v in (0.05, 0.2, 0.5)],
    "l_orient": [{"weights": {"l_orient": v}} for v in (1.0, 2.0, 4.0)],
    "l_dir": [{"weights": {"l_dir": v, "l_diag": v}} for v in (0.5, 1.0, 2.0)],
    "target": [{"features": {"target": v}} for v in ("best_gain", "mean_bearing")],
}


def merge(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    """Recursive dict merge (``b`` wins)."""
    out = dict(a)
    for k, v in b.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def score(options: dict[str, Any], *, seeds: list[int], views: int,
          scenes: list[Path]) -> dict[str, Any]:
    """Run every scene x seed and return the objective and its parts."""
    covs, v90 = [], []
    for path in scenes:
        scene = load_scene(path)
        for seed in seeds:
            planner = make_planner("hqc", options)
            ep = explore(scene, planner, max_views=views, seed=seed, coverage_target=1.0,
                         stall_views=None)
            c = [v.coverage for v in ep.views]
            covs.append(c[-1])
            v90.append(next((i + 1 for i, x in enumerate(c) if x >= 0.9), views + 1))
    cov = float(np.mean(covs))
    return {"objective": cov - 0.002 * float(np.mean(v90)), "coverage": cov,
            "views_to_90": float(np.mean(v90))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1], help="episode seeds")
    ap.add_argument("--views", type=int, default=16, help="views per episode")
    ap.add_argument("--optimizer", default="exact", help="hqc optimizer to tune with")
    ap.add_argument("--iterations", type=int, default=150, help="optimizer iterations")
    ap.add_argument("--mode", choices=("grid", "random"), default="grid",
                    help="one-axis grid or random search")
    ap.add_argument("--axis", nargs="*", default=None,
                    help="grid axes to run (default all; none given: only the base)")
    ap.add_argument("--trials", type=int, default=10, help="random-search trials")
    ap.add_argument("--search-seed", type=int, default=0, help="random-search generator seed")
    ap.add_argument("--base", default="{}", help="JSON options every candidate starts from")
    ap.add_argument("--scenes", nargs="*", default=None, help="tuning scene files")
    args = ap.parse_args()
    scenes = [Path(s) for s in args.scenes] if args.scenes else SCENES
    base = merge({"optimizer": args.optimizer, "iterations": args.iterations,
                  "reference_ground": False}, json.loads(args.base))
    candidates: list[tuple[str, dict[str, Any]]] = [("base", base)]
    if args.mode == "grid":
        for axis in list(AXES) if args.axis is None else args.axis:
            for i, part in enumerate(AXES[axis]):
                candidates.append((f"{axis}[{i}]={json.dumps(part)}", merge(base, part)))
    else:
        rng = np.random.default_rng(args.search_seed)
        for t in range(args.trials):
            part: dict[str, Any] = {}
            for axis in AXES:
                part = merge(part, AXES[axis][int(rng.integers(len(AXES[axis])))])
            candidates.append((f"trial{t}={json.dumps(part)}", merge(base, part)))
    rows = []
    for name, opts in candidates:
        t0 = time.perf_counter()
        s = score(opts, seeds=args.seeds, views=args.views, scenes=scenes)
        rows.append((s["objective"], name, s))
        print(f"{s['objective']:.4f}  cov {s['coverage']:.3f}  v90 {s['views_to_90']:.1f}  "
              f"{time.perf_counter() - t0:5.1f}s  {name}", flush=True)
    print("\nranked:")
    for obj, name, s in sorted(rows, key=lambda r: -r[0]):
        print(f"{obj:.4f}  cov {s['coverage']:.3f}  v90 {s['views_to_90']:.1f}  {name}")
    if args.mode == "grid":
        best: dict[str, Any] = base
        for axis in list(AXES) if args.axis is None else args.axis:
            scored = [r for r in rows if r[1].startswith(axis + "[")]
            if scored:
                top = max(scored, key=lambda r: r[0])
                best = merge(best, json.loads(top[1].split("=", 1)[1]))
        print("\nbest per axis combined:", json.dumps(best))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
