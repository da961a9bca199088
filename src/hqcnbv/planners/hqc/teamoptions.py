"""Options of the ``team`` formulation (``HQCOptions.team``): each robot's register and the
round's reference and controls."""

from __future__ import annotations

from dataclasses import dataclass

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_bool, check_choice, check_int
from hqcnbv.quantum.registers import ENTANGLERS

__all__ = ["TeamFormulationOptions", "TEAM", "TEAM_DEFAULTS"]

TEAM = "team"
"""The ``formulation`` value of the team formulation."""

TEAM_DEFAULTS: dict[str, int] = {"layers": 2}
"""What the team formulation resolves ``layers`` to when not given (the circuit team
planner's default depth); its optimizer, iterations and readout default as the objective
formulation's."""


@dataclass(frozen=True)
class TeamFormulationOptions(OptionsMixin):
    """What the ``team`` formulation builds each round (candidates, the weights of every
    robot's ``u_i``, ``cvar_alpha`` and the solver come from ``HQCOptions.objective``).

    Parameters
    ----------
    position_bits, heading_bits : int
        Each robot's register: ``2**position_bits`` positions times ``2**heading_bits``
        headings (``b`` qubits; ``K b`` in all).
    entanglers : {"inter", "intra", "none"}
        CNOTs of the register ansatz (:mod:`hqcnbv.quantum.registers`; ``"inter"`` entangles
        the robots' registers).
    reference_qubits : int
        Largest ``K b`` whose exact optimum is the round's reference (above: the best known).
    tabu : bool
        Keep the team's tabu list of viewpoints that revealed nothing.
    controls : bool
        Record every round's random controls at equal samples and at equal cost evaluations.
    travel : {"sum", "pairmax"}
        How the team cost counts travel (the joint planners' option of that name).
    """

    position_bits: int = 3
    heading_bits: int = 2
    entanglers: str = "inter"
    reference_qubits: int = 20
    tabu: bool = True
    controls: bool = True
    travel: str = "sum"

    def __post_init__(self) -> None:
        check_int(self.position_bits, "position_bits", minimum=1, maximum=8)
        check_int(self.heading_bits, "heading_bits", minimum=0, maximum=4)
        check_choice(self.entanglers, "entanglers", ENTANGLERS)
        check_int(self.reference_qubits, "reference_qubits", minimum=0, maximum=24)
        check_bool(self.tabu, "tabu")
        check_bool(self.controls, "controls")
        check_choice(self.travel, "travel", ("sum", "pairmax"))
