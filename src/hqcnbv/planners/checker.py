"""A public conformance checker that every planner must pass (like Gymnasium's ``check_env``).

``check_planner`` runs a planner through short episodes and checks that it keeps the contract
of :class:`hqcnbv.planners.base.Planner`:

- it has a ``name`` and frozen ``options`` that round-trip through ``to_dict`` / ``from_dict``;
- ``plan`` returns a :class:`Proposal` with a finite pose inside the area (or ``done``), finite
  waypoints, and JSON-serialisable diagnostics;
- it does not write to the map it is given (the loop hands it a read-only view);
- its randomness comes only from the generator ``reset`` gives it: the same seed gives the
  same episode, on two fresh instances;
- it sees no ground truth: an :class:`Observation` carries only the map, the pose and the
  context (this is by construction; the checker cannot see inside a planner).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from hqcnbv.errors import HqcnbvError
from hqcnbv.foundation.io import jsonable, strip_timing
from hqcnbv.loop.explore import explore
from hqcnbv.planners.base import Planner, Proposal, make_planner
from hqcnbv.world.scene import Scene, load_scene

__all__ = ["check_planner", "PlannerCheckError"]


class PlannerCheckError(HqcnbvError, AssertionError):
    """A planner broke the planner contract."""


def _fail(name: str, msg: str) -> PlannerCheckError:
    return PlannerCheckError(msg, source=f"planner {name}")


_strip_timing = strip_timing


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

    Examples
    --------
    >>> check_planner("random", scenes=("S2",), max_views=3)
    """
    factory: Callable[[], Planner]
    if isinstance(planner, str):
        name = planner

        def factory() -> Planner:
            return make_planner(name)
    else:
        factory = planner
    p = factory()
    raw_name = getattr(p, "name", None)
    if not isinstance(raw_name, str) or not raw_name:
        raise _fail(str(raw_name), "has no string `name`")
    name = raw_name
    if not isinstance(p, Planner):
        raise _fail(name, "does not implement reset(context, rng) and plan(obs)")
    opts: Any = getattr(p, "options", None)
    opts_cls: Any = type(opts)
    is_dataclass = dataclasses.is_dataclass(opts_cls)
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

    for sc in scenes:
        scene = load_scene(sc) if isinstance(sc, str) else sc
        runs = []
        for _ in range(2):
            inst = factory()
            proposals: list[Proposal] = []
            _wrap_plan(inst, proposals, scene, name)
            ep = explore(scene, inst, max_views=max_views, seed=seed, stall_views=None)
            runs.append((ep, proposals))
        (ep1, pr1), (ep2, pr2) = runs
        r1, r2 = _strip_timing(ep1.to_dict()), _strip_timing(ep2.to_dict())
        if r1 != r2:
            raise _fail(name, f"not deterministic: the same seed gave different episodes on "
                        f"{scene.name}")
        if [_proposal_key(p) for p in pr1] != [_proposal_key(p) for p in pr2]:
            raise _fail(name, f"not deterministic: different proposals on {scene.name}")


def _proposal_key(p: Proposal) -> Any:
    return (tuple(p.pose), tuple(map(tuple, p.via)), p.done)


def _wrap_plan(inst: Planner, log: list[Proposal], scene: Scene, name: str) -> None:
    plan = inst.plan

    def checked(obs: Any) -> Proposal:
        before = np.array(obs.map, copy=True)
        if obs.map.flags.writeable:
            raise _fail(name, "the loop must give a read-only map")
        prop = plan(obs)
        if not isinstance(prop, Proposal):
            raise _fail(name, f"plan() returned {type(prop).__name__}, not Proposal")
        if not np.array_equal(before, obs.map):
            raise _fail(name, "plan() changed the map")
        try:
            json.dumps(jsonable(dict(prop.diagnostics)), allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise _fail(name, f"diagnostics are not JSON-serialisable: {exc}") from exc
        if not prop.done:
            x, y, th = prop.pose
            if not all(isinstance(v, int | float) and math.isfinite(v) for v in (x, y, th)):
                raise _fail(name, f"non-finite pose {prop.pose}")
            if not (0.0 <= x <= scene.width and 0.0 <= y <= scene.height):
                raise _fail(name, f"pose {prop.pose} outside the area")
            for wx, wy in prop.via:
                if not (math.isfinite(wx) and math.isfinite(wy)):
                    raise _fail(name, f"non-finite waypoint {(wx, wy)}")
        log.append(prop)
        return prop

    inst.plan = checked  # type: ignore[method-assign]
