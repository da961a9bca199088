"""The options of the ``hqc`` planner and the tuned defaults they resolve to."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_circuit, check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.registry import Registry
from hqcnbv.foundation.validation import check_choice, check_int, check_positive
from hqcnbv.planners.hqc.decode_tables import DecodeTables
from hqcnbv.planners.hqc.features import FeatureOptions
from hqcnbv.planners.hqc.hamiltonian import VARIANTS, HamiltonianStructure, HamiltonianWeights
from hqcnbv.planners.hqc.lookahead.options import LookaheadOptions
from hqcnbv.planners.hqc.objective.options import ObjectiveOptions
from hqcnbv.planners.hqc.teamoptions import TEAM, TEAM_DEFAULTS, TeamFormulationOptions
from hqcnbv.quantum.ansatz import ANSATZ_VARIANTS
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.engines.base import ENGINES
from hqcnbv.quantum.readout import READOUTS

__all__ = ["HQCOptions", "DEFAULT_STEPS", "DEFAULT_OFFSETS", "RANKED_STEPS", "RANKED_OFFSETS",
           "TUNED_ADAPTIVE_SPSA", "EXACT", "DECODE_MODES", "SURROGATE_READOUTS", "FORMULATIONS",
           "SURROGATE_DEFAULTS", "OBJECTIVE_DEFAULTS", "GRADIENT_OPTIMIZERS", "QAOA",
           "objective_default", "LOOKAHEAD_DEFAULTS", "LOOKAHEAD", "FORMULATION_STEPS"]

DEFAULT_STEPS: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0)
"""Step length per distance value [units]: the all-ones value (which the positive
``alpha_dist`` favours, since ``Z = -1`` on bit 1) is the longest step, so far from obstacles
the ground state moves furthest."""

DEFAULT_OFFSETS: tuple[float, ...] = (math.pi / 4, -math.pi / 8, math.pi / 8, 0.0)
"""Angular offset per adjustment value [rad]: the all-ones value (favoured by the positive
``alpha_adj``, more strongly the less is explored) is no adjustment, the next favoured values
are +-pi/8, the least favoured pi/4; over the four main directions the 16 move directions
are every ``pi/8``."""

RANKED_STEPS: tuple[float, ...] = (3.0, 6.0, 9.0, 12.0)
"""Step lengths [units] of the map-ranked decoding (tuned on the tuning scenes, not S1-S4)."""

RANKED_OFFSETS: tuple[float, ...] = (-3 * math.pi / 16, -math.pi / 16, math.pi / 16,
                                     3 * math.pi / 16)
"""Offsets [rad] of the map-ranked decoding: 4 directions x 4 offsets = 16 evenly spaced
move bearings, each main direction covering its own quadrant."""

TUNED_ADAPTIVE_SPSA: dict[str, Any] = {"decay": True, "target_magnitude": 0.3}
"""Adaptive-SPSA options used when ``optimizer_options`` is not given (tuned on the tuning
scenes, not S1-S4; see docs/paper-mapping.md)."""

EXACT = "exact"
"""The ``optimizer`` value that samples the exact ground state
(:class:`hqcnbv.quantum.exact.ExactSolver`) instead of a variational state."""

SURROGATE_READOUTS: tuple[str, ...] = tuple(r for r in READOUTS if r != "lowest")
"""The readouts of the surrogate formulation (its ``H`` is not a diagonal cost)."""
DECODE_MODES: tuple[str, ...] = ("ranked", "tables")
LOOKAHEAD = "lookahead"
_STEPS: dict[str, str] = {
    "surrogate": "hqcnbv.planners.hqc.surrogate:SurrogateStep",
    "objective": "hqcnbv.planners.hqc.objective.step:ObjectiveStep",
    LOOKAHEAD: "hqcnbv.planners.hqc.lookahead.step:LookaheadStep",
    TEAM: "hqcnbv.planners.team.hqcteam:TeamStep",
}
FORMULATION_STEPS = Registry("formulation", _STEPS)
"""The planning step of every ``formulation`` (a
:class:`~hqcnbv.planners.hqc.planner.Formulation`, resolved on first use)."""

FORMULATIONS: tuple[str, ...] = tuple(_STEPS)
"""``surrogate``: the paper's section-4.2 Hamiltonian and decoding (the default);
``objective``: the paper's eq. 1 on path-planned candidates
(:mod:`hqcnbv.planners.hqc.objective`); ``lookahead``: two views chosen jointly on two
registers (:mod:`hqcnbv.planners.hqc.lookahead`, beyond the paper); ``team``: ``K`` robots'
next views chosen jointly on ``K`` registers (:class:`hqcnbv.planners.team.hqcteam.TeamStep`,
a team planner; beyond the paper)."""

LOOKAHEAD_DEFAULTS: dict[str, Any] = {"layers": 2}
"""What the lookahead formulation resolves ``layers`` to when not given (the step-time
trade-off of ``benchmarks/bench_lookahead.py``); its other defaults are the objective
formulation's."""

