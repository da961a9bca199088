"""Running the tasks of a sweep: in-process, on a process pool or on a Dask cluster."""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
import multiprocessing
import time
import traceback
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.experiments.records import RUN_SCHEMA, read_record
from hqcnbv.experiments.tasks import TaskSpec
from hqcnbv.foundation.io import jsonable, strip_timing, write_json_atomic
from hqcnbv.foundation.version import __version__

__all__ = [
    "RUN_SCHEMA",
    "SweepSummary",
    "execute_task",
    "run_sweep",
    "open_executor",
    "run_path",
    "load_record",
    "strip_timing",
]

log = logging.getLogger(__name__)

def run_path(out_dir: str | Path, task_id: str) -> Path:
    """``DIR/runs/<task_id>.json``."""
    return Path(out_dir) / "runs" / f"{task_id}.json"


def load_record(path: str | Path) -> dict[str, Any] | None:
    """A run record that passes :func:`~hqcnbv.experiments.records.check_record`, or ``None``
    if the file is missing or unusable (:func:`~hqcnbv.experiments.records.read_record` says
    why)."""
    return read_record(path).record


def _run_episode(config: Mapping[str, Any]) -> dict[str, Any]:
    from hqcnbv.experiments.scenes import resolve_scene
    from hqcnbv.loop import explore, explore_team
    from hqcnbv.loop.starts import random_start, random_starts
    from hqcnbv.planners import make_planner
    from hqcnbv.world.pose import Pose

    scene = resolve_scene(config["scene"], config.get("resolution"))
    planner = make_planner(config["planner"], dict(config["options"]))
    seed = np.random.SeedSequence(entropy=config["seed"]["entropy"],
                                  spawn_key=tuple(config["seed"]["spawn_key"]))
    master, index = int(config["seed"]["entropy"]), int(config["seed_index"])
    target, budget = float(config["coverage_target"]), int(config["max_views"])
    stall = config.get("stall_views")
    if "robots" in config:
        robots = int(config["robots"])
        starts: str | tuple[Pose, ...] = (
            random_starts(scene, robots, master_seed=master, seed_index=index)
            if config.get("start") == "random" else "scene")
        return explore_team(scene, planner, robots=robots, starts=starts,
                            coverage_target=target, max_views=budget, seed=seed,
                            stall_views=stall).to_dict()
    if config.get("start") == "random":
        scene = scene.with_start(random_start(scene, master_seed=master, seed_index=index))
    return explore(scene, planner, coverage_target=target, max_views=budget, seed=seed,
                   stall_views=stall).to_dict()


def _run_bound(config: Mapping[str, Any]) -> dict[str, Any]:
    from hqcnbv.experiments.scenes import resolve_scene
    from hqcnbv.planners.oracle import OracleOptions, oracle_bound

    scene = resolve_scene(config["scene"], config.get("resolution"))
    options = OracleOptions.from_dict({**dict(config.get("options") or {}),
                                       "levels": config.get("levels", OracleOptions.levels)},
                                      source="bound options")
    return dict(jsonable(oracle_bound(scene, options=options).to_dict()))


def execute_task(task_id: str, config: Mapping[str, Any]) -> dict[str, Any]:
    """Run one task and return its record; an exception becomes a ``"failed"`` record.

    Only :class:`Exception` is caught: ``KeyboardInterrupt`` stops the sweep.
    """
    t0, c0 = time.perf_counter(), time.process_time()
    record: dict[str, Any] = {"schema": RUN_SCHEMA, "id": task_id, "config": dict(config),
                              "status": "ok", "episode": None, "bound": None, "error": None,
                              "package_version": __version__}
    try:
        if config.get("kind") == "bound":
            record["bound"] = _run_bound(config)
        else:
            record["episode"] = _run_episode(config)
    except Exception as exc:  # noqa: BLE001 - every failure is recorded, none stops the sweep
        record["status"] = "failed"
        record["error"] = {"type": type(exc).__name__, "message": str(exc),
                           "traceback": traceback.format_exc()}
    record["wall_time_s"] = time.perf_counter() - t0
    # the CPU time measures the suite's compute on a shared machine, where wall time does not
    record["cpu_time_s"] = time.process_time() - c0
    return record


