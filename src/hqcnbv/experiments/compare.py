"""Comparison tables: every arm of an experiment against a reference arm, per scene and pooled."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from hqcnbv.experiments.bootstrap import (
    Interval,
    cluster_paired_difference,
    excludes_zero,
    mean_interval,
    paired_difference,
)
from hqcnbv.experiments.experiment_table import BOUND_PLANNER, Experiment
from hqcnbv.experiments.metrics import (
    common_level,
    common_path,
    coverage_auc,
    efficiency_at,
    path_to,
)
from hqcnbv.experiments.results import Results, RunSeries

__all__ = [
    "POOLED",
    "Metric",
    "METRICS",
    "LEVEL_METRICS",
    "SceneLevels",
    "ArmRow",
    "Comparison",
    "scene_levels",
    "compare",
    "judge",
    "kind_of",
    "kind_row",
]

#: The "scene" of the rows pooled over every scene.
POOLED = "pooled"
#: Seed indices of pooled pairs are ``scene_index * _STRIDE + seed_index``.
_STRIDE = 1_000_000


@dataclass(frozen=True)
class SceneLevels:
    """Where one scene's comparison is read: the common coverage level and common path."""

    level: float | None
    path: float | None

    def to_dict(self) -> dict[str, Any]:
        return {"level": self.level, "path": self.path}


@dataclass(frozen=True)
class Metric:
    """One column of a comparison.

    Attributes
    ----------
    key : str
        Identifier (``claims.json`` and the README table use it).
    title : str
        Column title, with its unit.
    better : int
        ``+1`` if higher is better, ``-1`` if lower is better.
    scale : float
        Display factor (100 for fractions shown in %).
    digits : int
        Decimals shown.
    value : callable
        ``value(run, levels) -> float | None``.
    """

    key: str
    title: str
    better: int
    scale: float
    digits: int
    value: Callable[[RunSeries, SceneLevels], float | None]


def _at(level: float | None, fn: Callable[[RunSeries, float], float | None]
        ) -> Callable[[RunSeries], float | None]:
    return (lambda r: None) if level is None else (lambda r: fn(r, level))


#: Metrics read at a common coverage level or path (the rest are per run).
LEVEL_METRICS: frozenset[str] = frozenset({"path", "eff", "auc"})

#: The metrics of every comparison table.
METRICS: tuple[Metric, ...] = (
    Metric("final", "final coverage [%]", 1, 100.0, 1, lambda r, c: r.final_coverage),
    Metric("views90", "views to 90 %", -1, 1.0, 1, lambda r, c: r.views_to_censored(0.9)),
    Metric("views95", "views to 95 %", -1, 1.0, 1, lambda r, c: r.views_to_censored(0.95)),
    Metric("cov20", "coverage at 20 views [%]", 1, 100.0, 1, lambda r, c: r.coverage_at(20)),
    Metric("cov40", "coverage at 40 views [%]", 1, 100.0, 1, lambda r, c: r.coverage_at(40)),
    Metric("path", "path to the common level [units]", -1, 1.0, 1,
           lambda r, c: _at(c.level, path_to)(r)),
    Metric("eff", "efficiency at the common level [%/unit]", 1, 1.0, 2,
           lambda r, c: _at(c.level, efficiency_at)(r)),
    Metric("auc", "mean coverage over the common path [%]", 1, 100.0, 1,
           lambda r, c: _at(c.path, coverage_auc)(r)),
    Metric("aucv", "mean coverage over the view budget [%]", 1, 100.0, 1,
           lambda r, c: r.coverage_area()),
)


@dataclass(frozen=True)
class ArmRow:
    """One arm on one scene (or pooled): means and paired differences to the reference.

    Attributes
    ----------
    arm : str
        Arm label.
    scene : str
        Scene name or :data:`POOLED`.
    runs : int
        Finished runs.
    reached : Mapping of str to int
        Runs reaching 90 % (``"views90"``) and 95 % (``"views95"``).
    means : Mapping of str to Interval or None
        Per metric key, the mean over runs with its interval.
    diffs : Mapping of str to Interval or None
        Per metric key, the paired difference ``arm - reference`` (none for the reference).
    """

    arm: str
    scene: str
    runs: int
    reached: Mapping[str, int]
    means: Mapping[str, Interval | None]
    diffs: Mapping[str, Interval | None] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"arm": self.arm, "scene": self.scene, "runs": self.runs,
                "reached": dict(self.reached),
                "means": {k: None if v is None else v.to_dict() for k, v in self.means.items()},
                "diffs": {k: None if v is None else v.to_dict() for k, v in self.diffs.items()}}


