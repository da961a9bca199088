"""Options of the ``objective`` formulation (``HQCOptions.objective``)."""

from __future__ import annotations

from dataclasses import dataclass

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import (
    check_bool,
    check_choice,
    check_int,
    check_positive,
    check_real,
)
from hqcnbv.planners.hqc.objective.candidates import CandidateRules
from hqcnbv.planners.hqc.objective.controls import DRAWS_PER_EVALUATION_TIME
from hqcnbv.planners.hqc.objective.cost import GAIN_NORMS

__all__ = ["ObjectiveOptions", "SOLVERS", "VQE", "EXACT_ARGMIN", "RANDOM_SHOTS"]

VQE = "vqe"
EXACT_ARGMIN = "exact"
RANDOM_SHOTS = "random-shots"
SOLVERS: tuple[str, ...] = (VQE, EXACT_ARGMIN, RANDOM_SHOTS)
"""``vqe``: the circuit (ansatz or QAOA, the planner's engine and optimizer); the controls on
the same ``J``: ``exact`` (argmin by enumeration, a classical planner) and ``random-shots``
(as many uniformly random used codes as the circuit gets shots, the lowest ``J`` kept)."""


@dataclass(frozen=True)
class ObjectiveOptions(OptionsMixin):
    """What the ``objective`` formulation builds and how it solves it.

    Parameters
    ----------
    solver : {"vqe", "exact", "random-shots"}
        See :data:`SOLVERS`.
    lambda_m, lambda_s : float
        Weights of the path term ``M`` and the clearance term ``S`` of ``J``.
    gain_norm : {"max", "wedge"}
        ``E``'s scale: this step's best gain, or a full camera wedge's cells.
    path_scale : float, optional
        ``M``'s scale [units]; ``None``: the camera range.
    safe_distance : float
        Clearance [units] at and above which ``S = 0``.
    penalty : float
        ``J`` step, in units of the informative codes' spread, from their maximum to the
        uninformative codes and again to the unused codes.
    ring_radii : tuple of float
        Radii of the ring positions [units].
    ring_bearings : int
        Bearings per ring (0: no ring positions).
    ring_detour : float
        A ring position's path may be at most this times its radius.
    lattice_spacing : float, optional
        Spacing of the lattice positions [units]; ``None``: no lattice positions.
    lattice_reach : float, optional
        Longest path to a lattice position [units]; ``None``: any.
    frontier_chunk : float, optional
        Longest frontier piece given its own approach [units]; ``None``: one per cluster.
    min_frontier_size : float
        Frontiers shorter than this give no position [units].
    snap_distance : float, optional
        Largest distance from a frontier cell to its approach [units]; ``None``: the motion
        radius plus two cells.
    tabu : bool
        A viewpoint (cell, heading) whose view left the map unchanged gets gain 0 from then
        on (the gain model is optimistic: unknown cells do not occlude).
    shadow_after, shadow_bins : int
        An unknown cell that ``shadow_after`` views from one of ``shadow_bins`` directions
        were predicted to see and did not is no longer counted from that direction
        (``shadow_after=None``: always counted; :mod:`hqcnbv.planners.hqc.objective.step`).
    cvar_alpha : float, optional
        ``CVaR_alpha`` (Barkoutsos et al. 2020), alpha in ``(0, 1]``, default 0.05; ``None``:
        the VQE minimises the expectation ``<J>`` (the paper's objective).
    cvar_final_alpha : float, optional
        With ``cvar_alpha``: the alpha schedule's last value (alpha falls from ``cvar_alpha``
        to this over the iterations); ``None``: constant alpha.
    warm_start : bool
        Start each step's optimisation from the previous step's optimal parameters.
    draws_per_evaluation_time : int
        Uniform draws and ``J`` lookups that cost as much time as one circuit evaluation: the
        in-step random control at equal time draws the circuit's evaluations times this many
        codes (:func:`~hqcnbv.planners.hqc.objective.controls.control_record`; measured by
        ``benchmarks/bench_controls.py``). It sets a diagnostic only, never a decision.
    """

    solver: str = VQE
    lambda_m: float = 0.15
    lambda_s: float = 0.05
    gain_norm: str = "max"
    path_scale: float | None = None
    safe_distance: float = 1.0
    penalty: float = 0.5
    ring_radii: tuple[float, ...] = (2.0, 4.5)
    ring_bearings: int = 12
    ring_detour: float = 2.0
    lattice_spacing: float | None = None
    lattice_reach: float | None = None
    frontier_chunk: float | None = 4.0
    min_frontier_size: float = 0.75
    snap_distance: float | None = None
    tabu: bool = True
    shadow_after: int | None = 1
    shadow_bins: int = 8
    cvar_alpha: float | None = 0.05
    cvar_final_alpha: float | None = None
    warm_start: bool = False
    draws_per_evaluation_time: int = DRAWS_PER_EVALUATION_TIME

    def __post_init__(self) -> None:
        check_choice(self.solver, "solver", SOLVERS)
        check_choice(self.gain_norm, "gain_norm", GAIN_NORMS)
        for name in ("lambda_m", "lambda_s", "penalty"):
            check_positive(getattr(self, name), name, allow_zero=name != "penalty")
        check_positive(self.safe_distance, "safe_distance")
        check_positive(self.ring_detour, "ring_detour")
        check_positive(self.min_frontier_size, "min_frontier_size", allow_zero=True)
        for name in ("path_scale", "frontier_chunk", "lattice_spacing", "lattice_reach"):
            if getattr(self, name) is not None:
                check_positive(getattr(self, name), name)
        if self.snap_distance is not None:
            check_positive(self.snap_distance, "snap_distance", allow_zero=True)
        if not isinstance(self.ring_radii, tuple):
            raise ConfigError("expected a list of radii", field="ring_radii")
        for i, r in enumerate(self.ring_radii):
            check_positive(r, f"ring_radii[{i}]")
        check_int(self.ring_bearings, "ring_bearings", minimum=0)
        check_bool(self.tabu, "tabu")
        check_int(self.shadow_after, "shadow_after", minimum=1, allow_none=True)
        check_int(self.shadow_bins, "shadow_bins", minimum=1)
        check_bool(self.warm_start, "warm_start")
        check_int(self.draws_per_evaluation_time, "draws_per_evaluation_time", minimum=1)
        for name in ("cvar_alpha", "cvar_final_alpha"):
            v = getattr(self, name)
            if v is not None:
                check_real(v, name, low=0.0, high=1.0, low_open=True)
        if self.cvar_final_alpha is not None and self.cvar_alpha is None:
            raise ConfigError("needs cvar_alpha (the schedule's first value)",
                              field="cvar_final_alpha")

    @property
    def rules(self) -> CandidateRules:
        """The candidate rules of these options."""
        return CandidateRules(self.min_frontier_size, self.frontier_chunk, self.snap_distance,
                              self.ring_radii, self.ring_bearings, self.ring_detour,
                              self.lattice_spacing, self.lattice_reach)
