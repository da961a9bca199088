"""The team experiment's tables: per team size and arm, the Explore-Bench metrics (makespan to
90 % and 95 %, total path, overlap rate) read from the results table, and the paired
scene-level differences between the team planners (:func:`team_lines`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hqcnbv.experiments.bootstrap import Interval, cluster_paired_difference
from hqcnbv.experiments.experiment_table import (
    COORDINATED,
    COORDINATED_GREEDY,
    HQC_TEAM,
    HQC_TEAM_EXACT,
    INDEPENDENT,
    INDEPENDENT_TOUR,
    JOINT_ANNEAL,
    JOINT_EXACT,
    TEAM_PLANNERS,
    Experiment,
    team_label,
)
from hqcnbv.experiments.results import Results, RunSeries

__all__ = ["TEAM_LEVELS", "TEAM_PAIRS", "makespans", "makespan_difference", "team_lines",
           "team_sizes", "makespan_summary"]

#: The coverage levels of the team tables.
TEAM_LEVELS: tuple[float, ...] = (0.9, 0.95)
#: The differences the team table shows, ``(first, second)``: first minus second.
TEAM_PAIRS: tuple[tuple[str, str], ...] = (
    (COORDINATED_GREEDY, INDEPENDENT), (COORDINATED, INDEPENDENT), (JOINT_EXACT, COORDINATED),
    (JOINT_ANNEAL, COORDINATED),
    (INDEPENDENT_TOUR, INDEPENDENT), (HQC_TEAM, HQC_TEAM_EXACT), (HQC_TEAM, JOINT_EXACT))


def makespans(results: Results, experiment: str, label: str, scenes: Sequence[str],
              level: float) -> dict[str, dict[int, float]]:
    """Per scene, the makespan to ``level`` of arm ``label`` by seed index, over the runs that
    reach it [units of path at unit speed]."""
    out: dict[str, dict[int, float]] = {}
    for s in scenes:
        vals = {r.seed_index: m for r in results.select(experiment, label, s)
                if (m := r.makespan_to(level)) is not None}
        out[s] = vals
    return out


def makespan_difference(results: Results, experiment: str, first: str, second: str,
                        scenes: Sequence[str], level: float) -> Interval | None:
    """Mean over scenes of the paired makespan differences ``first - second`` to ``level``,
    with the cluster-bootstrap interval.

    Notes
    -----
    A pair is a (scene, seed) both arms ran from the same starts and both brought to
    ``level``; a run that never reaches it has no makespan to it and drops its pair (the
    table beside the difference gives every arm's share of runs that reached it). Scenes are
    resampled, and seeds within them
    (:func:`~hqcnbv.experiments.bootstrap.cluster_paired_difference`).
    """
    return cluster_paired_difference(makespans(results, experiment, first, scenes, level),
                                     makespans(results, experiment, second, scenes, level))


def _runs(results: Results, exp: Experiment, label: str) -> list[RunSeries]:
    return [r for s in exp.scenes for r in results.select(exp.id, label, s)]


def team_sizes(results: Results, exp: Experiment) -> list[int]:
    """The team sizes that have runs in ``exp``, ascending."""
    return sorted({r.robots for a in exp.arms for r in _runs(results, exp, a.label)})


def makespan_summary(results: Results, exp: Experiment, name: str, robots: int, level: float
                     ) -> tuple[int, int, float | None]:
    """Of team arm ``name`` with ``robots`` robots: the runs, the runs that reach ``level``,
    and their median makespan to it (``None`` if none does) [units of path]."""
    runs = _runs(results, exp, team_label(name, robots))
    ms = [m for r in runs if (m := r.makespan_to(level)) is not None]
    return len(runs), len(ms), (float(np.median(ms)) if ms else None)


def _median(values: Sequence[float]) -> str:
    return f"{float(np.median(values)):.1f}" if values else "–"


def _arm_row(results: Results, exp: Experiment, name: str, robots: int) -> str | None:
    runs = _runs(results, exp, team_label(name, robots))
    if not runs:
        return None
    cells = [name, str(robots), str(len(runs))]
    for level in TEAM_LEVELS:
        n, hit, median = makespan_summary(results, exp, name, robots, level)
        cells += [f"{hit}/{n}", "–" if median is None else f"{median:.1f}"]
    path = [float(r.path_length[-1]) for r in runs if r.n_views]
    overlap = [float(r.overlap[-1]) for r in runs if r.overlap is not None and r.n_views]
    final = [r.final_coverage for r in runs]
    cells += [_median(path), f"{np.mean(overlap):.3f}" if overlap else "–",
              f"{100 * np.mean(final):.1f} %",
              f"{1e3 * np.median([t for r in runs for t in r.plan_time_s[1:]]):.0f}"
              if any(r.n_views > 1 for r in runs) else "–"]
    return "| " + " | ".join(cells) + " |"


def _difference_row(results: Results, exp: Experiment, first: str, second: str,
                    robots: int) -> str | None:
    a, b = team_label(first, robots), team_label(second, robots)
    if not (_runs(results, exp, a) and _runs(results, exp, b)):
        return None
    cells = [f"{first} - {second}", str(robots)]
    for level in TEAM_LEVELS:
        iv = makespan_difference(results, exp.id, a, b, exp.scenes, level)
        cells.append("fewer than 2 scenes with a pair" if iv is None
                     else f"{iv.fmt(1, signed=True)} ({iv.n} scenes)")
    return "| " + " | ".join(cells) + " |"


def team_lines(results: Results, exp: Experiment) -> list[str]:
    """The team experiment's tables (Markdown lines; none without a team run).

    Notes
    -----
    The first table gives, per arm and team size ``K``: the runs, at 90 % and 95 % coverage
    the runs that reached it and their median makespan, the median total path over all
    robots [units], the mean final overlap rate (``sum_i c_i - c``), the mean final coverage
    and the median planning time of a round [ms]. The second gives the paired differences of
    makespan (:func:`makespan_difference`).
    """
    sizes = team_sizes(results, exp)
    if not sizes:
        return []
    L = ["Per arm and team size `K` (makespan: the sum of the rounds' longest moves, in units "
         "of path at unit speed; medians over the runs that reach the level):", "",
         "| arm | K | runs | reached 90 % | makespan to 90 % | reached 95 % | makespan to 95 % "
         "| total path | overlap | final coverage | round [ms] |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for k in sizes:
        L += [row for n in TEAM_PLANNERS if (row := _arm_row(results, exp, n, k)) is not None]
    L += ["", "Makespan differences, mean over scenes of the paired differences (same scene, "
          "seed and starts; pairs where both reach the level), cluster-bootstrap 95 % "
          "interval (scenes resampled, seeds within them); negative: the first is faster:", "",
          "| difference | K | to 90 % | to 95 % |", "|---|---|---|---|"]
    for k in sizes:
        L += [row for first, second in TEAM_PAIRS
              if (row := _difference_row(results, exp, first, second, k)) is not None]
    return L

