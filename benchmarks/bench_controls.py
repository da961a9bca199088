"""The count behind the random control at equal time: uniform draws per circuit evaluation.

The objective formulation's in-step controls compare the circuit's decision with the best of
``N`` uniformly random used codes at three budgets (``planners/hqc/objective/controls.py``).
The third, *equal time*, is ``N = evaluations x draws_per_evaluation_time``: budgets are counts
so that runs stay deterministic, and this benchmark measures the count on this machine:

- the circuit's time per cost evaluation, the median over the planning steps of objective
  episodes on the tuning scenes T1-T3 (statevector engine, default options) of each step's
  optimisation time divided by its evaluation count;
- the time of one uniform draw of a used code and its ``J`` lookup, the best of a large batch
  of draws timed on those steps' cost tables (the random-shots control's own work).

It prints both, their ratio (the count), and the option's current default beside it. Tuning
scenes only.

    python benchmarks/bench_controls.py                 # 3 scenes x 2 seeds, 20 views
    python benchmarks/bench_controls.py --seeds 1 --views 10
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.loop import explore
from hqcnbv.planners import make_planner
from hqcnbv.planners.hqc.objective.controls import DRAWS_PER_EVALUATION_TIME
from hqcnbv.world import load_scene

ROOT = Path(__file__).resolve().parent
TUNING = ROOT / "tuning_scenes"


def step_records(scene: str, seed: int, views: int) -> list[tuple[float, int, Any]]:
    """Per planning step: (optimisation time [s], evaluations, the step's cost table)."""
    planner = make_planner("hqc", {"formulation": "objective"})
    out: list[tuple[float, int, Any]] = []

    def record(_: int, view: Any) -> None:
        d = view.diagnostics or {}
        t = (d.get("timings") or {}).get("optimisation_time_s")
        n = (d.get("solve") or {}).get("n_evaluations")
        cost = planner.step.last_cost
        if t is not None and n and cost is not None:
            out.append((float(t), int(n), cost))

    explore(load_scene(TUNING / f"{scene}.yaml"), planner, max_views=views, seed=seed,
            callback=record)
    return out


def draw_time(cost: Any, draws: int, rng: np.random.Generator, repeats: int = 5) -> float:
    """Seconds per uniform draw of a used code and its ``J`` lookup (best of ``repeats``)."""
    used = np.flatnonzero(cost.used_codes())
    j = np.asarray(cost.j, dtype=np.float64)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        idx = rng.integers(0, used.size, size=draws)
        float(j[used[idx]].min())
        best = min(best, time.perf_counter() - t0)
    return best / draws


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--views", type=int, default=20)
    ap.add_argument("--draws", type=int, default=1 << 18, help="draws per timed batch")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    per_eval: list[float] = []
    per_draw: list[float] = []
    for scene in ("T1", "T2", "T3"):
        for seed in range(args.seeds):
            for t, n, cost in step_records(scene, seed, args.views):
                per_eval.append(t / n)
                per_draw.append(draw_time(cost, args.draws, rng))
    e, d = statistics.median(per_eval), statistics.median(per_draw)
    print(f"steps: {len(per_eval)} (T1-T3 x {args.seeds} seeds, {args.views} views)")
    print(f"circuit time per cost evaluation, median: {1e6 * e:.1f} us")
    print(f"uniform draw + J lookup, median: {1e9 * d:.1f} ns")
    print(f"draws per evaluation time: {e / d:.0f} (default draws_per_evaluation_time: "
          f"{DRAWS_PER_EVALUATION_TIME})")


if __name__ == "__main__":
    main()
