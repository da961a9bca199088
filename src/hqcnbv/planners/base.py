"""The planner interface: what a planner sees, what it returns, and the registry by name.

A planner sees only the robot's map ``M``, its pose and the static facts of the episode (area
size, resolution, camera, motion rules), never the ground truth. The one exception is the
``oracle`` bound, which is not an online planner.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.motion.model import MotionModel, Point
from hqcnbv.registry import Registry
from hqcnbv.sensor.camera import Camera
from hqcnbv.world.pose import Pose

__all__ = [
    "PlanningContext",
    "Observation",
    "Proposal",
    "Planner",
    "OptionsMixin",
    "check_positive",
    "check_int",
    "check_real",
    "check_choice",
    "register_planner",
    "make_planner",
    "planner_names",
    "planner_class",
]


@dataclass(frozen=True)
class PlanningContext:
    """Static facts of an episode that a planner may use.

    Attributes
    ----------
    width, height : float
        Area size [units].
    resolution : float
        Grid cell size [units/cell].
    camera : Camera
        The robot's camera.
    motion : MotionModel
        The motion rules the loop validates with.
    """

    width: float
    height: float
    resolution: float
    camera: Camera
    motion: MotionModel

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_rows, n_cols)`` of the map."""
        return (int(round(self.height / self.resolution)), int(round(self.width / self.resolution)))


@dataclass(frozen=True)
class Observation:
    """What a planner sees at a step.

    Attributes
    ----------
    map : ndarray of int8, shape (n_rows, n_cols)
        The robot's map ``M`` (-1 unknown, 0 free, 100 occupied), read-only.
    pose : Pose
        The current pose.
    view : int
        Number of views taken so far (1 after the start observation).
    context : PlanningContext
        Static facts of the episode.
    """

    map: NDArray[np.int8]
    pose: Pose
    view: int
    context: PlanningContext


@dataclass(frozen=True)
class Proposal:
    """A planner's answer: the next viewpoint and the path to it.

    Attributes
    ----------
    pose : Pose
        The next viewpoint ``(x, y, theta)``.
    via : tuple of (x, y)
        Intermediate waypoints between the current position and ``pose`` [units]; empty for a
        straight move.
    done : bool
        The planner has nothing left to explore (the loop stops; ``pose`` is ignored).
    diagnostics : Mapping
        JSON-serialisable facts about this step, recorded in the episode.
    """

    pose: Pose
    via: tuple[Point, ...] = ()
    done: bool = False
    diagnostics: Mapping[str, Any] = field(default_factory=dict)


@runtime_checkable
class Planner(Protocol):
    """A next-best-view planner.

    Attributes
    ----------
    name : str
        Registry name.
    options : Any
        A frozen dataclass of every option, with ``to_dict``.
    """

    name: str
    options: Any

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        """Start a new episode; all randomness must come from ``rng``."""
        ...

    def plan(self, obs: Observation) -> Proposal:
        """Propose the next viewpoint from what the robot knows."""
        ...


class OptionsMixin:
    """``to_dict`` / ``from_dict`` for frozen option dataclasses, with checked keys."""

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            v = getattr(self, f.name)
            out[f.name] = v.to_dict() if hasattr(v, "to_dict") else (
                list(v) if isinstance(v, tuple) else v)
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None, *, source: str = "options") -> Any:
        d = dict(d or {})
        fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
        unknown = sorted(set(d) - set(fields))
        if unknown:
            raise ConfigError(f"unknown option(s) {', '.join(unknown)} "
                              f"(known: {', '.join(fields)})", source=source, field=unknown[0])
        kw: dict[str, Any] = {}
        for k, v in d.items():
            default = getattr(cls, k, None) if not isinstance(
                fields[k].default, dataclasses._MISSING_TYPE) else None
            if isinstance(default, tuple) and isinstance(v, list):
                v = tuple(tuple(x) if isinstance(x, list) else x for x in v)
            elif isinstance(default, float) and isinstance(v, int) and not isinstance(v, bool):
                v = float(v)
            kw[k] = v
        try:
            return cls(**kw)
        except ConfigError as exc:
            raise ConfigError(exc.message, source=source, field=exc.field) from None
        except (TypeError, ValueError) as exc:
            raise ConfigError(str(exc), source=source) from None


def check_positive(value: float, name: str, *, allow_zero: bool = False) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value`` is a positive finite number
    (non-negative with ``allow_zero``)."""
    check_real(value, name, low=0.0, low_open=not allow_zero)


def check_int(value: Any, name: str, *, minimum: int = 0) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value`` is an int >= ``minimum``."""
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < minimum:
        raise ConfigError(f"must be an integer >= {minimum}, got {value!r}", field=name)


def check_real(value: Any, name: str, *, low: float = -math.inf, high: float = math.inf,
               low_open: bool = False, high_open: bool = False) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value`` is a finite real in range."""
    ok = (isinstance(value, int | float | np.floating) and not isinstance(value, bool)
          and math.isfinite(value))
    if ok:
        ok = (value > low if low_open else value >= low) and (
            value < high if high_open else value <= high)
    if not ok:
        if low == 0.0 and high == math.inf:
            raise ConfigError(f"must be {'positive' if low_open else 'non-negative'}, "
                              f"got {value!r}", field=name)
        lo, hi = ("(" if low_open else "["), (")" if high_open else "]")
        raise ConfigError(f"must be a finite number in {lo}{low}, {high}{hi}, got {value!r}",
                          field=name)


def check_choice(value: Any, name: str, choices: tuple[str, ...]) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value`` is one of ``choices``."""
    if value not in choices:
        raise ConfigError(f"must be one of {', '.join(map(repr, choices))}, got {value!r}",
                          field=name)


def _load_builtin() -> None:
    import hqcnbv.planners._builtin  # noqa: F401  (registers the shipped planners)


_PLANNERS = Registry("planner", _load_builtin)
_REGISTRY = _PLANNERS.classes


def register_planner(name: str) -> Callable[[type], type]:
    """Class decorator: register a planner class under ``name``.

    The class must have an ``Options`` attribute (a frozen dataclass with ``from_dict``) and
    take ``options`` as its only constructor argument.
    """
    return _PLANNERS.register(name)


def planner_names() -> list[str]:
    """Names of every registered planner."""
    return _PLANNERS.names()


def planner_class(name: str) -> Any:
    """The registered class for ``name``."""
    return _PLANNERS.get(name)


def make_planner(name: str, options: Mapping[str, Any] | Any | None = None) -> Planner:
    """Build a registered planner from its options (a mapping or the options dataclass).

    Examples
    --------
    >>> make_planner("random").name
    'random'
    """
    return _PLANNERS.make(name, options)  # type: ignore[no-any-return]
