"""Team makespan diagnosis on the tuning scenes (T1-T3, random starts): is the team cost's
travel term (every robot's move summed, while a round takes its longest move) why
``independent`` reaches 95 % coverage sooner than the joint planners?

Prints, per arm and team size, the medians over (scene, seed) of the makespan to 95 %, the
rounds to 95 %, the mean round time (longest move) and mean move of the rounds up to 95 %, and
the total path; then each arm's paired difference to ``independent`` in makespan to 95 %
(median and mean of the per-(scene, seed) differences, with a paired bootstrap interval over
the (scene, seed) pairs). Tuning split only: never S1-S4, the shipped maps or held-out scenes.

    PYTHONPATH=src python benchmarks/tune_team.py [--seeds 8] [--robots 2 4] [--out FILE.jsonl]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.experiments.scenes import parse_generated, resolve_scene
from hqcnbv.experiments.splits import TUNING_SEEDS
from hqcnbv.loop import explore_team
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene

SCENES = ("T1", "T2", "T3")
OBJECTIVE_EXACT = {"formulation": "objective", "objective": {"solver": "exact"}}
ARMS: dict[str, tuple[str, dict[str, Any]]] = {
    "independent": ("independent", {}),
    "independent-objective": ("independent", {"planner": "hqc", "options": OBJECTIVE_EXACT}),
    "coordinated": ("coordinated", {}),
    "coordinated-greedy": ("coordinated-greedy", {}),
    "coordinated-pairmax": ("coordinated", {"travel": "pairmax"}),
    "joint-exact": ("joint-exact", {}),
    "joint-exact-pairmax": ("joint-exact", {"travel": "pairmax"}),
    # travel weighed 3x (lambda_m 0.45 instead of 0.15) in every robot's u_i
    "coordinated-lambda3": ("coordinated", {"lambda_m": 0.45}),
}
LEVEL = 0.95


def tuning_scene(ref: str) -> Any:
    """T1-T3 or a generated scene of the tuning seed range; anything else is refused."""
    if ref in SCENES:
        return load_scene(f"benchmarks/tuning_scenes/{ref}.yaml")
    if ref.startswith("gen:") and parse_generated(ref)[1] in TUNING_SEEDS:
        return resolve_scene(ref, None)
    raise SystemExit(f"{ref!r} is not a tuning scene (T1-T3 or gen:KIND:SEED with SEED in "
                     f"{TUNING_SEEDS.start}..{TUNING_SEEDS.stop - 1})")


def measure(scene: Any, planner: str, options: dict[str, Any], k: int, seed: int,
            max_rounds: int) -> dict[str, Any]:
    """One team episode's makespan figures (random starts of master seed ``seed``)."""
    t0 = time.perf_counter()
    if "lambda_m" in options:
        from hqcnbv.planners.hqc.objective.options import ObjectiveOptions
        from hqcnbv.planners.team.joint import CoordinatedPlanner

        team: Any = CoordinatedPlanner(objective=ObjectiveOptions(lambda_m=options["lambda_m"]))
    else:
        team = make_planner(planner, options)
    ep = explore_team(scene, team, robots=k, starts="random", max_views=max_rounds,
                      seed=seed)
    assert ep.team is not None
    rounds = ep.team.rounds
    upto = next((i for i, r in enumerate(rounds) if r.coverage >= LEVEL), len(rounds) - 1)
    moves = [ep.views[v].step_length for r in rounds[1:upto + 1] for v in r.views if v >= 0]
    return {"makespan95": ep.team.makespan_to(LEVEL), "makespan90": ep.team.makespan_to(0.9),
            "rounds95": upto,
            "round_time": float(np.mean([r.time for r in rounds[1:upto + 1]])) if upto else 0.0,
            "move": float(np.mean(moves)) if moves else 0.0,
            "total_path": float(ep.total_path_length), "coverage": float(ep.final_coverage),
            "wall_s": time.perf_counter() - t0}