SURROGATE_DEFAULTS: dict[str, Any] = {"optimizer": "adaptive-spsa", "iterations": 150,
                                      "readout": "majority"}
"""What ``optimizer``, ``iterations`` and ``readout`` resolve to when not given (surrogate)."""

QAOA = "QAOA"
"""The ``ansatz`` value of the QAOA circuit (objective formulation only; ``layers`` is ``p``)."""

GRADIENT_OPTIMIZERS: tuple[str, ...] = ("adam-adjoint", "lbfgs-adjoint", "adam-shift")
ADJOINT_OPTIMIZERS: tuple[str, ...] = ("adam-adjoint", "lbfgs-adjoint")
SAMPLING_ENGINES: tuple[str, ...] = ("qiskit", "aer", "ibm")
"""The built-in engines without adjoint gradients (a simulator-only optimizer is refused on
them when the options are made, not at the first step)."""
OBJECTIVE_DEFAULTS: dict[str, Any] = {
    "optimizer": {"statevector": "adam-adjoint", "other": "adaptive-spsa"},
    "iterations": {"gradient": 30, "other": 167},
    "readout": "lowest",
    "optimizer_options": {"adam-adjoint": {"learning_rate": 0.2},
                          "adaptive-spsa": TUNED_ADAPTIVE_SPSA},
}
"""What the objective formulation resolves unset options to: ``adam-adjoint`` (exact adjoint
gradients, simulator only) on the ``statevector`` engine, adaptive SPSA on every other;
30 gradient steps (learning rate 0.2) or 167 SPSA iterations (about 500 evaluations); the
lowest-``J`` readout (tuned on the tuning scenes, see docs/paper-mapping.md)."""


def objective_default(name: str, engine: str, optimizer: str | None = None) -> Any:
    """The objective formulation's default of option ``name`` for ``engine`` and
    ``optimizer`` (see :data:`OBJECTIVE_DEFAULTS`)."""
    d = OBJECTIVE_DEFAULTS[name]
    if name == "optimizer":
        return d["statevector"] if engine == "statevector" else d["other"]
    if name == "iterations":
        return d["gradient"] if optimizer in GRADIENT_OPTIMIZERS else d["other"]
    if name == "optimizer_options":
        return dict(d.get(optimizer, {}))
    return d


def _nested(value: Any, cls: Any, name: str) -> Any:
    if isinstance(value, cls):
        return value
    if value is None or isinstance(value, Mapping):
        return cls.from_dict(value, source=name)
    raise ConfigError(f"expected a mapping, got {type(value).__name__}", field=name)


