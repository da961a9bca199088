"""The ``hqc`` planner: HQC-NBV, the paper's Algorithm 1, one formulation's step per call."""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.hqc.circuit import Circuit, build_circuit
from hqcnbv.planners.hqc.options import FORMULATION_STEPS, HQCOptions
from hqcnbv.planners.teamplan import TeamObservation, TeamPlan, is_team_planner

__all__ = ["HQCPlanner", "Formulation"]


class Formulation(Protocol):
    """One formulation's planning step: built from the planner's options and circuit, reset
    per episode, asked for one proposal per view."""

    name: str
    """The ``formulation`` it is registered under."""

    def __init__(self, options: HQCOptions, circuit: Circuit) -> None: ...

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        """A new episode: the context and the generator every draw comes from."""

    def plan(self, obs: Observation) -> Proposal:
        """The next viewpoint."""
        ...


class HQCPlanner:
    """HQC-NBV: a variational circuit minimising a map-derived cost picks the next view.

    Parameters
    ----------
    options : HQCOptions, optional

    Attributes
    ----------
    circuit : Circuit
        The ansatz, engine and optimizer, built once from the options.
    step : Formulation
        The formulation's step (:data:`FORMULATION_STEPS`), given the circuit.
    reset_team, plan_team : callable
        Only when the step plans teams (the ``team`` formulation): the step's, so that the
        planner is a team planner (:func:`~hqcnbv.planners.teamplan.is_team_planner`) with
        that formulation alone.
    """

    name = "hqc"
    Options = HQCOptions
    reset_team: Callable[[PlanningContext, np.random.Generator, int], None]
    plan_team: Callable[[TeamObservation], TeamPlan]

    def __init__(self, options: HQCOptions | None = None):
        self.options = options or HQCOptions()
        self.circuit = build_circuit(self.options)
        step: type[Formulation] = FORMULATION_STEPS.get(self.options.formulation)
        self.step = step(self.options, self.circuit)
        if is_team_planner(self.step):
            self.reset_team = self.step.reset_team  # type: ignore[attr-defined]
            self.plan_team = self.step.plan_team  # type: ignore[attr-defined]

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self.step.reset(context, np.random.default_rng(rng))

    def plan(self, obs: Observation) -> Proposal:
        return self.step.plan(obs)
