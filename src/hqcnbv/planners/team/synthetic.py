"""Synthetic team instances: ``K`` robots clustered on an open grid, each
with ``2^b`` disc views (:func:`synthetic_instance`, for the solvers' tests and benchmarks; no
map, no planner)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int, check_positive, check_real
from hqcnbv.planners.team.cost import TeamCost
from hqcnbv.planners.team.terms import team_cost_of_views

__all__ = ["SyntheticSpec", "synthetic_instance", "overlap_fraction"]


@dataclass(frozen=True)
class SyntheticSpec(OptionsMixin):
    """Shape of a synthetic instance (lengths in [cells]).

    Parameters
    ----------
    n_robots, bits : int
        ``K`` and ``b``.
    size : int
        Grid side [cells].
    cluster, reach, radius : float
        Robot spread around the centre, view goals around their robot, view disc radius.
    density : float
        Probability that a disc cell is visible, in ``(0, 1]``.
    lambda_m : float
        Weight of the travel term.
    separation : float
        Two clearances [cells].
    n_used : int, optional
        Used codes per robot (the rest padded); default all ``2^b``.
    """

    n_robots: int = 4
    bits: int = 6
    size: int = 96
    cluster: float = 12.0
    reach: float = 12.0
    radius: float = 7.0
    density: float = 0.7
    lambda_m: float = 0.15
    separation: float = 2.0
    n_used: int | None = None

    def __post_init__(self) -> None:
        check_int(self.n_robots, "n_robots", minimum=1)
        check_int(self.bits, "bits", minimum=1)
        check_int(self.size, "size", minimum=8)
        for name in ("cluster", "reach", "radius", "separation"):
            check_positive(getattr(self, name), name)
        check_real(self.density, "density", low=0.0, high=1.0, low_open=True)
        check_positive(self.lambda_m, "lambda_m", allow_zero=True)
        check_int(self.n_used, "n_used", minimum=1, maximum=1 << self.bits, allow_none=True)


def synthetic_instance(spec: SyntheticSpec, rng: np.random.Generator | int | None = None
                       ) -> TeamCost:
    """A synthetic :class:`TeamCost` of ``spec``, drawn from ``rng``.

    Notes
    -----
    Robot poses are drawn uniformly within ``cluster`` [cells] of the grid centre; each view's
    goal within ``reach`` [cells] of its robot, its cells a disc of ``radius`` [cells] around
    the goal with each cell kept with probability ``density`` (occlusion stand-in). ``u =
    -|V| / scale + lambda_m |goal - pose| / reach`` with ``scale`` the largest ``|V|`` of the
    instance; the pair terms are :func:`~hqcnbv.planners.team.terms.team_cost_of_views`. The
    defaults give about half of the cross-robot view pairs a shared cell
    (:func:`overlap_fraction`).
    """
    gen = np.random.default_rng(rng)
    k, n = spec.n_robots, 1 << spec.bits
    n_used = n if spec.n_used is None else spec.n_used
    centre = spec.size / 2.0
    poses = centre + _in_disc(gen, k, spec.cluster)
    goals = poses[:, None, :] + _in_disc(gen, k * n, spec.reach).reshape(k, n, 2)
    goals = np.clip(goals, 0.0, spec.size - 1e-9)
    rr, cc = np.mgrid[-int(spec.radius):int(spec.radius) + 1,
                      -int(spec.radius):int(spec.radius) + 1]
    disc = rr ** 2 + cc ** 2 <= spec.radius ** 2
    dr, dc = rr[disc], cc[disc]
    used = np.zeros((k, n), dtype=bool)
    used[:, :n_used] = True
    cells: list[list[np.ndarray]] = []
    gains = np.zeros((k, n), dtype=np.int64)
    for i in range(k):
        views = []
        for c in range(n):
            if not used[i, c]:
                views.append(np.zeros(0, dtype=np.int64))
                continue
            r = np.floor(goals[i, c, 1]).astype(int) + dr
            q = np.floor(goals[i, c, 0]).astype(int) + dc
            ok = (r >= 0) & (r < spec.size) & (q >= 0) & (q < spec.size)
            ok &= gen.random(ok.shape) < spec.density
            idx = np.unique(r[ok] * spec.size + q[ok]).astype(np.int64)
            views.append(idx)
            gains[i, c] = idx.size
        cells.append(views)
    scale = float(max(int(gains.max()), 1))
    travel = np.linalg.norm(goals - poses[:, None, :], axis=-1) / spec.reach
    u = -gains / scale + spec.lambda_m * travel
    hi = float(u[used].max())
    span = float(np.ptp(u[used])) or 1.0
    u = np.where(used, u, hi + span)
    return team_cost_of_views(u, cells, goals, poses, n_cells=spec.size ** 2, gain_scale=scale,
                              separation=spec.separation, used=used, gains=gains)


def overlap_fraction(cost: TeamCost) -> float:
    """Share of cross-robot pairs of used views that see at least one common cell."""
    assert cost.overlaps is not None and cost.used is not None
    hit = tot = 0
    for (i, j), ov in zip(cost.pairs, cost.overlaps, strict=True):
        m = cost.used[i][:, None] & cost.used[j][None, :]
        hit += int(np.count_nonzero((ov > 0) & m))
        tot += int(np.count_nonzero(m))
    return hit / tot if tot else 0.0


def _in_disc(gen: np.random.Generator, n: int, radius: float) -> np.ndarray:
    r = radius * np.sqrt(gen.random(n))
    a = 2.0 * np.pi * gen.random(n)
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)
