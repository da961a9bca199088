"""Planning time per view of the classical planners on S1 and S4.

For every planner and scene one episode is run (seed 0, coverage target 0.95, at most
``--max-views`` views); the table gives the median and 90th percentile of
``View.plan_time_s`` (wall time), the median process CPU time of the same calls, and the
median number of frontiers / candidates the planner evaluated per view (from its
diagnostics). Target (frontier-baseline issue): ``frontier`` within 20 ms median per view on
S4. The reference measured in the same run is one ``reachable_distances`` call on the final
map of the episode (the shortest-path field every planner here starts from).

Run: ``.venv/bin/python benchmarks/bench_planners.py [--planners frontier,greedy,rhnbv]``

``--evaluate`` instead runs every planner on ``--eval-scenes`` with ``--seeds`` (coverage
target 1.0, so that episodes end by the planner finishing, stalling or the view budget) and
prints coverage after 11, 13, 16 and 56 views (the paper's reference points), views to 90 %,
path length and how the episode ended.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from hqcnbv.loop import explore, replay
from hqcnbv.motion import MotionModel
from hqcnbv.planners import (
    Observation,
    Planner,
    PlanningContext,
    Proposal,
    make_planner,
    planner_names,
)
from hqcnbv.planners.paths import reachable_distances
from hqcnbv.world import load_scene

DEFAULT = ("frontier", "greedy", "rhnbv")
COUNT_KEYS = ("n_frontiers", "n_candidates")
TARGETS_MS = {("frontier", "S4"): 20.0}


class _CpuTimed:
    """Delegates to a planner and records the process CPU time of every ``plan`` call [s].

    On a machine shared with other jobs the wall time (``View.plan_time_s``) includes waiting
    for a core; the CPU time does not.
    """

    def __init__(self, planner: Planner):
        self.inner = planner
        self.name = planner.name
        self.options = planner.options
        self.cpu: list[float] = []

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self.inner.reset(context, rng)

    def plan(self, obs: Observation) -> Proposal:
        t = time.process_time()
        out = self.inner.plan(obs)
        self.cpu.append(time.process_time() - t)
        return out


def _field_ms(scene_name: str, episode: object, repeats: int = 5) -> float:
    scene = load_scene(scene_name)
    world = replay(scene, episode)[-1]  # type: ignore[arg-type]
    motion = MotionModel(scene.width, scene.height, scene.resolution, 0.25)
    v = episode.views[-1]  # type: ignore[attr-defined]
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        reachable_distances(world.map, (v.x, v.y), motion)
        ts.append(time.perf_counter() - t)
    return 1e3 * statistics.median(ts)


def evaluate(names: list[str], scenes: list[str], seeds: list[int], max_views: int) -> None:
    """Coverage milestones of each planner on each scene and seed (see the module notes)."""
    header = (f"{'planner':10s} {'scene':5s} {'seed':>4s} {'c@11':>6s} {'c@13':>6s} "
              f"{'c@16':>6s} {'c@56':>6s} {'final':>6s} {'views':>5s} {'v->90%':>6s} "
              f"{'path':>7s} {'fallbk':>6s}  terminated_by")
    print(header)
    print("-" * len(header))
    for name in names:
        for scene_name in scenes:
            scene = load_scene(scene_name)
            for seed in seeds:
                ep = explore(scene, make_planner(name), coverage_target=1.0,
                             max_views=max_views, seed=seed)
                v90 = ep.views_to(0.9)
                cov = " ".join(f"{ep.coverage_after(n):6.3f}" for n in (11, 13, 16, 56))
                print(f"{name:10s} {scene_name:5s} {seed:4d} {cov} {ep.final_coverage:6.3f} "
                      f"{len(ep.views):5d} {v90 if v90 is not None else '-':>6} "
                      f"{ep.total_path_length:7.1f} {sum(v.fallback for v in ep.views):6d}  "
                      f"{ep.terminated_by}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planners", default=",".join(DEFAULT),
                    help="comma-separated planner names (unregistered ones are skipped)")
    ap.add_argument("--scenes", default="S1,S4", help="comma-separated scene names")
    ap.add_argument("--max-views", type=int, default=60, help="view budget per episode")
    ap.add_argument("--evaluate", action="store_true",
                    help="run the coverage evaluation instead of the timing table")
    ap.add_argument("--eval-scenes", default="S1,S2,S3,S4",
                    help="scenes of the evaluation (comma-separated)")
    ap.add_argument("--seeds", default="0,1,2", help="seeds of the evaluation (comma-separated)")
    ap.add_argument("--eval-max-views", type=int, default=100,
                    help="view budget per evaluation episode")
    args = ap.parse_args()
    known = set(planner_names())
    names = [n for n in args.planners.split(",") if n]
    skipped = [n for n in names if n not in known]
    names = [n for n in names if n in known]
    if skipped:
        print(f"skipped (not registered): {', '.join(skipped)}")
    if args.evaluate:
        evaluate(names, args.eval_scenes.split(","), [int(s) for s in args.seeds.split(",")],
                 args.eval_max_views)
        return
    print(f"load average (1, 5, 15 min): {os.getloadavg()} on {os.cpu_count()} cores")
    header = (f"{'planner':10s} {'scene':5s} {'views':>5s} {'median ms':>9s} {'p90 ms':>7s} "
              f"{'cpu ms':>7s} {'evaluated/view':>14s} {'field ms':>8s} {'coverage':>8s}  "
              "target (median)")
    print(header)
    print("-" * len(header))
    for name in names:
        for scene_name in args.scenes.split(","):
            timed = _CpuTimed(make_planner(name))
            ep = explore(load_scene(scene_name), timed, max_views=args.max_views, seed=0)
            cpu = 1e3 * statistics.median(timed.cpu) if timed.cpu else float("nan")
            times = [v.plan_time_s for v in ep.views[1:]]
            if not times:
                continue
            med = 1e3 * statistics.median(times)
            p90 = 1e3 * float(np.percentile(times, 90))
            counts = [next((v.diagnostics[k] for k in COUNT_KEYS if k in v.diagnostics), None)
                      for v in ep.views[1:]]
            cnt = [c for c in counts if isinstance(c, int | float)]
            evaluated = f"{statistics.median(cnt):g}" if cnt else "-"
            target = TARGETS_MS.get((name, scene_name))
            verdict = "" if target is None else (
                f"<= {target:g} ms: {'ok' if med <= target else 'MISSED'}")
            print(f"{name:10s} {scene_name:5s} {len(ep.views):5d} {med:9.1f} {p90:7.1f} "
                  f"{cpu:7.1f} {evaluated:>14s} {_field_ms(scene_name, ep):8.1f} "
                  f"{ep.final_coverage:8.3f}  {verdict}")


if __name__ == "__main__":
    main()
