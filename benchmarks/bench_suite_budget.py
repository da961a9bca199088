"""Does the default reproduction, held-out experiment included, fit 15 minutes on 2 cores?

Counts the tasks of `hqcnbv reproduce` per experiment and cost class (planner, engine, the
hash of all options, scene), runs ONE full task per class (seed 0, its real view budget,
in-process), and estimates each experiment's compute time as that task's wall time times
the class's task count; the wall time on W workers is the sum divided by W. Tasks shared
between experiments are counted once, with the first experiment of the table that uses them.

On a machine shared with other jobs the absolute times are inflated. A stored full
reproduction's measured time (--reference-s: 260.2 s, half the 520.4 s of CPU that
docs/reproduction/REPORT.md's "CPU time by experiment" gives E1-E6 and T, i.e. their time on
2 cores kept busy) calibrates them: the estimate of those same
experiments measured now gives the slowdown factor, and the other experiments are scaled by
it (--only: sample only those experiments, no calibration).

    .venv/bin/python benchmarks/bench_suite_budget.py [--workers 2] [--reference-s 260.2]
        [--only H] [--max-classes N]
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

from hqcnbv.experiments import build_tasks, default_suite, execute_task
from hqcnbv.experiments.experiment_table import BOUND_PLANNER
from hqcnbv.experiments.tasks import SUITE_BUDGET_S, TaskSpec, config_hash

TARGET_S = SUITE_BUDGET_S
#: The experiments of the stored reproduction whose measured wall time calibrates the estimate.
REFERENCE_EXPS = ("E1", "E2", "E3", "E4", "E5", "E6", "T")


def cost_class(t: TaskSpec) -> tuple[str, str, str, str]:
    """(planner, engine, a hash of all options, scene): arms that differ in any option (the
    objective formulation's solvers, say) are timed apart."""
    o = t.config.get("options") or {}
    return (t.planner, str(o.get("engine", "")), config_hash(o)[:8], t.scene)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--reference-s", type=float, default=260.2,
                    help="measured time of the paper's experiments (E1-E6, T) on the workers [s]")
    ap.add_argument("--only", default=None, help="comma-separated experiment ids to sample")
    ap.add_argument("--max-classes", type=int, default=None, help="sample at most N classes")
    args = ap.parse_args()
    suite = default_suite()
    tasks = build_tasks(suite)
    first_exp = {t.id: t.memberships[0][0] for t in tasks}
    classes: dict[tuple[str, tuple[str, str, str, str]], list[TaskSpec]] = defaultdict(list)
    for t in tasks:
        classes[(first_exp[t.id], cost_class(t))].append(t)
    per_exp_tasks: dict[str, int] = defaultdict(int)
    for (exp, _), ts in classes.items():
        per_exp_tasks[exp] += len(ts)
    print(f"default suite: {len(tasks)} tasks; per experiment (shared tasks counted once): "
          + ", ".join(f"{e} {n}" for e, n in per_exp_tasks.items()))
    only = set(args.only.split(",")) if args.only else None
    execute_task("warm", dict(next(t for t in tasks if t.planner == "hqc").config)
                 | {"max_views": 2})
    est: dict[str, float] = defaultdict(float)
    sampled = 0
    for (exp, key), ts in sorted(classes.items()):
        if only and exp not in only:
            continue
        if args.max_classes is not None and sampled >= args.max_classes:
            break
        t = min(ts, key=lambda x: x.seed_index)
        if key[0] == BOUND_PLANNER:
            t0 = time.perf_counter()
            execute_task("bench", dict(t.config))
            wall = time.perf_counter() - t0
        else:
            t0 = time.perf_counter()
            rec = execute_task("bench", dict(t.config))
            wall = time.perf_counter() - t0
            if rec["status"] != "ok":
                print(f"  {exp} {key}: FAILED {rec['error']['message'][:80]}")
                continue
        sampled += 1
        est[exp] += wall * len(ts)
        print(f"  {exp:3s} {'/'.join(k for k in key[:3] if k):28s} {key[3]:22s} "
              f"{wall:6.2f} s x {len(ts):3d} tasks", flush=True)
    w = max(1, args.workers)
    for exp, s in est.items():
        print(f"ESTIMATED {exp}: {s:7.1f} s compute, {s / w:7.1f} s wall on {w} workers")
    paper = sum(v for k, v in est.items() if k in REFERENCE_EXPS)
    rest = sum(v for k, v in est.items() if k not in REFERENCE_EXPS)
    total = (paper + rest) / w
    print(f"ESTIMATED (this machine, now): E1-E6+T {paper / w:.0f} s + the rest "
          f"({', '.join(k for k in est if k not in REFERENCE_EXPS)}) {rest / w:.0f} s = "
          f"{total:.0f} s wall = {total / 60:.1f} min (target {TARGET_S / 60:.0f} min)")
    if paper > 0 and not only:
        factor = args.reference_s / (paper / w)
        cal = factor * total
        print(f"CALIBRATED by the measured {args.reference_s:.1f} s of E1-E6+T (factor "
              f"{factor:.2f}): the rest {factor * rest / w:.0f} s, total {cal:.0f} s = "
              f"{cal / 60:.1f} min (ratio to the target {cal / TARGET_S:.2f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