def _lost(task: TaskSpec, exc: BaseException) -> dict[str, Any]:
    """The failed record of a task whose worker did not return (crash, pickling, cluster)."""
    return {"schema": RUN_SCHEMA, "id": task.id, "config": dict(task.config),
            "status": "failed", "episode": None, "bound": None,
            "error": {"type": type(exc).__name__, "message": str(exc) or repr(exc),
                      "traceback": "".join(traceback.format_exception(exc))},
            "package_version": __version__, "wall_time_s": 0.0}


@dataclass(frozen=True)
class SweepSummary:
    """What one sweep session did.

    Attributes
    ----------
    n_tasks : int
        Tasks in the suite.
    skipped : int
        Tasks already finished (not recomputed).
    ran : int
        Tasks run in this session.
    failed : int
        Tasks of this session that failed (recorded with their error).
    remaining : int
        Tasks neither finished before nor run now (``max_tasks`` or an interruption).
    wall_time_s : float
        Wall time of the session [s].
    interrupted : bool
        Whether the session was interrupted.
    unreadable : tuple of str
        The records found unusable (file: field: why) and so rerun, not trusted.
    """

    n_tasks: int
    skipped: int
    ran: int
    failed: int
    remaining: int
    wall_time_s: float
    interrupted: bool = False
    unreadable: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {"n_tasks": self.n_tasks, "skipped": self.skipped, "ran": self.ran,
                "failed": self.failed, "remaining": self.remaining,
                "wall_time_s": self.wall_time_s, "interrupted": self.interrupted,
                "unreadable": list(self.unreadable)}


def _pending(tasks: Sequence[TaskSpec], out_dir: Path, retry_failed: bool,
             done: Collection[str] = ()) -> tuple[list[TaskSpec], int, tuple[str, ...]]:
    """The tasks to run, the tasks finished, and the unusable records (rerun)."""
    pending: list[TaskSpec] = []
    skipped = 0
    unreadable: list[str] = []
    for t in tasks:
        path = run_path(out_dir, t.id)
        if t.id in done and not path.exists():
            skipped += 1
            continue
        got = read_record(path)
        rec = got.record
        if got.problem is not None:
            unreadable.append(got.problem.one_line())
            log.info("%s; rerunning the task", got.problem.one_line())
            if path.is_dir():  # the new record must be able to replace it
                try:
                    path.rmdir()
                except OSError:
                    raise ConfigError("a directory where the run record belongs; remove it",
                                      source=str(path)) from None
        if rec is not None and (rec.get("status") == "ok" or not retry_failed):
            skipped += 1
        else:
            pending.append(t)
    return pending, skipped, tuple(unreadable)


def _terminate_workers(pool: cf.ProcessPoolExecutor) -> None:
    """Stop a process pool's workers now (their runs are lost; the records on disk stay)."""
    stop = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if stop is not None:
        stop()
        return
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            proc.terminate()


@contextlib.contextmanager
def open_executor(*, workers: int = 1, scheduler: str | None = None,
                  dask_local: int | None = None) -> Iterator[cf.Executor | None]:
    """The executor a sweep runs on (``None`` means in-process, serially).

    Parameters
    ----------
    workers : int
        Process-pool size for local runs (1: in-process).
    scheduler : str, optional
        Address of an existing Dask distributed scheduler (e.g. ``tcp://host:8786``).
    dask_local : int, optional
        Start a ``distributed.LocalCluster`` with this many single-threaded worker processes.

    Dask's ``Client.get_executor()`` is a :class:`concurrent.futures.Executor`, so every
    backend runs through the same code path.
    """
    if scheduler is not None or dask_local is not None:
        from distributed import Client, LocalCluster

        cluster = None
        if scheduler is not None:
            client = Client(scheduler)
        else:
            cluster = LocalCluster(n_workers=int(dask_local or 1), threads_per_worker=1,
                                   processes=True, dashboard_address=None)
            client = Client(cluster)
        try:
            yield client.get_executor()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    elif workers > 1:
        ctx = multiprocessing.get_context("spawn")
        pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
        try:
            yield pool
        except BaseException:
            _terminate_workers(pool)  # an interrupt: do not wait for the runs in flight
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    else:
        yield None


