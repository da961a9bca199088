"""What every team solver returns: the assignment, its cost, the evaluations it spent and,
where the solver proves one, a lower bound and the gap to it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hqcnbv.foundation.options import OptionsMixin

__all__ = ["TeamSolution", "relative_gap"]


def relative_gap(cost: float, reference: float) -> float:
    """``(cost - reference) / max(|reference|, 1e-12)``, the gap of ``cost`` to a reference
    (an optimum or a bound) [fraction]."""
    return (cost - reference) / max(abs(reference), 1e-12)


@dataclass(frozen=True)
class TeamSolution(OptionsMixin):
    """A solver's decision for one round.

    Attributes
    ----------
    solver : str
        Its name.
    assignment : tuple of int
        ``x_i`` per robot.
    cost : float
        ``J(x)``, evaluated exactly [cost units].
    n_evaluations : int
        Joint-cost evaluations spent (each solver's counting rule is in its docstring).
    bound : float, optional
        A proven lower bound on ``min J`` [cost units] (exact: the optimum itself).
    gap : float, optional
        ``relative_gap(cost, bound)`` when there is a bound.
    optimal : bool
        The solver proved ``cost`` optimal.
    diagnostics : dict
        JSON-serialisable facts of the solve.
    """

    solver: str
    assignment: tuple[int, ...]
    cost: float
    n_evaluations: int
    bound: float | None = None
    gap: float | None = None
    optimal: bool = False
    diagnostics: dict[str, Any] = field(default_factory=dict)
