"""The ``hqc`` planner: HQC-NBV, the paper's Algorithm 1, one formulation's step per call."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.hqc.circuit import Circuit, build_circuit
from hqcnbv.planners.hqc.options import FORMULATION_STEPS, HQCOptions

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
    """

    name = "hqc"
    Options = HQCOptions

    def __init__(self, options: HQCOptions | None = None):
        self.options = options or HQCOptions()
        self.circuit = build_circuit(self.options)
        step: type[Formulation] = FORMULATION_STEPS.get(self.options.formulation)
        self.step = step(self.options, self.circuit)

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self.step.reset(context, np.random.default_rng(rng))

    def plan(self, obs: Observation) -> Proposal:
        return self.step.plan(obs)
