"""The options of the ``hqc`` planner: the common circuit options, the selected formulation's
own records, and the tuned defaults they resolve to."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, TypeVar

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_circuit, check_count
from hqcnbv.foundation.options import OptionsMixin, as_record
from hqcnbv.foundation.registry import Registry
from hqcnbv.foundation.validation import check_choice, check_int, check_positive
from hqcnbv.planners.hqc.lookahead.options import LookaheadOptions
from hqcnbv.planners.hqc.objective.options import ObjectiveOptions
from hqcnbv.planners.hqc.surrogate_options import SurrogateOptions
from hqcnbv.planners.hqc.teamoptions import TEAM, TEAM_DEFAULTS, TeamFormulationOptions
from hqcnbv.quantum.ansatz import ANSATZ_VARIANTS
from hqcnbv.quantum.encoding import QubitLayout
from hqcnbv.quantum.engines.aer_mps import MPSEngine, MPSOptions
from hqcnbv.quantum.engines.base import ENGINES
from hqcnbv.quantum.readout import READOUTS

__all__ = ["HQCOptions", "TUNED_ADAPTIVE_SPSA", "EXACT", "SURROGATE_READOUTS", "FORMULATIONS",
           "SURROGATE_DEFAULTS", "OBJECTIVE_DEFAULTS", "GRADIENT_OPTIMIZERS", "QAOA",
           "objective_default", "LOOKAHEAD_DEFAULTS", "LOOKAHEAD", "FORMULATION_STEPS",
           "FORMULATION_RECORDS", "record_of", "TEAM_ENGINES"]

#: The engines of the team formulation: the statevector (the joint table as one diagonal) and
#: Aer's matrix_product_state method (sampled assignments, beyond the table).
TEAM_ENGINES: tuple[str, ...] = ("statevector", MPSEngine.name)

TUNED_ADAPTIVE_SPSA: dict[str, Any] = {"decay": True, "target_magnitude": 0.3}
"""Adaptive-SPSA options used when ``optimizer_options`` is not given (tuned on the tuning
scenes, not S1-S4; see docs/paper-mapping.md)."""

EXACT = "exact"
"""The ``optimizer`` value that samples the exact ground state
(:class:`hqcnbv.quantum.exact.ExactSolver`) instead of a variational state."""

SURROGATE_READOUTS: tuple[str, ...] = tuple(r for r in READOUTS if r != "lowest")
"""The readouts of the surrogate formulation (its ``H`` is not a diagonal cost)."""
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


FORMULATION_RECORDS: dict[str, tuple[str, ...]] = {
    "surrogate": ("surrogate",),
    "objective": ("objective",),
    LOOKAHEAD: ("objective", "lookahead"),
    TEAM: ("objective", "team"),
}
"""The option records each ``formulation`` takes (fields of :class:`HQCOptions`); a
formulation not listed takes none."""

_RECORD_TYPES: dict[str, Any] = {"surrogate": SurrogateOptions, "objective": ObjectiveOptions,
                                 "lookahead": LookaheadOptions, "team": TeamFormulationOptions}
_SURROGATE_KEYS: tuple[str, ...] = tuple(f.name for f in fields(SurrogateOptions))
_R = TypeVar("_R")


def record_of(record: _R | None, name: str) -> _R:
    """A formulation's options record (``HQCOptions.surrogate``, ``.objective`` or
    ``.lookahead``), or a :class:`ConfigError` naming it when the formulation has none."""
    if record is None:
        raise ConfigError("this formulation takes no such options", field=name)
    return record


def _not_taken(name: str, formulation: str) -> str:
    """The message refusing record ``name`` under ``formulation``."""
    owners = [f for f, recs in FORMULATION_RECORDS.items() if name in recs]
    which = (f"the {owners[0]} formulation" if len(owners) == 1
             else f"the {', '.join(owners[:-1])} and {owners[-1]} formulations")
    return f"an option of {which}, not of formulation {formulation!r}"


def _check_unused(name: str, value: Any, formulation: str) -> None:
    """Refuse a key of a record ``formulation`` does not take (an empty record sets nothing
    and is dropped)."""
    if value is None or (isinstance(value, Mapping) and not value):
        return
    key = next(iter(value)) if isinstance(value, Mapping) else None
    where = name if key is None else (str(key) if name == "surrogate" else f"{name}.{key}")
    raise ConfigError(_not_taken(name, formulation), field=where)


@dataclass(frozen=True)
class HQCOptions(OptionsMixin):
    """Options of the ``hqc`` planner (the CLI maps its flags onto these names): the options
    every formulation shares, and the records of the selected ``formulation`` only.

    Parameters
    ----------
    formulation : {"surrogate", "objective", "lookahead", "team"}
        See :data:`FORMULATIONS`; it selects the records (:data:`FORMULATION_RECORDS`).
    ansatz : {"FA", "NE", "IG", "EG", "QAOA"}
        Ansatz variant (paper section 6.1); with the objective formulation also ``"QAOA"``
        (:mod:`hqcnbv.quantum.qaoa`, ``layers`` = ``p``); the lookahead formulation takes
        "FA" or "QAOA" only (its entanglement ablation is ``lookahead.entanglers``).
    engine : {"statevector", "qiskit", "aer", "ibm", "aer-mps"}
        Energy/sampling engine (any name of ``hqcnbv.quantum.engines.ENGINES``; the team
        formulation: ``"statevector"``, or ``"aer-mps"``, Aer's matrix_product_state method
        with ``engine_options`` of :class:`~hqcnbv.quantum.engines.aer_mps.MPSOptions`).
    optimizer : {"adaptive-spsa", "spsa", "cobyla", "powell", "exact"}
        A variational optimizer of ``hqcnbv.quantum.optimizers.OPTIMIZERS``, or ``"exact"``
        (surrogate only): no optimisation, the shots are drawn from the exact ground state of
        ``H`` (:class:`hqcnbv.quantum.exact.ExactSolver`, the experiments' control).
        Unset: the formulation's default (:data:`SURROGATE_DEFAULTS`,
        :data:`OBJECTIVE_DEFAULTS`). The objective formulation's controls are
        ``objective.solver``, not ``"exact"``.
    iterations : int
        ``N_iter``, the optimizer's iteration budget (unset: the formulation's default).
    shots : int
        Measurement shots.
    layers : int
        Ansatz depth ``L`` (unset: 5; 2 with the lookahead formulation).
    q_p : int
        Qubits per parameter (10 qubits for 4): the surrogate's layout, and the objective
        formulation's code sizes (``2 + 2 (q_p - 2)`` position bits, ``q_p`` heading bits).
    readout : {"majority", "sign", "lowest"}
        MajorityVote of the shots, or the signs of ``<Z_i>`` from the shots; with the
        objective formulation also ``"lowest"``, the lowest-``J`` code among the shots
        (unset: the formulation's default).
    init_scale : float
        Standard deviation of ``theta_0`` [rad].
    engine_options, optimizer_options : mapping, optional
        Options of the engine (checked against its ``Options``; the ``aer`` noise model is
        ``engine_options={"noise": ...}``) and of the optimizer or the exact solver
        (``iterations`` comes from ``iterations``). ``optimizer_options=None`` with
        ``adaptive-spsa`` uses :data:`TUNED_ADAPTIVE_SPSA`; with the objective formulation
        and ``adam-adjoint``, learning rate 0.2 (:data:`OBJECTIVE_DEFAULTS`).
    surrogate : SurrogateOptions, optional
        The surrogate formulation's Hamiltonian, features and decoding (its keys
        ``hamiltonian``, ``weights``, ``structure``, ``features``, ``decode``,
        ``decode_mode``, ``clip``, ``reference_ground`` are top-level keys of
        :meth:`from_dict` and :meth:`to_dict`).
    objective : ObjectiveOptions, optional
        Candidates, weights of ``J`` and the solver of the objective and lookahead
        formulations (key ``objective``).
    lookahead : LookaheadOptions, optional
        Horizon, register code sizes, ``gamma`` and the register entanglers of the lookahead
        formulation (key ``lookahead``).
    team : TeamFormulationOptions, optional
        Register sizes, entanglers, reference and controls of the team formulation (key
        ``team``; ``objective`` gives its candidates, ``cvar_alpha`` and solver). The team
        formulation takes ansatz "FA" (the register ansatz) or "QAOA", readout ``"lowest"``
        and the statevector engine.

    Notes
    -----
    The records the formulation takes are made (from a mapping or ``None``: the defaults);
    the others are ``None``. :meth:`to_dict` writes the common keys and the formulation's
    keys only. Passing a record the formulation does not take is a :class:`ConfigError`
    naming it; in :meth:`from_dict` (the YAML and CLI keys) a key of another formulation is a
    :class:`ConfigError` naming the key (``hamiltonian``, ``lookahead.horizon``), even at its
    default value: it would do nothing. An empty record (``lookahead: {}``) sets nothing and
    is dropped.
    """

    formulation: str = "surrogate"
    ansatz: str = "FA"
    engine: str = "statevector"
    optimizer: str = None  # type: ignore[assignment]  # resolved by formulation
    iterations: int = None  # type: ignore[assignment]  # resolved by formulation
    shots: int = 1024
    layers: int = None  # type: ignore[assignment]  # resolved by formulation
    q_p: int = 4
    readout: str = None  # type: ignore[assignment]  # resolved by formulation
    init_scale: float = 0.1
    engine_options: Mapping[str, Any] | None = None
    optimizer_options: Mapping[str, Any] | None = None
    surrogate: SurrogateOptions | None = None
    objective: ObjectiveOptions | None = None
    lookahead: LookaheadOptions | None = None
    team: TeamFormulationOptions | None = None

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
        takes = FORMULATION_RECORDS.get(self.formulation, ())
        for name, cls in _RECORD_TYPES.items():
            value = getattr(self, name)
            if name in takes:
                object.__setattr__(self, name, as_record(value, cls, name))
            elif value is not None:
                raise ConfigError(_not_taken(name, self.formulation), field=name)
        if team:
            self._check_team()
        if lookahead and self.ansatz not in ("FA", QAOA):
            raise ConfigError("the lookahead formulation takes ansatz 'FA' or 'QAOA'; its "
                              "entanglement variants are lookahead.entanglers ('inter', "
                              "'intra', 'none')", field="ansatz")
        check_choice(self.ansatz, "ansatz", (*ANSATZ_VARIANTS, QAOA) if objective
                     else ANSATZ_VARIANTS)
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
        if self.engine not in TEAM_ENGINES:
            raise ConfigError("the team formulation runs on the statevector engine (its joint "
                              "table is one diagonal phase pass) or on aer-mps (Aer's "
                              "matrix_product_state method, J of sampled assignments, for "
                              "registers beyond the table)", field="engine")

    def _resolve_engine(self) -> None:
        """The engine's own options, made once (:attr:`engine_config`); the team
        formulation's ``aer-mps`` takes the planner's ``shots`` as its own."""
        raw: Mapping[str, Any] | None = self.engine_options
        if self.engine == MPSEngine.name and self.formulation == TEAM:
            options_type: Any = MPSOptions
            raw = {"shots": self.shots, **(raw or {})}
        else:
            try:
                options_type = ENGINES.get(self.engine).Options
            except ConfigError as exc:
                raise ConfigError(exc.message, field="engine") from None
        try:
            config = options_type.from_dict(raw, source=f"engine {self.engine}")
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

    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None, *, source: str = "options") -> Any:
        """The options of the flat YAML/CLI keys: the common ones, the surrogate's at the top
        level, ``objective`` and ``lookahead`` as mappings (see the class notes for a key of
        another formulation)."""
        d = dict(d or {})
        known = [f.name for f in fields(cls) if f.name != "surrogate"]
        known[known.index("objective"):known.index("objective")] = _SURROGATE_KEYS
        unknown = sorted(set(d) - set(known))
        if unknown:
            raise ConfigError(f"unknown option(s) {', '.join(unknown)} "
                              f"(known: {', '.join(known)})", source=source, field=unknown[0])
        surrogate = {k: d.pop(k) for k in _SURROGATE_KEYS if k in d}
        if surrogate:
            d["surrogate"] = surrogate
        formulation = d.get("formulation", "surrogate")
        try:
            check_choice(formulation, "formulation", FORMULATIONS)
            takes = FORMULATION_RECORDS.get(formulation, ())
            for name in _RECORD_TYPES:
                if name in d and name not in takes:
                    _check_unused(name, d.pop(name), formulation)
        except ConfigError as exc:
            raise ConfigError(exc.message, source=source, field=exc.field) from None
        return super().from_dict(d, source=source)

    def to_dict(self) -> dict[str, Any]:
        """The common keys and the formulation's own (the surrogate's at the top level)."""
        d = super().to_dict()
        for name in ("engine_options", "optimizer_options"):
            v = getattr(self, name)
            d[name] = dict(v) if v is not None else None
        for name in _RECORD_TYPES:
            if d.get(name) is None:
                d.pop(name, None)
        d.update(d.pop("surrogate", {}))
        return d
