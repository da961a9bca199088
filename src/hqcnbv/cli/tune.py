"""``hqcnbv tune``: tune a planner's options with Optuna on the tuning scenes, in a stored,
resumable study (``--config benchmarks/tuning/greedy.yaml --study results/tune.db``)."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import Any

from hqcnbv.cli.console import plain_console
from hqcnbv.errors import ConfigError, HqcnbvError

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    """Add the ``tune`` subcommand."""
    p = subparsers.add_parser(
        "tune", help="tune a planner's options with Optuna on the tuning scenes",
        description="Run more trials of an Optuna study that tunes a planner's options on "
                    "the tuning scenes (T1-T3 and generated scenes from the tuning seed "
                    "range; a configuration naming S1-S4, a real map or a held-out seed is "
                    "refused before anything runs). The study is stored in an SQLite file: "
                    "running again continues it. Needs the 'tune' extra "
                    "(pip install 'hqcnbv[tune]').")
    p.add_argument("--config", required=True, metavar="FILE.yaml",
                   help="tuning configuration: planner, scenes, seeds, objective, search "
                        "space (see benchmarks/tuning/greedy.yaml)")
    p.add_argument("--study", required=True, metavar="FILE.db",
                   help="SQLite file of the study (created if missing, continued if not)")
    p.add_argument("--trials", type=int, default=10, metavar="N",
                   help="trials to add in this run (default 10; 0 only reports the study)")
    p.set_defaults(func=run)


class _TrialFailures(logging.Filter):
    """Optuna logs a failed trial with its traceback. An interrupt is the command's to report
    (one line, exit 130), so its record is dropped; an error of ours is one line already, so
    its traceback is."""

    interrupted = False

    def filter(self, record: logging.LogRecord) -> bool:
        exc = record.exc_info[1] if record.exc_info else None
        if isinstance(exc, KeyboardInterrupt):
            self.interrupted = True
            return False
        if self.interrupted and record.getMessage().endswith("failed with value None."):
            return False  # Optuna's second line about the interrupted trial
        if isinstance(exc, HqcnbvError):
            record.exc_info, record.exc_text = None, None
        return True


_FILTER = _TrialFailures()


def _quiet_optuna(verbose: int) -> None:
    """Optuna logs every trial at INFO on its own handler: only with ``-v``; failed trials
    without tracebacks (:class:`_TrialFailures`)."""
    try:
        import optuna
    except ImportError:
        return  # run_tuning names the missing extra
    optuna.logging.set_verbosity(logging.INFO if verbose > 0 else logging.WARNING)
    logger = logging.getLogger("optuna.study._optimize")
    if _FILTER not in logger.filters:
        logger.addFilter(_FILTER)


def run(args: argparse.Namespace) -> int:
    """Run ``hqcnbv tune``; returns the exit code."""
    from rich.table import Table

    from hqcnbv.experiments.tuning import load_tuning_config, run_tuning

    if args.trials < 0:
        raise ConfigError(f"must be an integer >= 0, got {args.trials}", source="--trials")
    study_path = Path(args.study)
    if study_path.is_dir():
        raise ConfigError("is a directory (give an SQLite file name)", source=str(study_path),
                          field="--study")
    config = load_tuning_config(args.config)
    _quiet_optuna(args.verbose)
    result = run_tuning(config, study_path, trials=args.trials)
    console = plain_console()
    console.print(f"study {result.study!r} in {result.storage}: {result.n_trials} trials "
                  f"({result.n_new} new, {result.n_complete} complete)")
    if result.best_value is None:
        console.print("no complete trial yet")
        return 0
    what = (f"mean views to {100 * config.level:g} %" if config.metric == "views_to"
            else f"mean coverage after {config.views} views")
    console.print(f"best trial #{result.best_trial}: {what} = {result.best_value:.4g} "
                  f"({result.direction}d)")
    if result.reference_value is not None:
        console.print(f"the planner's own values (trial #0): {result.reference_value:.4g}")
    table = Table()
    table.add_column("option")
    table.add_column("value")
    for name, value in sorted(result.best_params.items()):
        table.add_row(name, f"{value:.6g}" if isinstance(value, float) else str(value))
    console.print(table)
    return 0