def paired(a: list[float], b: list[float], *, n_boot: int = 10000,
           seed: int = 0) -> tuple[float, float, tuple[float, float]]:
    """Median and mean of ``a - b`` and the 95 % percentile bootstrap interval of the mean
    (resampling the pairs)."""
    d = np.asarray(a) - np.asarray(b)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, d.size, size=(n_boot, d.size))
    means = d[idx].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return float(np.median(d)), float(d.mean()), (float(lo), float(hi))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--robots", type=int, nargs="+", default=[2, 4])
    ap.add_argument("--arms", nargs="+", default=list(ARMS))
    ap.add_argument("--max-rounds", type=int, default=80)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--scenes", nargs="+", default=list(SCENES),
                    help="T1-T3 or generated tuning-range references (gen:KIND:SEED[:WxH])")
    args = ap.parse_args()
    scenes = {n: tuning_scene(n) for n in args.scenes}
    rows: list[dict[str, Any]] = []
    for k in args.robots:
        for arm in args.arms:
            planner, options = ARMS[arm]
            for name, scene in scenes.items():
                for seed in range(args.first_seed, args.first_seed + args.seeds):
                    r = {"arm": arm, "robots": k, "scene": name, "seed": seed,
                         **measure(scene, planner, options, k, seed, args.max_rounds)}
                    rows.append(r)
                    if args.out:
                        with args.out.open("a") as f:
                            f.write(json.dumps(r) + "\n")
    if args.out:  # every row of the file, earlier runs included
        rows = [json.loads(line) for line in args.out.read_text().splitlines()]
    for metric in ("makespan90", "makespan95"):
        report(rows, metric)


def report(rows: list[dict[str, Any]], metric: str = "makespan95") -> None:
    """Print the medians and the paired differences to ``independent`` in ``metric``
    (``makespan95`` or ``makespan90``)."""
    keys = ("makespan90", "makespan95", "rounds95", "round_time", "move", "total_path")
    for k in sorted({r["robots"] for r in rows}):
        print(f"\nK = {k}: medians over (scene, seed)")
        print(f"{'arm':24s} {'n':>3s} {'reached':>7s} " + " ".join(f"{c:>11s}" for c in keys)
              + f" {'wall s':>7s}")
        arms = list(dict.fromkeys(r["arm"] for r in rows if r["robots"] == k))
        by = {a: {(r["scene"], r["seed"]): r for r in rows if r["robots"] == k
                  and r["arm"] == a} for a in arms}
        for a in arms:
            rs = list(by[a].values())
            ok = [r for r in rs if r[metric] is not None]
            med = [np.median([r[c] for r in ok if r.get(c) is not None]) if ok else float("nan")
                   for c in keys]
            print(f"{a:24s} {len(rs):3d} {len(ok):7d} " + " ".join(f"{v:11.2f}" for v in med)
                  + f" {np.median([r['wall_s'] for r in rs]):7.2f}")
        if "independent" not in by:
            continue
        print(f"K = {k}: {metric} minus independent's, paired over (scene, seed) reached by "
              "both")
        for a in arms:
            if a == "independent":
                continue
            common = [p for p in by[a] if p in by["independent"]
                      and by[a][p][metric] is not None
                      and by["independent"][p][metric] is not None]
            if not common:
                continue
            med, mean, (lo, hi) = paired([by[a][p][metric] for p in common],
                                         [by["independent"][p][metric] for p in common])
            print(f"  {a:24s} n={len(common):2d} median {med:+8.2f}  mean {mean:+8.2f}  "
                  f"95 % [{lo:+.2f}, {hi:+.2f}]")
        print(f"K = {k}: {metric} of travel pairmax minus travel sum, paired")
        for a in arms:
            base = a.removesuffix("-pairmax")
            if a == base or base not in by:
                continue
            common = [p for p in by[a] if p in by[base] and by[a][p][metric] is not None
                      and by[base][p][metric] is not None]
            if common:
                med, mean, (lo, hi) = paired([by[a][p][metric] for p in common],
                                             [by[base][p][metric] for p in common])
                print(f"  {a:24s} n={len(common):2d} median {med:+8.2f}  mean {mean:+8.2f}  "
                      f"95 % [{lo:+.2f}, {hi:+.2f}]")


if __name__ == "__main__":
    main()
