"""``hqcnbv reproduce``: every experiment of the paper's section 6, resumable, with a report."""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hqcnbv.cli.flags import as_flag
from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import check_output_dir, remove_stale_temporaries
from hqcnbv.foundation.limits import active_limits, check_count
from hqcnbv.foundation.locks import folder_lock

__all__ = ["register", "run", "validate", "check_tasks", "suite_from_args"]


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
                    "table T), the objective (E7) and lookahead (E8) formulations, the "
                    "device noise experiment N, the held-out experiment H (every planner "
                    "on generated scenes of the held-out seed range and the shipped real "
                    "maps) and the team experiment TEAM (K robots on one map) as independent "
                    "tasks, write each finished run to DIR/runs/, then "
                    "rebuild DIR/results.csv, DIR/results.parquet, the figures and "
                    "DIR/REPORT.md. "
                    "Rerunning skips finished runs and retries failed ones.")
    p.add_argument("--out", required=True, metavar="DIR", help="sweep directory (created)")
    p.add_argument("--seeds", type=_positive, default=None,
                   help="lower every experiment's seeds per arm and scene to at most N (default: "
                        "each experiment's own, from its table; at most 2 with --quick)")
    p.add_argument("--master-seed", type=int, default=2025,
                   help="entropy of every run's SeedSequence (default 2025)")
    p.add_argument("--only", default=None, metavar="E1,E5",
                   help="comma-separated experiment ids to run (E1-E8, T, N, H, TEAM; default "
                        "all)")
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
    p.add_argument("--base", default=None, metavar="FILE",
                   help="the results.parquet of an earlier sweep: its finished runs of this "
                        "suite's tasks are taken from it, not run again (kept as "
                        "DIR/base.parquet; a suite grown by an experiment runs only the new "
                        "tasks). Runs match by configuration hash, not by code: use it only "
                        "where the planners of the base's runs behave as they did")
    p.add_argument("--wait-lock", action="store_true",
                   help="if another sweep is writing DIR, wait for it to finish (default: "
                        "exit 2 at once)")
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


def _named(task: Any, args: argparse.Namespace, exc: ConfigError) -> ConfigError:
    """A task's bad option, named by the flag that set it, else by the arms using it."""
    for flag, field in (("--engine", "engine"), ("--iterations", "iterations")):
        if getattr(args, flag[2:]) is not None and exc.field == field:
            return ConfigError(exc.message, source=flag)
    arms = ", ".join(f"{e}:{a}" for e, a in task.memberships)
    return ConfigError(exc.message, source=f"{arms} (planner {task.planner})", field=exc.field)


def check_tasks(tasks: Sequence[Any], args: argparse.Namespace) -> None:
    """Build every distinct planner, oracle option set and scene of ``tasks`` once, so that
    a bad engine, optimizer, option or scene is one error before any run (exit 2) instead of
    a failed record per run."""
    from hqcnbv.experiments.scenes import resolve_scene
    from hqcnbv.experiments.tasks import canonical_json
    from hqcnbv.planners import make_planner
    from hqcnbv.planners.oracle import OracleOptions

    seen: set[str] = set()
    for t in tasks:
        cfg = t.config
        if cfg.get("scene_hash") is None:  # build_tasks could not load it: say why
            resolve_scene(cfg["scene"], cfg.get("resolution"))
        key = f"{t.planner}|{canonical_json(cfg.get('options') or {})}"
        if key in seen:
            continue
        seen.add(key)
        try:
            if cfg.get("kind") == "bound":
                OracleOptions.from_dict({**dict(cfg.get("options") or {}),
                                         "levels": cfg.get("levels", OracleOptions.levels)})
            else:
                make_planner(t.planner, dict(cfg.get("options") or {}))
        except ConfigError as exc:
            raise _named(t, args, exc) from None


def validate(args: argparse.Namespace) -> tuple[Path, Any, list[Any]]:
    """Check every input of ``reproduce`` before any work: the output folder, the suite and
    every task's planner, options and scene (nothing is written).

    Returns
    -------
    out, suite, tasks
    """
    from hqcnbv.experiments.tasks import build_tasks

    out = check_output_dir(args.out, flag="--out")
    for flag in ("--workers", "--dask-local"):
        if getattr(args, flag[2:].replace("-", "_")) is not None:
            with as_flag(flag):
                check_count(getattr(args, flag[2:].replace("-", "_")), "workers", minimum=1,
                            limit="max_workers")
    suite = suite_from_args(args)
    most = max((e.seeds or suite.seeds for e in suite.selected()), default=suite.seeds)
    if args.seeds is not None and args.seeds > most:
        raise ConfigError(f"{args.seeds} is above the {most} seeds the selected experiments run "
                          "at most; --seeds lowers an experiment's seeds, it cannot raise them",
                          source="--seeds")
    runs = sum(len(e.scenes) * len(e.arms) * min(e.seeds or suite.seeds, suite.seeds)
               for e in suite.selected())
    limit = active_limits().max_tasks
    if runs > limit:  # checked before building them
        raise ConfigError(f"{suite.seeds} seeds give {runs} runs, above the limit of {limit} "
                          "(Limits.max_tasks)", source="--seeds")
    tasks = build_tasks(suite)
    check_tasks(tasks, args)
    if args.base is not None:
        from hqcnbv.experiments.store import read_parquet
        from hqcnbv.foundation.readers import check_input_file

        check_input_file(args.base, field="--base")
        read_parquet(args.base)
    return out, suite, tasks


def run(args: argparse.Namespace) -> int:
    """Run the sweep, then rebuild the report; exit 1 if some runs failed, 130 if interrupted,
    2 for bad input or a folder another sweep holds."""
    out, suite, tasks = validate(args)

    def waiting(holder: str) -> None:
        sys.stderr.write(f"hqcnbv: reproduce: {out} is in use by {holder}; waiting "
                         "(--wait-lock)\n")

    with folder_lock(out, wait=args.wait_lock, what="the sweep folder", on_wait=waiting,
                     hint="wait for that sweep to finish, or pass --wait-lock to wait for it"):
        # nobody else writes here now: what a killed process left half-written can go
        remove_stale_temporaries(out)
        remove_stale_temporaries(out / "runs")
        return _sweep(args, out, suite, tasks)


def _sweep(args: argparse.Namespace, out: Path, suite: Any, tasks: list[Any]) -> int:
    from hqcnbv.cli.report import rebuild, warn_unreadable
    from hqcnbv.experiments.directory import append_session, save_suite, save_tasks
    from hqcnbv.experiments.extend import adopt_base, load_base
    from hqcnbv.experiments.provenance import machine_info, source_revision
    from hqcnbv.experiments.runner import open_executor, run_sweep

    save_suite(out, suite)
    save_tasks(out, tasks)
    if args.base is not None:
        adopt_base(out, args.base)
    done = load_base(out).done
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
                                max_tasks=args.max_tasks, progress=progress, done=done)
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
    if summary.unreadable:
        sys.stdout.write(f"{len(summary.unreadable)} unreadable run record(s) were rerun\n")
        warn_unreadable(summary.unreadable)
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
