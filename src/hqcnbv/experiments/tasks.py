"""The suite and its tasks: which runs a reproduction makes (a *task* is one run, scene x planner
x options x seed, of the experiments of :mod:`hqcnbv.experiments.experiment_table`), and how
they are seeded.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError, HqcnbvError
from hqcnbv.experiments.experiment_table import (
    BOUND_PLANNER,
    HELD_OUT,
    NOISE,
    Experiment,
    default_experiments,
)
from hqcnbv.foundation.io import jsonable
from hqcnbv.foundation.validation import check_int, check_real

__all__ = [
    "SUITE_BUDGET_S",
    "TEAM_SUITE_BUDGET_S",
    "SuiteConfig",
    "TaskSpec",
    "default_suite",
    "quick_suite",
    "build_tasks",
    "config_hash",
    "canonical_json",
    "seed_sequence",
    "resolve_options",
    "quick_heldout_scenes",
]


def canonical_json(obj: Any) -> str:
    """Canonical JSON: sorted keys, no whitespace, strict (no NaN)."""

    return json.dumps(jsonable(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def config_hash(config: Mapping[str, Any]) -> str:
    """SHA-256 (first 16 hex digits) of the canonical JSON of a run configuration."""
    return hashlib.sha256(canonical_json(config).encode("utf-8")).hexdigest()[:16]


def seed_sequence(master_seed: int, seed_index: int) -> np.random.SeedSequence:
    """The seed of run ``seed_index``: ``SeedSequence(entropy=master_seed, spawn_key=(i,))``.

    Notes
    -----
    A run's seed depends only on the master seed and its seed index, never on which other runs
    exist, and every arm sees the same seeds (common random numbers across planners).
    """
    return np.random.SeedSequence(entropy=master_seed, spawn_key=(seed_index,))


@dataclass(frozen=True)
class SuiteConfig:
    """Everything that defines a reproduction sweep.

    Parameters
    ----------
    experiments : tuple of Experiment
        The experiment table.
    seeds : int
        Seeds per arm and scene (an experiment may use fewer).
    master_seed : int
        Entropy of every run's :class:`~numpy.random.SeedSequence`.
    max_views : Mapping of str to int
        View budget per scene (the start view counts); ``"*"`` is the fallback.
    coverage_target : float
        The loop's coverage target; 1.0 runs to the budget so that curves extend.
    stall_views : int, optional
        The loop stops after this many views without new cells (``None``: never).
    resolution : float, optional
        Override every scene's grid resolution [units/cell] (``None``: the scene's own).
    planner_defaults : Mapping of str to Mapping
        Options applied to every arm of a planner before the arm's own options.
    oracle_levels : tuple of float
        Coverage levels of the oracle bound.
    stop_level : float
        The cap of a comparison's common coverage level: path length and efficiency are
        read at the highest level, at most this, that every run compared reached
        (:mod:`hqcnbv.experiments.metrics`).
    sample_views : tuple of tuple of int
        E6: groups of consecutive views to draw.
    quick : bool
        Whether this is the small CI configuration.
    only : tuple of str
        Experiment ids selected (empty: all).
    """

    experiments: tuple[Experiment, ...]
    seeds: int = 10
    master_seed: int = 2025
    max_views: Mapping[str, int] = field(
        default_factory=lambda: {"S1": 40, "S2": 40, "S3": 40, "S4": 80, "*": 40})
    coverage_target: float = 1.0
    stall_views: int | None = 10
    resolution: float | None = None
    planner_defaults: Mapping[str, Mapping[str, Any]] = field(
        default_factory=lambda: {"hqc": {"engine": "statevector"}})
    oracle_levels: tuple[float, ...] = (0.9, 0.95)
    stop_level: float = 0.95
    sample_views: tuple[tuple[int, ...], ...] = ((2, 3, 4), (6, 7, 8))
    quick: bool = False
    only: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        check_int(self.seeds, "seeds", minimum=1)
        check_int(self.master_seed, "master_seed")
        check_real(self.coverage_target, "coverage_target", low=0.0, high=1.0, low_open=True)
        ids = [e.id for e in self.experiments]
        if len(set(ids)) != len(ids):
            raise ConfigError(f"duplicate experiment ids {ids}", field="experiments")
        unknown = [o for o in self.only if o not in ids]
        if unknown:
            raise ConfigError(f"unknown experiment(s) {', '.join(unknown)} "
                              f"(known: {', '.join(e.id for e in self.experiments)})",
                              source="--only")

    def views_for(self, scene: str, experiment: Experiment | None = None) -> int:
        """The view budget of ``scene`` (an experiment's own budget wins)."""
        if experiment is not None and experiment.max_views is not None:
            return experiment.max_views
        mv = dict(self.max_views)
        return int(mv.get(scene, mv.get("*", 40)))

    def selected(self) -> tuple[Experiment, ...]:
        """The experiments selected by ``only``."""
        return tuple(e for e in self.experiments if not self.only or e.id in self.only)

    def experiment(self, exp_id: str) -> Experiment | None:
        """The experiment ``exp_id`` if it is selected."""
        for e in self.selected():
            if e.id == exp_id:
                return e
        return None

    def to_dict(self) -> dict[str, Any]:
        return {
            "experiments": [e.to_dict() for e in self.experiments],
            "seeds": self.seeds, "master_seed": self.master_seed,
            "max_views": dict(self.max_views), "coverage_target": self.coverage_target,
            "stall_views": self.stall_views, "resolution": self.resolution,
            "planner_defaults": {k: dict(v) for k, v in self.planner_defaults.items()},
            "oracle_levels": list(self.oracle_levels), "stop_level": self.stop_level,
            "sample_views": [list(g) for g in self.sample_views],
            "quick": self.quick, "only": list(self.only),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SuiteConfig:
        try:
            return cls(
                experiments=tuple(Experiment.from_dict(e) for e in d["experiments"]),
                seeds=int(d["seeds"]), master_seed=int(d["master_seed"]),
                max_views={str(k): int(v) for k, v in d["max_views"].items()},
                coverage_target=float(d["coverage_target"]),
                stall_views=d.get("stall_views"), resolution=d.get("resolution"),
                planner_defaults={k: dict(v) for k, v in d.get("planner_defaults", {}).items()},
                oracle_levels=tuple(float(x) for x in d.get("oracle_levels", (0.9, 0.95))),
                stop_level=float(d.get("stop_level", 0.95)),
                sample_views=tuple(tuple(int(v) for v in g) for g in d.get("sample_views", ())),
                quick=bool(d.get("quick", False)), only=tuple(d.get("only", ())),
            )
        except HqcnbvError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"malformed suite description ({exc!r})", source="suite.json") \
                from None


#: The default suite's budget on 2 cores without the team experiment, and with it [s] (its
#: report prints the measured times against them).
SUITE_BUDGET_S = 15 * 60.0
TEAM_SUITE_BUDGET_S = 20 * 60.0


def default_suite(*, seeds: int = 10, master_seed: int = 2025,
                  only: Sequence[str] = ()) -> SuiteConfig:
    """The full reproduction: every experiment, ``seeds`` seeds, 40 views (80 on S4)."""
    return SuiteConfig(default_experiments(), seeds=seeds, master_seed=master_seed,
                       only=tuple(only))


def quick_suite(*, seeds: int = 2, master_seed: int = 2025,
                only: Sequence[str] = ()) -> SuiteConfig:
    """A small configuration for CI that still exercises every experiment and figure.

    Two seeds, 6 views (8 on S4), scenes at 0.5 units/cell, 10 optimiser iterations and 64
    shots for ``hqc``; timing with one seed and 3 views; the held-out experiment on one scene
    of each generated kind and one real map (:func:`quick_heldout_scenes`); the device-noise
    experiment with its Torino arm only, one seed; the team experiment on one scene with at
    most two robots; no oracle bound
    (its MILP takes tens of seconds per scene even on a coarse lattice).
    """
    exps = []
    for e in default_experiments():
        if e.kind == "timing":
            e = replace(e, seeds=1, max_views=3)
        if e.id == HELD_OUT:
            e = replace(e, scenes=quick_heldout_scenes(e.scenes))
        if e.kind == "team":
            # one scene, two robots at most: the team loop, rows, tables and claims end to end
            e = replace(e, scenes=quick_heldout_scenes(e.scenes)[:1],
                        arms=tuple(a for a in e.arms if a.robots <= 2))
        if e.id == NOISE:
            # one device arm, one seed: the ibm engine end to end, with a faithful re-run
            e = replace(e, arms=tuple(a for a in e.arms if a.label == "Torino"), seeds=1)
        # the oracle's MILP takes tens of seconds per scene even on a coarse lattice: not CI
        e = replace(e, arms=tuple(a for a in e.arms if a.planner != BOUND_PLANNER))
        exps.append(e)
    return SuiteConfig(
        tuple(exps), seeds=seeds, master_seed=master_seed,
        max_views={"S1": 6, "S2": 6, "S3": 6, "S4": 8, "*": 6},
        resolution=0.5,
        planner_defaults={"hqc": {"engine": "statevector", "iterations": 10, "shots": 64}},
        sample_views=((2, 3), (4, 5)), quick=True, only=tuple(only),
    )


def quick_heldout_scenes(scenes: Sequence[str]) -> tuple[str, ...]:
    """The held-out slice of the quick suite: the first scene of each generated kind and the
    first real map."""
    from hqcnbv.experiments.scenes import GEN_PREFIX, MAP_PREFIX

    out: list[str] = []
    kinds: set[str] = set()
    for ref in scenes:
        if ref.startswith(GEN_PREFIX):
            kind = ref.split(":")[1]
            if kind not in kinds:
                kinds.add(kind)
                out.append(ref)
    maps = [ref for ref in scenes if ref.startswith(MAP_PREFIX)]
    return (*out, *maps[:1])


@dataclass(frozen=True)
class TaskSpec:
    """One run of the sweep.

    Attributes
    ----------
    id : str
        Hash of ``config`` (the run file is ``runs/<id>.json``).
    config : Mapping
        The full run configuration (JSON): kind (``"episode"`` or ``"bound"``), scene,
        scene hash, resolution, planner, resolved options, seed (entropy and spawn key),
        seed index, coverage target, view budget, stall views (episode) or levels (bound).
    memberships : tuple of (str, str)
        ``(experiment id, arm label)`` pairs using this run.
    """

    id: str
    config: Mapping[str, Any]
    memberships: tuple[tuple[str, str], ...]

    @property
    def scene(self) -> str:
        return str(self.config["scene"])

    @property
    def planner(self) -> str:
        return str(self.config["planner"])

    @property
    def seed_index(self) -> int:
        return int(self.config.get("seed_index", 0))

    @property
    def cost(self) -> float:
        """Rough relative cost used to schedule expensive tasks first."""
        weight = 20.0 if self.planner == "hqc" else (5.0 if self.planner == BOUND_PLANNER else 1.0)
        return weight * float(self.config.get("max_views", 10)) * int(self.config.get("robots", 1))


def resolve_options(planner: str, options: Mapping[str, Any]) -> dict[str, Any]:
    """Every option of ``planner`` (defaults filled in), so that the run hash covers them.

    If the planner is not registered (yet) or rejects the options, the given options are
    returned unchanged; the run then fails cleanly and is recorded with the error.
    """
    if planner == BOUND_PLANNER:
        return dict(options)
    from hqcnbv.planners import make_planner

    try:
        opts = make_planner(planner, dict(options)).options
    except HqcnbvError:
        return dict(options)

    resolved = opts.to_dict() if hasattr(opts, "to_dict") else dict(options)
    return dict(jsonable(resolved))


def _scene_hash(name: str, resolution: float | None, cache: dict[tuple[str, float | None], str]
                ) -> str | None:
    key = (name, resolution)
    if key not in cache:
        from hqcnbv.experiments.scenes import resolve_scene

        try:
            cache[key] = resolve_scene(name, resolution).geometry_hash
        except HqcnbvError:
            cache[key] = ""
    return cache[key] or None


def build_tasks(suite: SuiteConfig) -> list[TaskSpec]:
    """Every run of the selected experiments, deduplicated by configuration hash.

    The order is deterministic: experiment table order, then scene, arm and seed.

    Notes
    -----
    Tasks shared by several experiments (e.g. HQC-NBV with the full ansatz and the complete
    Hamiltonian on S1 appears in E1, E2, E4 and E5) are run once: a task is identified by the hash
    of its full configuration.

    An episode task of an experiment with random starts carries ``"start": "random"``: its start
    pose is drawn from its seed and its scene (:func:`hqcnbv.loop.starts.random_start`), so
    every arm of the same seed starts from the same pose. Tasks of the paper's E1-E6 carry no
    ``start`` (the scene's own start) and keep their configuration hashes.

    A task of a team experiment carries ``robots`` (its arm's team size, 1 included): it runs
    the team loop (:func:`hqcnbv.loop.explore_team`), its ``max_views`` counting rounds, and
    its random starts are :func:`hqcnbv.loop.starts.random_starts` of its seed (robot 0's is
    the single-robot start of the same seed).
    """
    by_id: dict[str, tuple[dict[str, Any], list[tuple[str, str]]]] = {}
    resolved: dict[str, dict[str, Any]] = {}
    scene_hashes: dict[tuple[str, float | None], str] = {}
    for exp in suite.selected():
        n_seeds = exp.seeds if exp.seeds is not None else suite.seeds
        n_seeds = min(n_seeds, suite.seeds)
        for scene in exp.scenes:
            for arm in exp.arms:
                merged = {**dict(suite.planner_defaults.get(arm.planner, {})), **arm.options}
                key = f"{arm.planner}|{canonical_json(merged)}"
                if key not in resolved:
                    resolved[key] = resolve_options(arm.planner, merged)
                base: dict[str, Any] = {
                    "scene": scene,
                    "scene_hash": _scene_hash(scene, suite.resolution, scene_hashes),
                    "resolution": suite.resolution,
                    "planner": arm.planner,
                    "options": resolved[key],
                }
                if arm.planner == BOUND_PLANNER:
                    seeds: Iterable[int] = (0,)
                    base.update(kind="bound", levels=list(suite.oracle_levels))
                else:
                    seeds = range(n_seeds)
                    target = (suite.coverage_target if exp.coverage_target is None
                              else exp.coverage_target)
                    base.update(kind="episode", coverage_target=target,
                                max_views=suite.views_for(scene, exp),
                                stall_views=suite.stall_views)
                    if exp.kind == "team":
                        base["robots"] = arm.robots
                if arm.planner != BOUND_PLANNER and exp.start == "random":
                    base["start"] = "random"
                for i in seeds:
                    cfg = dict(base, seed_index=i,
                               seed={"entropy": suite.master_seed, "spawn_key": [i]})
                    tid = config_hash(cfg)
                    if tid not in by_id:
                        by_id[tid] = (cfg, [])
                    member = (exp.id, arm.label)
                    if member not in by_id[tid][1]:
                        by_id[tid][1].append(member)
    return [TaskSpec(tid, cfg, tuple(members)) for tid, (cfg, members) in by_id.items()]
