"""Options of the ``tour`` planner."""

from __future__ import annotations

from dataclasses import dataclass

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_positive

__all__ = ["TourOptions"]


@dataclass(frozen=True)
class TourOptions(OptionsMixin):
    """Options of the ``tour`` planner (defaults tuned on the tuning split only, see
    ``docs/paper-mapping.md``).

    Parameters
    ----------
    gain : str
        What a viewpoint's predicted gain counts [cells]: ``"side"``, the cluster's unknown
        side it would see (FUEL's coverage of the cluster); ``"view"``, every unknown cell
        it would see (the package's view gain, as ``greedy``). See
        :mod:`hqcnbv.planners.tour.viewpoints`.
    gain_threshold : int
        Smallest predicted gain [cells] of a viewpoint that makes it a tour target. Clusters
        with no viewpoint at or above it are visited only when no cluster has one (a
        viewpoint with any positive gain then qualifies), so the threshold orders the work
        and never ends an episode early.
    relative_threshold : float
        With no cluster above ``gain_threshold``, the targets are the clusters with a
        viewpoint of at least ``relative_threshold`` times the best predicted gain of any
        (and at least one cell): the tail of an episode visits the largest remaining pockets
        first instead of every pocket in travel order (0: every positive gain).
    n_viewpoints : int
        Viewpoints kept per cluster, the best by predicted gain at distinct positions; the
        local refinement chooses among them.
    refine_depth : int
        Clusters at the head of the tour whose viewpoints the local refinement chooses
        jointly (1: the tour's first viewpoint, refined alone).
    exact_max : int
        Largest number of clusters whose tour is solved exactly (Held-Karp dynamic
        programme); above it OR-Tools' routing solver with guided local search.
    solution_limit : int
        Solutions the guided local search may generate per step: the solver's budget, a
        count so that episodes are deterministic.
    turn_weight : float
        Cost of turning [units of path per rad] added to every tour and refinement edge as
        ``turn_weight * |heading change|`` (FUEL's yaw term).
    gain_weight : float
        Reward of predicted gain in the refinement [units of path per cell]: a viewpoint's
        cost is lowered by ``gain_weight * gain`` (0: FUEL's pure path-and-turn cost).
    start_gain_weight : float
        Reward of the next viewpoint's predicted gain in the global tour [units of path per
        cell]: the tour's edge from the robot to a cluster's best viewpoint is lowered by
        ``start_gain_weight * gain``, so that the tour starts at a richer cluster when that
        lengthens it by less than the reward (0: FUEL's pure path-and-turn tour).
    min_frontier_size : float
        Frontier clusters shorter than this [units] are not tour targets while longer ones
        with a qualifying viewpoint exist.
    split_radius : float
        A cluster with a cell further than this from its centroid [units] is split in two
        along its principal axis, recursively (FUEL's cluster splitting).
    sample_radii : tuple of float
        Radii [units] of the rings around a cluster's centroid on which viewpoint positions
        are sampled (0: the centroid itself).
    sample_angles : int
        Positions per ring of positive radius, evenly spaced.
    n_headings : int
        Headings tried at every sampled position, evenly spaced from 0.
    snap_distance : float, optional
        For clusters without a reachable sampled viewpoint: largest distance from a frontier
        cell to its approach goal [units] (as the ``frontier`` planner); ``None``: the motion
        radius plus two cells.
    wall_prior : bool
        In the gain model, an unknown cell 8-adjacent to a known occupied cell stops rays
        (it still counts itself when reached): the continuation of a wall seen at a grazing
        angle stays unobserved, and rays through it would count the wall's inside, from every
        pose along it, however often it is looked at.
    drop_unseen : bool
        An unknown cell that a view was predicted to see but left unknown stops counting in
        the gain (it lies behind an occluder the map does not know, typically inside a wall;
        see :meth:`hqcnbv.planners.tour.TourPlanner._note_unseen`). Such cells still pass
        rays and stay unknown; they only no longer attract views.
    tabu : bool
        Never propose again a viewpoint (cell, heading) whose view left the map unchanged
        (the gain model is optimistic, so such a viewpoint could otherwise be proposed
        forever).
    """

    gain: str = "view"
    gain_threshold: int = 150
    relative_threshold: float = 0.5
    n_viewpoints: int = 3
    refine_depth: int = 3
    exact_max: int = 10
    solution_limit: int = 10
    turn_weight: float = 0.5
    gain_weight: float = 0.1
    start_gain_weight: float = 0.0
    min_frontier_size: float = 0.75
    split_radius: float = 3.0
    sample_radii: tuple[float, ...] = (0.0, 2.0, 4.0)
    sample_angles: int = 8
    n_headings: int = 16
    snap_distance: float | None = None
    wall_prior: bool = False
    drop_unseen: bool = True
    tabu: bool = True

    def __post_init__(self) -> None:
        check_choice(self.gain, "gain", ("side", "view"))
        check_count(self.gain_threshold, "gain_threshold", minimum=1)
        check_positive(self.relative_threshold, "relative_threshold", allow_zero=True)
        if self.relative_threshold > 1.0:
            raise ConfigError("at most 1 (a fraction of the best gain)",
                              field="relative_threshold")
        check_count(self.n_viewpoints, "n_viewpoints", minimum=1)
        check_count(self.refine_depth, "refine_depth", minimum=1)
        check_count(self.exact_max, "exact_max", minimum=1)
        if self.exact_max > 16:
            raise ConfigError("at most 16 (the dynamic programme holds 2**exact_max states "
                              "per cluster)", field="exact_max")
        check_count(self.solution_limit, "solution_limit", minimum=1)
        check_positive(self.turn_weight, "turn_weight", allow_zero=True)
        check_positive(self.gain_weight, "gain_weight", allow_zero=True)
        check_positive(self.start_gain_weight, "start_gain_weight", allow_zero=True)
        check_positive(self.min_frontier_size, "min_frontier_size", allow_zero=True)
        check_positive(self.split_radius, "split_radius")
        if not isinstance(self.sample_radii, tuple) or not self.sample_radii:
            raise ConfigError("must be a non-empty list of radii [units]", field="sample_radii")
        for r in self.sample_radii:
            check_positive(r, "sample_radii", allow_zero=True)
        check_count(self.sample_angles, "sample_angles", minimum=1)
        check_count(self.n_headings, "n_headings", minimum=1)
        if self.snap_distance is not None:
            check_positive(self.snap_distance, "snap_distance", allow_zero=True)