@dataclass(frozen=True)
class Comparison:
    """The comparison table of one experiment."""

    experiment: str
    reference: str
    arms: tuple[str, ...]
    scenes: tuple[str, ...]
    levels: Mapping[str, SceneLevels]
    rows: tuple[ArmRow, ...]

    def row(self, arm: str, scene: str = POOLED) -> ArmRow | None:
        for r in self.rows:
            if r.arm == arm and r.scene == scene:
                return r
        return None

    def to_dict(self) -> dict[str, Any]:
        return {"experiment": self.experiment, "reference": self.reference,
                "arms": list(self.arms), "scenes": list(self.scenes),
                "levels": {s: v.to_dict() for s, v in self.levels.items()},
                "rows": [r.to_dict() for r in self.rows]}


def scene_levels(runs: Sequence[RunSeries], cap: float) -> SceneLevels:
    """The common coverage level (capped at ``cap``) and common path of ``runs``."""
    return SceneLevels(common_level(runs, cap), common_path(runs))


def _values(runs: Sequence[RunSeries], metric: Metric, levels: SceneLevels, offset: int
            ) -> dict[int, float]:
    out = {}
    for r in runs:
        v = metric.value(r, levels)
        if v is not None:
            out[offset + r.seed_index] = float(v)
    return out


#: Values by metric key, then by (pooled) seed index.
_Values = dict[str, dict[int, float]]


def kind_of(scene: str) -> str:
    """The kind of a scene reference: the generator's kind, ``"map"`` or ``"S"``."""
    if scene.startswith("gen:"):
        return scene.split(":")[1]
    if scene.startswith("map:") or scene.endswith((".yaml", ".yml")):
        return "map"
    return "S"


def kind_row(kind: str) -> str:
    """The ``scene`` of the rows pooled over the scenes of one kind."""
    return f"{POOLED}:{kind}"