@dataclass(frozen=True)
class HQCOptions(OptionsMixin):
    """Options of the ``hqc`` planner (the CLI maps its flags onto these names).

    Parameters
    ----------
    formulation : {"surrogate", "objective", "lookahead", "team"}
        ``"surrogate"`` (default): the paper's section-4.2 Hamiltonian, features and decoding;
        ``"objective"``: eq. 1 as a diagonal cost on path-planned candidates, with the
        options ``objective`` (the section-4.2 options ``hamiltonian``, ``weights``,
        ``structure``, ``features``, ``decode`` and ``decode_mode`` then do not apply);
        ``"team"``: a team planner, the team cost of ``K`` robots on ``K`` registers
        (options ``team``; ``objective`` gives its candidates, ``cvar_alpha`` and solver).
    objective : ObjectiveOptions
        Candidates, weights of ``J`` and the solver of the objective formulation (and of the
        lookahead formulation).
    lookahead : LookaheadOptions
        Horizon, register code sizes, ``gamma`` and the register entanglers of the
        ``"lookahead"`` formulation (which takes ``ansatz`` "FA" or "QAOA" only; the
        entanglement ablation is ``lookahead.entanglers``).
    team : TeamFormulationOptions
        Register sizes, entanglers, reference and controls of the ``"team"`` formulation
        (which takes ``ansatz`` "FA", the register ansatz, or "QAOA"; readout ``"lowest"``;
        the statevector engine). In :meth:`to_dict` only with that formulation, so that the
        other formulations' resolved options (and the run hashes over them) do not name it.
    ansatz : {"FA", "NE", "IG", "EG", "QAOA"}
        Ansatz variant (paper section 6.1); with the objective formulation also ``"QAOA"``
        (:mod:`hqcnbv.quantum.qaoa`, ``layers`` = ``p``).
    hamiltonian : {"CH", "NC", "SQX"}
        Hamiltonian variant.
    engine : {"statevector", "qiskit", "aer"}
        Energy/sampling engine (any name of ``hqcnbv.quantum.engines.ENGINES``).
    optimizer : {"adaptive-spsa", "spsa", "cobyla", "powell", "exact"}
        A variational optimizer of ``hqcnbv.quantum.optimizers.OPTIMIZERS``, or ``"exact"``:
        no optimisation, the shots are drawn from the exact ground state of ``H``
        (:class:`hqcnbv.quantum.exact.ExactSolver`, the experiments' control).
        Unset: the formulation's default (:data:`SURROGATE_DEFAULTS`,
        :data:`OBJECTIVE_DEFAULTS`).
        The objective formulation's controls are ``objective.solver``, not ``"exact"``.
    iterations : int
        ``N_iter``, the optimizer's iteration budget (unset: the formulation's default).
    shots : int
        Measurement shots for the majority vote.
    layers : int
        Ansatz depth ``L`` (unset: 5; 2 with the lookahead formulation).
    q_p : int
        Qubits per parameter (10 qubits for 4).
    readout : {"majority", "sign", "lowest"}
        MajorityVote of the shots, or the signs of ``<Z_i>`` from the shots; with the
        objective formulation also ``"lowest"``, the lowest-``J`` code among the shots
        (unset: the formulation's default).
    weights : HamiltonianWeights
        Every lambda and gamma.
    structure : HamiltonianStructure
        Structural Hamiltonian choices (``zz_mode`` ...).
    features : FeatureOptions
        Feature definitions.
    decode : DecodeTables
        Step lengths, offsets and headings (defaults :data:`RANKED_STEPS` and
        :data:`RANKED_OFFSETS` in ranked mode, :data:`DEFAULT_STEPS` and
        :data:`DEFAULT_OFFSETS` in tables mode; 16 headings).
    decode_mode : {"ranked", "tables"}
        DecodeParameters(q, v_t, M) (:mod:`hqcnbv.planners.hqc.decoding`). ``"tables"``: the
        bits index fixed tables (step, offset, heading), the move optionally clipped
        (``clip``). ``"ranked"`` (default): the direction and orientation bits decode as with
        tables; the distance and adjustment bits index the decodable moves of the chosen
        direction *ranked by their view gain in M*. Needs ``features.e_mode="candidates"``.
    clip : bool, optional
        ``decode_mode="tables"`` only (the ranked candidates are reachable points already, so
        a value with ``"ranked"`` is an error): shorten a decoded move that would leave
        known-free space to the point the robot can validly reach along it, backed off by
        ``features.margin`` (``None``: on in tables mode; the loop's fallback would otherwise
        stop the robot flush against unexplored space).
    init_scale : float
        Standard deviation of ``theta_0`` [rad].
    engine_options, optimizer_options : mapping, optional
        Options of the engine (checked against its ``Options``; the ``aer`` noise model is
        ``engine_options={"noise": ...}``) and of the optimizer or the exact solver
        (``iterations`` comes from ``iterations``). ``optimizer_options=None`` with
        ``adaptive-spsa`` uses :data:`TUNED_ADAPTIVE_SPSA`; with the objective formulation
        and ``adam-adjoint``, learning rate 0.2 (:data:`OBJECTIVE_DEFAULTS`).
    reference_ground : bool
        Record the exact ground energy of ``H`` in the diagnostics.
    """

    formulation: str = "surrogate"
    objective: ObjectiveOptions = field(default_factory=ObjectiveOptions)
    lookahead: LookaheadOptions = field(default_factory=LookaheadOptions)
    team: TeamFormulationOptions = field(default_factory=TeamFormulationOptions)
    ansatz: str = "FA"
    hamiltonian: str = "CH"
    engine: str = "statevector"
    optimizer: str = None  # type: ignore[assignment]  # resolved by formulation
    iterations: int = None  # type: ignore[assignment]  # resolved by formulation
    shots: int = 1024
    layers: int = None  # type: ignore[assignment]  # resolved by formulation
    q_p: int = 4
    readout: str = None  # type: ignore[assignment]  # resolved by formulation
    weights: HamiltonianWeights = field(default_factory=HamiltonianWeights)
    structure: HamiltonianStructure = field(default_factory=HamiltonianStructure)
    features: FeatureOptions = None  # type: ignore[assignment]  # resolved by decode_mode
    decode: DecodeTables = None  # type: ignore[assignment]  # resolved by decode_mode
    decode_mode: str = "ranked"
    clip: bool | None = None
    init_scale: float = 0.1
    engine_options: Mapping[str, Any] | None = None
    optimizer_options: Mapping[str, Any] | None = None
    reference_ground: bool = True

    def __post_init__(self) -> None:
        check_choice(self.formulation, "formulation", FORMULATIONS)
        lookahead = self.formulation == LOOKAHEAD
        team = self.formulation == TEAM
        objective = self.formulation == "objective" or lookahead or team
        if self.layers is None:
            object.__setattr__(self, "layers", LOOKAHEAD_DEFAULTS["layers"] if lookahead
                               else TEAM_DEFAULTS["layers"] if team else 5)
        for name in ("optimizer", "iterations", "readout"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, objective_default(name, self.engine,
                                                                 self.optimizer)
                                   if objective else SURROGATE_DEFAULTS[name])
        check_choice(self.decode_mode, "decode_mode", DECODE_MODES)
        self._resolve_nested(ranked=self.decode_mode == "ranked")
        object.__setattr__(self, "objective",
                           _nested(self.objective, ObjectiveOptions, "objective"))
        object.__setattr__(self, "lookahead",
                           _nested(self.lookahead, LookaheadOptions, "lookahead"))
        object.__setattr__(self, "team", _nested(self.team, TeamFormulationOptions, "team"))
        if team:
            self._check_team()
        if lookahead and self.ansatz not in ("FA", QAOA):
            raise ConfigError("the lookahead formulation takes ansatz 'FA' or 'QAOA'; its "
                              "entanglement variants are lookahead.entanglers ('inter', "
                              "'intra', 'none')", field="ansatz")
        check_choice(self.ansatz, "ansatz", (*ANSATZ_VARIANTS, QAOA) if objective
                     else ANSATZ_VARIANTS)
        check_choice(self.hamiltonian, "hamiltonian", VARIANTS)
        check_choice(self.readout, "readout", READOUTS if objective else SURROGATE_READOUTS)
        if objective and self.optimizer == EXACT:
            raise ConfigError("the objective formulation's exact control is objective.solver "
                              "'exact'", field="optimizer")
        if self.optimizer in ADJOINT_OPTIMIZERS and self.engine in SAMPLING_ENGINES:
            raise ConfigError(f"{self.optimizer} needs exact adjoint gradients, which only the "
                              f"statevector engine has (engine {self.engine!r}; adam-shift "
                              "works on every engine)", field="optimizer")
        check_count(self.iterations, "iterations", minimum=0, limit="max_iterations")
        check_count(self.shots, "shots", minimum=1, limit="max_shots")
        check_int(self.q_p, "q_p", minimum=1)
        check_count(self.layers, "layers", minimum=1, limit="max_circuit_size")
        if self.q_p >= 3:  # before anything of size 2**q_p; QubitLayout names a smaller q_p
            check_circuit(QubitLayout.paper(self.q_p).n_qubits, self.layers, qubits_name="q_p")
        check_positive(self.init_scale, "init_scale", allow_zero=True)
        for name in ("engine_options", "optimizer_options"):
            v = getattr(self, name)
            if v is not None and not isinstance(v, Mapping):
                raise ConfigError("expected a mapping", field=name)
        if self.decode_mode == "ranked":
            if self.features.e_mode != "candidates":
                raise ConfigError("decode_mode 'ranked' needs features.e_mode 'candidates'",
                                  field="decode_mode")
            if self.clip is not None:
                raise ConfigError("applies only with decode_mode 'tables' (ranked candidates "
                                  "are reachable points already)", field="clip")
        elif self.clip is None:
            object.__setattr__(self, "clip", True)
        elif not isinstance(self.clip, bool):
            raise ConfigError(f"expected true or false, got {self.clip!r}", field="clip")
        self._resolve_engine()
        self._resolve_optimizer(objective)

    def _check_team(self) -> None:
        """The team formulation's limits (see ``team``)."""
        if self.ansatz not in ("FA", QAOA):
            raise ConfigError("the team formulation takes ansatz 'FA' (the register ansatz) or "
                              "'QAOA'; its entanglement variants are team.entanglers ('inter', "
                              "'intra', 'none')", field="ansatz")
        if self.readout != "lowest":
            raise ConfigError("the team formulation reads out the lowest-J assignment among "
                              "its shots (readout 'lowest')", field="readout")
        if self.engine != "statevector":
            raise ConfigError("the team formulation runs on the statevector engine (its joint "
                              "table is one diagonal phase pass)", field="engine")

    def _resolve_engine(self) -> None:
        """The engine's own options, made once (:attr:`engine_config`)."""
        try:
            engine = ENGINES.get(self.engine)
        except ConfigError as exc:
            raise ConfigError(exc.message, field="engine") from None
        try:
            config = engine.Options.from_dict(self.engine_options, source=f"engine {self.engine}")
        except ConfigError as exc:
            raise ConfigError(f"engine {self.engine!r}: {exc.message}",
                              field=f"engine_options.{exc.field}" if exc.field
                              else "engine_options") from None
        object.__setattr__(self, "_engine_config", config)

    def _resolve_optimizer(self, objective: bool) -> None:
        """The optimizer's options with the formulation's defaults (:attr:`optimizer_config`)."""
        if self.optimizer_options is not None:
            config = dict(self.optimizer_options)
        elif objective:
            config = objective_default("optimizer_options", self.engine, self.optimizer)
        else:
            config = dict(TUNED_ADAPTIVE_SPSA if self.optimizer == "adaptive-spsa" else {})
        object.__setattr__(self, "_optimizer_config", config)

    @property
    def engine_config(self) -> Any:
        """The engine's ``Options`` object, built from ``engine_options`` once."""
        return self._engine_config  # type: ignore[attr-defined]

    @property
    def optimizer_config(self) -> Mapping[str, Any]:
        """The optimizer's options: ``optimizer_options``, else the formulation's defaults
        (``iterations`` is added by the circuit)."""
        return self._optimizer_config  # type: ignore[attr-defined]

    def _resolve_nested(self, *, ranked: bool) -> None:
        """Mappings to option records; unspecified feature and table keys keep the mode's
        defaults."""
        object.__setattr__(self, "weights", _nested(self.weights, HamiltonianWeights, "weights"))
        object.__setattr__(self, "structure",
                           _nested(self.structure, HamiltonianStructure, "structure"))
        feats: Any = self.features
        if feats is None or isinstance(feats, Mapping):
            base_f = {"e_mode": "candidates", "unknown_decay": None} if ranked else {}
            feats = {**base_f, **dict(feats or {})}
        object.__setattr__(self, "features", _nested(feats, FeatureOptions, "features"))
        dec: Any = self.decode
        if dec is None or isinstance(dec, Mapping):
            base = ({"steps": RANKED_STEPS, "offsets": RANKED_OFFSETS} if ranked
                    else {"steps": DEFAULT_STEPS, "offsets": DEFAULT_OFFSETS})
            dec = {**base, **dict(dec or {})}
        object.__setattr__(self, "decode", _nested(dec, DecodeTables, "decode"))

    def to_dict(self) -> dict[str, Any]:
        d = super().to_dict()
        if self.formulation != TEAM:
            del d["team"]
        for name in ("engine_options", "optimizer_options"):
            v = getattr(self, name)
            d[name] = dict(v) if v is not None else None
        return d
