"""``hqcnbv reproduce``: every experiment of the paper's section 6, resumable, with a report."""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import sys
import time
from typing import Any

from hqcnbv.errors import ConfigError

__all__ = ["register", "run"]


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def register(subparsers: Any) -> None:
    """Add the ``reproduce`` subcommand."""
    p = subparsers.add_parser(
        "reproduce", help="run every experiment of the paper's section 6 and write a report",
        description="Run the experiments of the paper's section 6 (E1-E6 and the timing "
                    "table T) and the held-out experiment H (every planner on generated "
                    "scenes of the held-out seed range and the shipped real maps) as "
                    "independent tasks, write each finished run to DIR/runs/, then rebuild "
                    "DIR/results.csv, DIR/results.parquet, the figures and DIR/REPORT.md. "
                    "Rerunning skips finished runs and retries failed ones.")
    p.add_argument("--out", required=True, metavar="DIR", help="sweep directory (created)")
    p.add_argument("--seeds", type=_positive, default=None,
                   help="seeds per arm and scene (default 10; 2 with --quick)")
    p.add_argument("--master-seed", type=int, default=2025,
                   help="entropy of every run's SeedSequence (default 2025)")
    p.add_argument("--only", default=None, metavar="E1,E5",
                   help="comma-separated experiment ids to run (E1-E6, T, H; default all)")
    p.add_argument("--quick", action="store_true",
                   help="small CI configuration: 2 seeds, 6 views (8 on S4), coarse scenes, "
                        "10 optimiser iterations, a slice of the held-out scenes")
    p.add_argument("--engine", default=None,
                   help="override the hqc engine of every arm except the timing table's "
                        "(statevector, qiskit, aer; default statevector)")
    p.add_argument("--iterations", type=_positive, default=None,
                   help="override the hqc optimiser iterations (default: the planner's, 150)")
    p.add_argument("--workers", type=_positive, default=None,
                   help="local process-pool size (default: CPU count; 1 runs in-process)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="submit the tasks to an existing Dask scheduler (tcp://host:8786)")
    group.add_argument("--dask-local", type=_positive, default=None, metavar="N",
                       help="start a Dask LocalCluster with N single-threaded worker processes")
    p.add_argument("--max-tasks", type=_positive, default=None,
                   help="run at most this many pending tasks in this session (staged runs)")
    p.add_argument("--no-retry-failed", action="store_true",
                   help="do not rerun tasks that failed before")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-report", action="store_true",
                   help="only run the tasks (build the report later with `hqcnbv report DIR`)")
    p.set_defaults(func=run)


def suite_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~hqcnbv.experiments.tasks.SuiteConfig` the options describe."""
    from dataclasses import replace

    from hqcnbv.experiments.tasks import default_suite, quick_suite

    only = tuple(x.strip() for x in (args.only or "").split(",") if x.strip())
    make = quick_suite if args.quick else default_suite
    seeds = args.seeds if args.seeds is not None else (2 if args.quick else 10)
    suite = make(seeds=seeds, master_seed=args.master_seed, only=only)
    if args.engine is not None or args.iterations is not None:
        defaults = {k: dict(v) for k, v in suite.planner_defaults.items()}
        hqc = defaults.setdefault("hqc", {})
        if args.engine is not None:
            hqc["engine"] = args.engine
        if args.iterations is not None:
            hqc["iterations"] = args.iterations
        suite = replace(suite, planner_defaults=defaults)
    if args.master_seed < 0:
        raise ConfigError("must be non-negative", source="--master-seed")
    return suite


def run(args: argparse.Namespace) -> int:
    """Run the sweep, then rebuild the report; exit 1 if some runs failed, 130 if interrupted."""
    from pathlib import Path

    from hqcnbv.cli.report import rebuild
    from hqcnbv.experiments.directory import append_session, save_suite, save_tasks
    from hqcnbv.experiments.provenance import machine_info, source_revision
    from hqcnbv.experiments.runner import open_executor, run_sweep
    from hqcnbv.experiments.tasks import build_tasks

    out = Path(args.out)
    suite = suite_from_args(args)
    tasks = build_tasks(suite)
    out.mkdir(parents=True, exist_ok=True)
    save_suite(out, suite)
    save_tasks(out, tasks)
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if args.scheduler:
        backend = f"dask scheduler {args.scheduler}"
    elif args.dask_local:
        backend = f"dask LocalCluster ({args.dask_local} workers)"
    else:
        backend = "in-process" if workers == 1 else f"process pool ({workers} workers)"
    started = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    t0 = time.perf_counter()
    session: dict[str, Any] = {"started_utc": started, "backend": backend,
                               "argv": sys.argv[1:], "n_tasks": len(tasks),
                               "machine": machine_info(), "revision": source_revision()}
    progress = not args.no_progress and sys.stderr.isatty()
    try:
        with open_executor(workers=workers, scheduler=args.scheduler,
                           dask_local=args.dask_local) as ex:
            summary = run_sweep(tasks, out, executor=ex, retry_failed=not args.no_retry_failed,
                                max_tasks=args.max_tasks, progress=progress)
    except KeyboardInterrupt:
        session.update(wall_time_s=time.perf_counter() - t0, interrupted=True)
        append_session(out, session)
        sys.stderr.write(f"hqcnbv: reproduce: interrupted; finished runs are in {out}/runs/, "
                         "rerun the same command to resume\n")
        return 130
    session.update(summary.to_dict())
    session["wall_time_s"] = time.perf_counter() - t0
    append_session(out, session)
    sys.stdout.write(f"{summary.n_tasks} tasks: {summary.skipped} already done, {summary.ran} "
                     f"run ({summary.failed} failed), {summary.remaining} pending; "
                     f"{session['wall_time_s']:.1f} s\n")
    n_failed = 0
    if not args.no_report:
        rep = rebuild(out, suite=suite, tasks=tasks)
        n_failed = rep.n_failed
        verdicts = ", ".join(f"{c.number}: {c.verdict}" for c in rep.claims)
        sys.stdout.write(f"report: {rep.report} ({len(rep.figures)} figures); claims {verdicts}\n")
        if rep.n_failed:
            sys.stdout.write(f"{rep.n_failed} run(s) failed, see {rep.report} (rerun retries)\n")
    else:
        n_failed = summary.failed
    return 1 if n_failed else 0