def _clusters(values: Mapping[int, float]) -> dict[str, dict[int, float]]:
    out: dict[str, dict[int, float]] = {}
    for k, v in values.items():
        out.setdefault(str(k // _STRIDE), {})[k % _STRIDE] = v
    return out


def _cluster_mean(values: Mapping[int, float]) -> Interval | None:
    groups = _clusters(values)
    if len(groups) < 2:
        return mean_interval(values)
    return cluster_paired_difference(groups, {g: dict.fromkeys(v, 0.0)
                                              for g, v in groups.items()})


def _row(arm: str, scene: str, per_metric: _Values, pair: tuple[_Values, _Values] | None,
         runs: Sequence[RunSeries]) -> ArmRow:
    reached = {"views90": sum(1 for r in runs if r.views_to(0.9) is not None),
               "views95": sum(1 for r in runs if r.views_to(0.95) is not None)}
    pooled = scene.startswith(POOLED)
    mean = _cluster_mean if pooled else mean_interval
    means = {m.key: mean(per_metric[m.key]) for m in METRICS}
    if pair is None:
        diffs: dict[str, Interval | None] = {}
    elif pooled:
        diffs = {m.key: cluster_paired_difference(_clusters(pair[0][m.key]),
                                                  _clusters(pair[1][m.key])) for m in METRICS}
    else:
        diffs = {m.key: paired_difference(pair[0][m.key], pair[1][m.key]) for m in METRICS}
    return ArmRow(arm, scene, len(runs), reached, means, diffs)


def _metric_values(runs: Sequence[RunSeries], levels: SceneLevels, offset: int) -> _Values:
    return {m.key: _values(runs, m, levels, offset) for m in METRICS}


def compare(results: Results, experiment: Experiment, *, reference: str | None = None,
            stop_level: float = 0.95) -> Comparison:
    """Every online arm of ``experiment`` against ``reference`` (default: its first arm).

    The means of the path metrics (:data:`LEVEL_METRICS`) are read at the scene's common
    level and path over every arm; a paired difference to the reference reads both arms at
    the level and path common to the two of them (so that one arm that stalls early does not
    pull every pair down to its level).

    Parameters
    ----------
    results : Results
        The results table.
    experiment : Experiment
        A coverage experiment.
    reference : str, optional
        The arm every other is paired with.
    stop_level : float
        The cap of each scene's common coverage level.

    Notes
    -----
    For each scene the common coverage level and the common path are computed over the runs of
    *all* arms (:mod:`hqcnbv.experiments.metrics`); every metric of :data:`METRICS` is given per
    arm as the mean over seeds with its bootstrap interval, read there. Each arm is also paired
    with the reference arm by seed: the paired difference and its interval
    (:mod:`hqcnbv.experiments.bootstrap`), the path metrics of the pair read at the level and
    path common to the two arms. *Pooled* pools the runs of all scenes, each scene read at its own
    levels; its intervals are cluster (two-stage) bootstrap intervals: scenes resampled, seeds
    within them (:func:`~hqcnbv.experiments.bootstrap.cluster_paired_difference`), so a scene
    counts once however many seeds it has. When the scenes are of more than one kind (generated
    ``rooms``, ``maze``, ``clutter``, real ``map``, the paper's ``S``), every kind with two or more
    scenes also gets a pooled row, named :func:`kind_row` of the kind.
    """
    arms = tuple(a.label for a in experiment.arms if a.planner != BOUND_PLANNER)
    ref = reference if reference is not None else (arms[0] if arms else "")
    levels: dict[str, SceneLevels] = {}
    rows: list[ArmRow] = []
    keys = [m.key for m in METRICS]
    kinds = {kind_of(s) for s in experiment.scenes}
    groups = [(POOLED, tuple(experiment.scenes))] if len(experiment.scenes) > 1 else []
    if len(kinds) > 1:
        for kd in sorted(kinds):
            members = tuple(s for s in experiment.scenes if kind_of(s) == kd)
            if len(members) > 1:
                groups.append((kind_row(kd), members))
    pooled: dict[str, dict[str, _Values]] = {
        g: {a: {k: {} for k in keys} for a in arms} for g, _ in groups}
    pooled_pairs: dict[str, dict[str, tuple[_Values, _Values]]] = {
        g: {a: ({k: {} for k in keys}, {k: {} for k in keys}) for a in arms if a != ref}
        for g, _ in groups}
    pooled_runs: dict[str, dict[str, list[RunSeries]]] = {
        g: {a: [] for a in arms} for g, _ in groups}
    for i, scene in enumerate(experiment.scenes):
        mine = [g for g, members in groups if scene in members]
        off = i * _STRIDE
        runs = {a: results.select(experiment.id, a, scene) for a in arms}
        lv = scene_levels([r for rs in runs.values() for r in rs], stop_level)
        levels[scene] = lv
        vals = {a: _metric_values(runs[a], lv, off) for a in arms}
        for a in arms:
            pair = None
            if a != ref and ref in runs:
                plv = scene_levels([*runs[a], *runs[ref]], stop_level)
                pa, pr = _metric_values(runs[a], plv, off), _metric_values(runs[ref], plv, off)
                pair = ({k: vals[a][k] if k not in LEVEL_METRICS else pa[k] for k in keys},
                        {k: vals[ref][k] if k not in LEVEL_METRICS else pr[k] for k in keys})
                for g in mine:
                    for k in keys:
                        pooled_pairs[g][a][0][k].update(pair[0][k])
                        pooled_pairs[g][a][1][k].update(pair[1][k])
            rows.append(_row(a, scene, vals[a], pair, runs[a]))
            for g in mine:
                pooled_runs[g][a] += runs[a]
                for k in keys:
                    pooled[g][a][k].update(vals[a][k])
    for g, _ in groups:
        for a in arms:
            rows.append(_row(a, g, pooled[g][a], pooled_pairs[g].get(a), pooled_runs[g][a]))
    return Comparison(experiment.id, ref, arms, tuple(experiment.scenes), levels, tuple(rows))


def judge(diff: Interval | None, metric: Metric) -> str:
    """``"better"``, ``"worse"`` or ``"no difference"`` (interval containing 0); ``""``
    without an interval."""
    up = excludes_zero(diff, 1)
    if up is None:
        return ""
    if up:
        return "better" if metric.better > 0 else "worse"
    if excludes_zero(diff, -1):
        return "worse" if metric.better > 0 else "better"
    return "no difference"
