"""The ``hqc`` planner: HQC-NBV, the paper's Algorithm 1 (one planning step per call).

Per step: features from the map ``M`` and the pose -> Hamiltonian ``H`` (five components) ->
ansatz ``U(theta)`` -> ``theta_0`` from the planner's generator -> minimise
``<psi(theta)|H|psi(theta)>`` for ``N_iter`` iterations -> sample shots from ``P(x)`` ->
MajorityVote -> DecodeParameters -> :class:`Proposal`. The loop validates the trajectory and
applies the classical fallback.

The ansatz depends only on the layout, variant and depth, so it is built once per planner
(Algorithm 1 rebuilds the same circuit every step). With ``optimizer="exact"`` the shots are
drawn from the exact ground state of ``H`` (a uniform mixture over a degenerate ground space)
instead of a variational state.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.planners.base import (
    Observation,
    OptionsMixin,
    PlanningContext,
    Proposal,
)
from hqcnbv.quantum.encoding import DecodeTables, QubitLayout, decode
from hqcnbv.quantum.features import FeatureOptions, Features, compute_features, reachable_point
from hqcnbv.quantum.hamiltonian import (
    VARIANTS,
    HamiltonianStructure,
    HamiltonianWeights,
    build_hamiltonian,
    pauli_terms,
)
from hqcnbv.quantum.readout import majority_vote, sample_counts, sign_readout
from hqcnbv.world.pose import Pose

__all__ = ["HQCOptions", "HQCPlanner", "DEFAULT_STEPS", "DEFAULT_OFFSETS"]

log = logging.getLogger(__name__)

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

_ANSATZ = ("FA", "NE", "IG", "EG")
_READOUTS = ("majority", "sign")
_DECODE_MODES = ("ranked", "tables")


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
    ansatz : {"FA", "NE", "IG", "EG"}
        Ansatz variant (paper section 6.1).
    hamiltonian : {"CH", "NC", "SQX"}
        Hamiltonian variant.
    engine : {"statevector", "qiskit", "aer"}
        Energy/sampling engine.
    optimizer : {"adaptive-spsa", "spsa", "cobyla", "powell", "exact"}
        Classical optimizer (``exact``: sample the exact ground state).
    iterations : int
        ``N_iter``, the optimizer's iteration budget.
    shots : int
        Measurement shots for the majority vote.
    noise : str, optional
        Noise model name passed to the ``aer`` engine.
    layers : int
        Ansatz depth ``L``.
    q_p : int
        Qubits per parameter (10 qubits for 4).
    readout : {"majority", "sign"}
        MajorityVote of the shots, or the signs of ``<Z_i>`` from the shots.
    weights : HamiltonianWeights
        Every lambda and gamma.
    structure : HamiltonianStructure
        Structural Hamiltonian choices (``zz_mode`` ...).
    features : FeatureOptions
        Feature definitions.
    decode : DecodeTables
        Step lengths, offsets and headings (defaults :data:`DEFAULT_STEPS`,
        :data:`DEFAULT_OFFSETS`, 16 headings).
    decode_mode : {"ranked", "tables"}
        DecodeParameters(q, v_t, M). ``"tables"``: the bits index fixed tables (step,
        offset, heading), the move optionally clipped (``clip``). ``"ranked"`` (default): the
        direction and orientation bits decode as with tables; the distance and adjustment
        bits index the decodable moves of the chosen direction *ranked by their view gain in
        M* -- the code that ``H_dist + H_adj`` makes cheapest decodes to the best move, the
        next cheapest to the second best, and so on. Needs ``features.e_mode="candidates"``.
    clip : bool
        Map-aware decoding (the paper's DecodeParameters takes ``M``): shorten a decoded move
        that would leave known-free space to the point the robot can validly reach along it,
        backed off by ``features.margin`` (default on; the loop's fallback would otherwise
        stop the robot flush against unexplored space).
    init_scale : float
        Standard deviation of ``theta_0`` [rad].
    engine_options, optimizer_options : mapping, optional
        Passed to ``make_engine`` / ``make_optimizer`` (``iterations`` comes from
        ``iterations``). ``optimizer_options=None`` with ``adaptive-spsa`` uses
        :data:`TUNED_ADAPTIVE_SPSA`.
    reference_ground : bool
        Record the exact ground energy of ``H`` in the diagnostics.
    """

    ansatz: str = "FA"
    hamiltonian: str = "CH"
    engine: str = "statevector"
    optimizer: str = "adaptive-spsa"
    iterations: int = 150
    shots: int = 1024
    noise: str | None = None
    layers: int = 5
    q_p: int = 4
    readout: str = "majority"
    weights: HamiltonianWeights = field(default_factory=HamiltonianWeights)
    structure: HamiltonianStructure = field(default_factory=HamiltonianStructure)
    features: FeatureOptions = None  # type: ignore[assignment]  # resolved by decode_mode
    decode: DecodeTables = None  # type: ignore[assignment]  # resolved by decode_mode
    decode_mode: str = "ranked"
    clip: bool = True
    init_scale: float = 0.1
    engine_options: Mapping[str, Any] | None = None
    optimizer_options: Mapping[str, Any] | None = None
    reference_ground: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "weights", _nested(self.weights, HamiltonianWeights, "weights"))
        object.__setattr__(self, "structure",
                           _nested(self.structure, HamiltonianStructure, "structure"))
        ranked = self.decode_mode == "ranked"
        feats: Any = self.features
        if feats is None or isinstance(feats, Mapping):  # unspecified keys keep the defaults
            base_f = {"e_mode": "candidates", "unknown_decay": None} if ranked else {}
            feats = {**base_f, **dict(feats or {})}
        object.__setattr__(self, "features", _nested(feats, FeatureOptions, "features"))
        dec: Any = self.decode
        if dec is None or isinstance(dec, Mapping):  # unspecified tables keep the defaults
            base = ({"steps": RANKED_STEPS, "offsets": RANKED_OFFSETS} if ranked
                    else {"steps": DEFAULT_STEPS, "offsets": DEFAULT_OFFSETS})
            dec = {**base, **dict(dec or {})}
        object.__setattr__(self, "decode", _nested(dec, DecodeTables, "decode"))
        for name, value, allowed in (("ansatz", self.ansatz, _ANSATZ),
                                     ("hamiltonian", self.hamiltonian, VARIANTS),
                                     ("readout", self.readout, _READOUTS),
                                     ("decode_mode", self.decode_mode, _DECODE_MODES)):
            if value not in allowed:
                raise ConfigError(f"must be one of {', '.join(allowed)}, got {value!r}",
                                  field=name)
        for name in ("iterations", "shots", "layers", "q_p"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < (0 if name == "iterations"
                                                                     else 1):
                raise ConfigError(f"must be a positive integer, got {v!r}", field=name)
        if not (isinstance(self.init_scale, int | float) and math.isfinite(self.init_scale)
                and self.init_scale >= 0):
            raise ConfigError(f"must be non-negative, got {self.init_scale!r}",
                              field="init_scale")
        for name in ("engine_options", "optimizer_options"):
            v = getattr(self, name)
            if v is not None and not isinstance(v, Mapping):
                raise ConfigError("expected a mapping", field=name)
        if ranked and self.features.e_mode != "candidates":
            raise ConfigError("decode_mode 'ranked' needs features.e_mode 'candidates'",
                              field="decode_mode")
        if self.noise is not None and self.engine != "aer":
            raise ConfigError("a noise model needs engine 'aer'", field="noise")

    def to_dict(self) -> dict[str, Any]:
        d = super().to_dict()
        for name in ("engine_options", "optimizer_options"):
            v = getattr(self, name)
            d[name] = dict(v) if v is not None else None
        return d


class HQCPlanner:
    """HQC-NBV: a variational circuit minimising a map-derived Hamiltonian picks the next view.

    Parameters
    ----------
    options : HQCOptions, optional
    """

    name = "hqc"
    Options = HQCOptions

    def __init__(self, options: HQCOptions | None = None):
        from hqcnbv.quantum.optimizers import make_optimizer

        self.options = options or HQCOptions()
        o = self.options
        self.layout = QubitLayout(q_p=o.q_p)
        self.tables = o.decode
        # check the tables fit the layout now (ConfigError naming the table)
        self.tables.step_table(self.layout)
        self.tables.offset_table(self.layout)
        self.tables.heading_table(self.layout)
        opt_opts = dict(o.optimizer_options if o.optimizer_options is not None else
                        (TUNED_ADAPTIVE_SPSA if o.optimizer == "adaptive-spsa" else {}))
        if o.optimizer != "exact":
            opt_opts.setdefault("iterations", o.iterations)
        self.optimizer: Any = make_optimizer(o.optimizer, opt_opts)
        self._ansatz: Any = None
        self._engine: Any = None
        self._rng = np.random.default_rng(0)
        self._context: PlanningContext | None = None

    # -- construction -------------------------------------------------------------------
    def _make_engine(self) -> Any:
        from hqcnbv.quantum.engines import make_engine

        o = self.options
        eng_opts = dict(o.engine_options or {})
        if o.noise is not None:
            eng_opts.setdefault("noise", o.noise)
        return make_engine(o.engine, eng_opts)

    @property
    def ansatz(self) -> Any:
        """The variational circuit (built once)."""
        if self._ansatz is None:
            from hqcnbv.quantum.ansatz import build_ansatz

            self._ansatz = build_ansatz(self.layout, variant=self.options.ansatz,
                                        layers=self.options.layers)
        return self._ansatz

    @property
    def engine(self) -> Any:
        """The engine (built once)."""
        if self._engine is None:
            self._engine = self._make_engine()
        return self._engine

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self._context = context
        self._rng = np.random.default_rng(rng)

    # -- one step -----------------------------------------------------------------------
    def features(self, obs: Observation) -> Features:
        """The map features of this observation."""
        return compute_features(np.asarray(obs.map), obs.pose, obs.context,
                                options=self.options.features, layout=self.layout,
                                tables=self.tables)

    def hamiltonian(self, f: Features) -> Any:
        """The cost Hamiltonian for features ``f``."""
        o = self.options
        return build_hamiltonian(f, variant=o.hamiltonian, weights=o.weights,
                                 layout=self.layout, structure=o.structure)

    def _solve(self, h: Any) -> tuple[dict[str, int], NDArray[np.float64], dict[str, Any]]:
        """Optimise and sample: ``(counts, probabilities, diagnostics)``."""
        o, rng = self.options, self._rng
        diag: dict[str, Any] = {"engine": o.engine, "optimizer": o.optimizer}
        if o.optimizer == "exact":
            energy, _state = self.optimizer.solve(h)
            probs = np.asarray(self.optimizer.ground_space_probabilities(h), dtype=np.float64)
            counts = sample_counts(probs, o.shots, rng)
            diag.update(final_energy=float(energy), cost_trace=[], n_evaluations=0,
                        n_iterations=0)
            return counts, probs, diag
        prepared = self.engine.prepare(self.ansatz, h)
        from hqcnbv.quantum.ansatz import initial_parameters

        theta0 = initial_parameters(self.ansatz, rng, scale=o.init_scale)
        res = self.optimizer.minimize(prepared.energies, theta0, rng=rng)
        theta = res.x_array
        counts = prepared.sample(theta, o.shots, rng)
        probs = np.asarray(prepared.probabilities(theta), dtype=np.float64)
        diag.update(final_energy=float(res.fun), cost_trace=list(res.cost_trace),
                    n_evaluations=int(res.n_evaluations), n_iterations=int(res.n_iterations),
                    message=res.message)
        return counts, probs, diag

    def plan(self, obs: Observation) -> Proposal:
        o = self.options
        f = self.features(obs)
        if not f.frontier:
            return Proposal(obs.pose, done=True,
                            diagnostics={"features": f.to_dict(), "reason": "no frontier"})
        h = self.hamiltonian(f)
        counts, probs, diag = self._solve(h)
        if o.readout == "majority":
            bitstring, count = majority_vote(counts)
        else:
            bitstring = sign_readout(counts, self.layout.n_qubits)
            count = int(counts.get(bitstring, 0))
        dec = decode(bitstring, obs.pose, layout=self.layout, tables=self.tables)
        target = dec.target
        clipped = False
        ranked: dict[str, Any] = {}
        if o.decode_mode == "ranked":
            target, ranked = self._ranked(f, h, dec)
        elif o.clip:
            target, clipped = self._clip(obs, target)
        diag.update(
            hamiltonian=pauli_terms(h),
            features=f.to_dict(),
            bitstring=bitstring,
            count=count,
            frequency=count / o.shots,
            probability=float(probs[int(bitstring, 2)]),
            decoded=dec.to_dict(),
            clipped=clipped,
        )
        if ranked:
            diag["ranked"] = ranked
        if o.reference_ground:
            from hqcnbv.quantum.optimizers import ground_energy

            diag["ground_energy"] = float(ground_energy(h))
        return Proposal(target, diagnostics=diag)

    def move_code_order(self, h: Any) -> list[int]:
        """Move codes ``a * n_dist + s`` (adjustment value ``a``, distance value ``s``) sorted
        by their energy under the Z terms of ``H`` on the distance and adjustment qubits
        (cheapest first; ties by code)."""
        lay = self.layout
        n_dist, n_adj = 1 << len(lay.dist), 1 << len(lay.adj)
        qubits = set(lay.dist) | set(lay.adj)
        terms = []
        for label, coeff in zip(h.paulis.to_labels(), h.coeffs, strict=True):
            on = [q for q in range(lay.n_qubits) if label[lay.n_qubits - 1 - q] != "I"]
            if on and set(on) <= qubits and all(label[lay.n_qubits - 1 - q] == "Z" for q in on):
                terms.append((on, float(np.real(coeff))))

        def energy(code: int) -> float:
            a, s = divmod(code, n_dist)
            bits: dict[int, int] = {}
            for i, q in enumerate(lay.dist):
                bits[q] = (s >> (len(lay.dist) - 1 - i)) & 1
            for i, q in enumerate(lay.adj):
                bits[q] = (a >> (len(lay.adj) - 1 - i)) & 1
            return sum(c * math.prod(1 - 2 * bits[q] for q in on) for on, c in terms)

        return sorted(range(n_dist * n_adj), key=lambda code: (energy(code), code))

    def _ranked(self, f: Features, h: Any, dec: Any) -> tuple[Pose, dict[str, Any]]:
        """Map-ranked DecodeParameters: the measured move code's energy rank picks the move of
        the same rank (by view gain) among the chosen direction's candidates."""
        n_dist = 1 << len(self.layout.dist)
        n_per = len(f.candidates) // 4
        order = self.move_code_order(h)
        code = dec.adjust_index * n_dist + dec.distance_index
        rank = order.index(code)
        block = f.candidates[dec.direction * n_per:(dec.direction + 1) * n_per]
        by_gain = sorted(range(n_per), key=lambda i: (-block[i][2], i))
        j = by_gain[rank]
        x, y, gain, best_heading = block[j]
        info = {"code": code, "rank": rank, "candidate": j, "gain": gain,
                "best_heading": best_heading}
        return Pose(float(x), float(y), dec.heading), info

    def _clip(self, obs: Observation, target: Pose) -> tuple[Pose, bool]:
        """Shorten the move to the validly reachable point along it in ``M``, backed off by
        the feature margin (:func:`hqcnbv.quantum.features.reachable_point`)."""
        end = reachable_point(obs.map, obs.pose, (target.x, target.y), obs.context.motion,
                              margin=self.options.features.margin)
        if end == (target.x, target.y):
            return target, False
        return Pose(float(end[0]), float(end[1]), target.theta), True
