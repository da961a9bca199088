"""A public conformance checker that every planner must pass (like Gymnasium's ``check_env``)."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from hqcnbv.errors import HqcnbvError
from hqcnbv.foundation.io import jsonable, strip_timing
from hqcnbv.loop.env import ExplorationEnv, Seed, StepResult
from hqcnbv.loop.episode import View
from hqcnbv.loop.explore import rollout
from hqcnbv.planners.base import Observation, Planner, Proposal, make_planner
from hqcnbv.world.scene import Scene, load_scene

__all__ = ["check_planner", "PlannerCheckError"]


class PlannerCheckError(HqcnbvError, AssertionError):
    """A planner broke the planner contract."""


def _fail(name: str, msg: str) -> PlannerCheckError:
    return PlannerCheckError(msg, source=f"planner {name}")


def check_planner(
    planner: str | Callable[[], Planner],
    *,
    scenes: tuple[str | Scene, ...] = ("S1", "S3"),
    max_views: int = 5,
    seed: int = 7,
) -> None:
    """Check that a planner keeps the planner contract; raise :class:`PlannerCheckError` if not.

    Parameters
    ----------
    planner : str or callable
        A registered name, or a factory returning a fresh planner.
    scenes : tuple
        Scenes (names or objects) to run short episodes on.
    max_views : int
        Views per episode.
    seed : int
        Seed of the episodes.

    Notes
    -----
    ``check_planner`` runs a planner through short episodes of the loop's
    :class:`~hqcnbv.loop.env.ExplorationEnv` and checks, at every step, that it keeps the contract
    of :class:`hqcnbv.planners.base.Planner`:

    - it has a ``name`` and frozen ``options`` that round-trip through ``to_dict`` / ``from_dict``;
    - ``plan`` returns a :class:`Proposal` with a finite pose inside the area (or ``done``), finite
      waypoints, and JSON-serialisable diagnostics;
    - it does not write to the map it is given (the loop hands it a read-only view);
    - its randomness comes only from the generator ``reset`` gives it: the same seed gives the
      same episode, on two fresh instances;
    - it sees no ground truth: an :class:`Observation` carries only the map, the pose and the
      context (this is by construction; the checker cannot see inside a planner).

    Examples
    --------
    >>> check_planner("random", scenes=("S2",), max_views=3)
    """
    factory = _factory(planner)
    first = factory()
    name = _check_name(first)
    _check_options(first, name)
    for sc in scenes:
        scene = load_scene(sc) if isinstance(sc, str) else sc
        _check_determinism(factory, name, scene, max_views=max_views, seed=seed)


def _factory(planner: str | Callable[[], Planner]) -> Callable[[], Planner]:
    if not isinstance(planner, str):
        return planner
    name = planner

    def factory() -> Planner:
        return make_planner(name)

    return factory


def _check_name(p: Any) -> str:
    """The planner's name, once it is known to implement the protocol."""
    raw_name = getattr(p, "name", None)
    if not isinstance(raw_name, str) or not raw_name:
        raise _fail(str(raw_name), "has no string `name`")
    if not isinstance(p, Planner):
        raise _fail(raw_name, "does not implement reset(context, rng) and plan(obs)")
    return raw_name


def _check_options(p: Planner, name: str) -> None:
    """Options are a frozen dataclass that round-trips through JSON."""
    opts: Any = getattr(p, "options", None)
    opts_cls: Any = type(opts)
    is_dataclass = dataclasses.is_dataclass(opts_cls)  # kept apart: it would narrow opts_cls
    if opts is None or not is_dataclass:
        raise _fail(name, "`options` must be a dataclass")
    try:
        d = opts.to_dict()
        again = opts_cls.from_dict(json.loads(json.dumps(jsonable(d))))
    except Exception as exc:  # noqa: BLE001 - report any failure as a contract break
        raise _fail(name, f"options do not round-trip through to_dict/from_dict: {exc}") from exc
    if jsonable(again.to_dict()) != jsonable(d):
        raise _fail(name, "options change when round-tripped through to_dict/from_dict")
    if not opts_cls.__dataclass_params__.frozen:
        raise _fail(name, "options dataclass must be frozen")


def _check_determinism(factory: Callable[[], Planner], name: str, scene: Scene, *,
                       max_views: int, seed: int) -> None:
    """Two fresh instances, checked at every step, give the same episode and proposals."""
    runs = []
    for _ in range(2):
        env = _CheckingEnv(scene, name, max_views=max_views)
        episode = rollout(env, factory(), seed=seed)
        runs.append((strip_timing(episode.to_dict()), [_proposal_key(p) for p in env.proposals]))
    (ep1, pr1), (ep2, pr2) = runs
    if ep1 != ep2:
        raise _fail(name, f"not deterministic: the same seed gave different episodes on "
                    f"{scene.name}")
    if pr1 != pr2:
        raise _fail(name, f"not deterministic: different proposals on {scene.name}")


def _proposal_key(p: Proposal) -> Any:
    if p.done:  # the pose of a done proposal is ignored
        return (True,)
    return (False, tuple(p.pose), tuple(map(tuple, p.via)))


class _CheckingEnv(ExplorationEnv):
    """The loop's environment, checking every proposal before it executes it.

    The map changes only inside :meth:`reset` and :meth:`step`, so a map that differs from
    the one the last observation showed was written by the planner.
    """

    def __init__(self, scene: Scene, planner_name: str, *, max_views: int):
        super().__init__(scene, max_views=max_views, stall_views=None)
        self.planner_name = planner_name
        self.proposals: list[Proposal] = []
        self._shown = np.empty((0, 0), dtype=np.int8)

    def reset(self, *, seed: Seed = None) -> tuple[Observation, View]:
        obs, start = super().reset(seed=seed)
        self._show(obs)
        return obs, start

    def step(self, proposal: Proposal, *, plan_time_s: float = 0.0) -> StepResult:
        self._check(proposal)
        self.proposals.append(proposal)
        result = super().step(proposal, plan_time_s=plan_time_s)
        self._show(result.observation)
        return result

    def _show(self, obs: Observation) -> None:
        if obs.map.flags.writeable:
            raise _fail(self.planner_name, "the loop must give a read-only map")
        self._shown = np.array(obs.map, copy=True)

    def _check(self, prop: Any) -> None:
        name = self.planner_name
        if not isinstance(prop, Proposal):
            raise _fail(name, f"plan() returned {type(prop).__name__}, not Proposal")
        if not np.array_equal(self._shown, self.world.map):
            raise _fail(name, "plan() changed the map")
        try:
            json.dumps(jsonable(dict(prop.diagnostics)), allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise _fail(name, f"diagnostics are not JSON-serialisable: {exc}") from exc
        if prop.done:
            return
        x, y, th = prop.pose
        if not all(isinstance(v, int | float) and math.isfinite(v) for v in (x, y, th)):
            raise _fail(name, f"non-finite pose {prop.pose}")
        if not (0.0 <= x <= self.scene.width and 0.0 <= y <= self.scene.height):
            raise _fail(name, f"pose {prop.pose} outside the area")
        for wx, wy in prop.via:
            if not (math.isfinite(wx) and math.isfinite(wy)):
                raise _fail(name, f"non-finite waypoint {(wx, wy)}")
