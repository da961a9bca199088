"""The team part of an episode record: per-robot tracks, the rounds
(:class:`TeamRecord`, :class:`Round`), and the Explore-Bench metrics (Xu et al., ICRA 2022)
computed from them (:func:`team_metrics`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import jsonable

__all__ = ["TEAM_SCHEMA", "Round", "TeamRecord", "team_metrics", "TEAM_MILESTONES"]

TEAM_SCHEMA = 1
"""Version of the ``team`` block of ``episode.json``."""
TEAM_MILESTONES: tuple[float, ...] = (0.9, 0.95)


@dataclass(frozen=True)
class Round:
    """One synchronous round of a team.

    Attributes
    ----------
    views : tuple of int
        Per robot, the index (into the episode's views) of the view it took this round, or
        -1 when it took none (its proposal was ``done``).
    time : float
        The longest executed move of the round [units of path at unit speed].
    makespan : float
        The sum of the round times so far.
    coverage : float
        The team's coverage after the round.
    robot_coverage : tuple of float
        Each robot's own coverage after the round.
    plan_time_s : float
        Wall time the team planner took for the round [s].
    blocked : tuple of int
        Robots whose goal lay closer than two clearances to another robot's current position
        or to an earlier robot's goal of the round: they stayed and turned in place.
    diagnostics : Mapping
        The team planner's round diagnostics.
    """

    views: tuple[int, ...]
    time: float
    makespan: float
    coverage: float
    robot_coverage: tuple[float, ...]
    plan_time_s: float = 0.0
    blocked: tuple[int, ...] = ()
    diagnostics: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return jsonable({"views": list(self.views), "time": self.time,
                         "makespan": self.makespan, "coverage": self.coverage,
                         "robot_coverage": list(self.robot_coverage),
                         "plan_time_s": self.plan_time_s, "blocked": list(self.blocked),
                         "diagnostics": dict(self.diagnostics)})

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Round:
        return cls(tuple(int(v) for v in d["views"]), float(d["time"]), float(d["makespan"]),
                   float(d["coverage"]), tuple(float(c) for c in d["robot_coverage"]),
                   float(d.get("plan_time_s") or 0.0), tuple(int(b) for b in d.get("blocked", ())),
                   dict(d.get("diagnostics", {})))


@dataclass(frozen=True)
class TeamRecord:
    """Who took which view, and the rounds.

    Attributes
    ----------
    n_robots : int
    starts : tuple of (x, y, theta)
        The robots' start poses [units, rad].
    start_rule : str
        Where the starts came from: ``"scene"``, ``"given"`` or ``"random"``.
    tracks : tuple of tuple of int
        Per robot, the indices of its views, its start view first.
    rounds : tuple of Round
        Round 0 is the start views (time 0).
    schema : int

    Notes
    -----
    A team episode's :attr:`~hqcnbv.loop.episode.Episode.views` are every robot's views in
    the order they were taken: the ``K`` start views (round 0), then round by round, robot 0
    first; a view's ``coverage`` is the team's after it, and its ``path_length`` the team's
    cumulative path (so ``Episode.total_path_length`` is the total path over all robots).
    The record adds which view is whose (:attr:`tracks`) and the rounds (:class:`Round`).
    ``TEAM_SCHEMA`` versions the block; a record without it is a single-robot episode.
    """

    n_robots: int
    starts: tuple[tuple[float, float, float], ...]
    start_rule: str
    tracks: tuple[tuple[int, ...], ...]
    rounds: tuple[Round, ...]
    schema: int = TEAM_SCHEMA

    @property
    def makespan(self) -> float:
        return self.rounds[-1].makespan if self.rounds else 0.0

    def makespan_to(self, level: float) -> float | None:
        """Makespan at the end of the first round reaching team coverage ``level``."""
        for r in self.rounds:
            if r.coverage >= level - 1e-12:
                return r.makespan
        return None

    def to_dict(self) -> dict[str, Any]:
        return {"schema": self.schema, "n_robots": self.n_robots,
                "starts": [list(s) for s in self.starts], "start_rule": self.start_rule,
                "tracks": [list(t) for t in self.tracks],
                "rounds": [r.to_dict() for r in self.rounds]}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], *, source: str = "episode") -> TeamRecord:
        schema = d.get("schema")
        if schema != TEAM_SCHEMA:
            raise ConfigError(f"team record schema {schema!r} is not {TEAM_SCHEMA}",
                              source=source, field="team.schema")
        try:
            return cls(int(d["n_robots"]), tuple(tuple(float(v) for v in s)  # type: ignore[misc]
                                                 for s in d["starts"]),
                       str(d.get("start_rule", "given")),
                       tuple(tuple(int(i) for i in t) for t in d["tracks"]),
                       tuple(Round.from_dict(r) for r in d["rounds"]), int(schema))
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"not a team record ({exc})", source=source,
                              field="team") from None


def team_metrics(record: TeamRecord, step_lengths: Sequence[float]) -> dict[str, Any]:
    """The Explore-Bench metrics of a team episode.

    Parameters
    ----------
    record : TeamRecord
    step_lengths : sequence of float
        Every view's ``step_length`` [units], in the episode's order.

    Notes
    -----
    - ``makespan``: the sum of the rounds' times, a round's time being its longest move at
      unit speed [units of path = units of time];
    - ``makespan_to``: the makespan at the end of the first round whose team coverage
      reaches 0.9 / 0.95 (``None`` if never);
    - ``total_path``: the executed path over all robots [units]; ``robot_path`` per robot;
    - ``overlap_rate``: ``sum_i c_i - c`` with ``c_i`` robot ``i``'s own coverage (the free
      cells its own camera observed over all free cells) and ``c`` the team's: 0 when no
      cell was seen by two robots, up to ``K - 1``;
    - ``coverage_spread``: the population standard deviation of the final ``c_i``.
    """
    robot_path = [float(sum(step_lengths[i] for i in t)) for t in record.tracks]
    last = record.rounds[-1] if record.rounds else None
    robot_cov = list(last.robot_coverage) if last else []
    team_cov = last.coverage if last else 0.0
    times = [r.time for r in record.rounds[1:]]
    return {
        "n_rounds": max(len(record.rounds) - 1, 0),
        "makespan": record.makespan,
        "makespan_to": {f"{m:g}": record.makespan_to(m) for m in TEAM_MILESTONES},
        "total_path": float(sum(robot_path)),
        "robot_path": robot_path,
        "robot_coverage": robot_cov,
        "overlap_rate": float(sum(robot_cov) - team_cov),
        "coverage_spread": float(np.std(robot_cov)) if robot_cov else 0.0,
        "round_time_median": float(np.median(times)) if times else 0.0,
        "blocked_goals": int(sum(len(r.blocked) for r in record.rounds)),
    }