class _Progress:
    """A rich progress bar over tasks with an ETA (or nothing)."""

    def __init__(self, total: int, enabled: bool):
        self._bar: Any = None
        self._task: Any = None
        if enabled and total:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(TextColumn("[bold]reproduce"), BarColumn(),
                                 MofNCompleteColumn(), TextColumn("{task.fields[failed]} failed"),
                                 TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                 console=Console(stderr=True), transient=False)
            self._task = self._bar.add_task("runs", total=total, failed=0)
            self._bar.start()

    def advance(self, failed: int) -> None:
        if self._bar is not None:
            self._bar.update(self._task, advance=1, failed=failed)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


def run_sweep(
    tasks: Sequence[TaskSpec],
    out_dir: str | Path,
    *,
    executor: cf.Executor | None = None,
    retry_failed: bool = True,
    max_tasks: int | None = None,
    progress: bool = False,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    done: Collection[str] = (),
) -> SweepSummary:
    """Run every task not finished yet and write each record to ``DIR/runs/``.

    Parameters
    ----------
    tasks : sequence of TaskSpec
        The suite's tasks (:func:`~hqcnbv.experiments.tasks.build_tasks`).
    out_dir : str or Path
        The sweep directory.
    executor : concurrent.futures.Executor, optional
        Where to run (process pool or Dask executor); ``None`` runs in-process.
    retry_failed : bool
        Rerun tasks whose record says ``"failed"``.
    max_tasks : int, optional
        Run at most this many tasks in this session (the rest stay pending).
    progress : bool
        Show a progress bar with an ETA on stderr.
    on_record : callable, optional
        Called with every new record (in the submitting process).
    done : collection of str
        Ids of tasks finished elsewhere (the base of an extending sweep,
        :mod:`hqcnbv.experiments.extend`): skipped unless ``DIR/runs/`` has their record.

    Returns
    -------
    SweepSummary
        Counts of skipped, run, failed and remaining tasks.

    Raises
    ------
    KeyboardInterrupt
        Re-raised after cancelling pending work; finished runs are already on disk.

    Notes
    -----
    Every finished task is written atomically to ``DIR/runs/<task id>.json`` by the submitting
    process as soon as it completes, so an interrupted sweep loses only the runs in flight. A
    rerun skips the runs already finished and retries the failed ones; a record that fails the
    check of :mod:`hqcnbv.experiments.records` is rerun, never trusted.
    """
    out = Path(out_dir)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    pending, skipped, unreadable = _pending(tasks, out, retry_failed, done)
    if max_tasks is not None:
        pending = pending[:max(0, max_tasks)]
    # expensive tasks first (better packing on a pool); stable, so deterministic
    order = sorted(pending, key=lambda t: -t.cost) if executor is not None else pending
    ran = failed = 0
    bar = _Progress(len(order), progress)

    def finish(record: dict[str, Any]) -> None:
        nonlocal ran, failed
        write_json_atomic(run_path(out, record["id"]), record)
        ran += 1
        if record["status"] != "ok":
            failed += 1
            log.info("run %s (%s on %s) failed: %s", record["id"],
                        record["config"].get("planner"), record["config"].get("scene"),
                        record["error"]["message"] if record.get("error") else "?")
        bar.advance(failed)
        if on_record is not None:
            on_record(record)

    interrupted = False
    try:
        if executor is None:
            for t in order:
                finish(execute_task(t.id, dict(t.config)))
        else:
            futures = {executor.submit(execute_task, t.id, dict(t.config)): t for t in order}
            try:
                for fut in cf.as_completed(futures):
                    try:
                        record = fut.result()
                    except Exception as exc:  # noqa: BLE001 - a lost worker fails its task only
                        record = _lost(futures[fut], exc)
                    finish(record)
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        bar.close()
        remaining = len(tasks) - skipped - ran
        summary = SweepSummary(len(tasks), skipped, ran, failed, remaining,
                               time.perf_counter() - t0, interrupted, unreadable)
        log.info("sweep: %s", summary.to_dict())
    return summary
