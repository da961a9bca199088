"""Options of the ``surrogate`` formulation (``HQCOptions.surrogate``): the paper's section-4.2
Hamiltonian, features and decoding, with the tuned decode tables they resolve to."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin, as_record
from hqcnbv.foundation.validation import check_bool, check_choice
from hqcnbv.planners.hqc.decode_tables import DecodeTables
from hqcnbv.planners.hqc.features import FeatureOptions
from hqcnbv.planners.hqc.hamiltonian import VARIANTS, HamiltonianStructure, HamiltonianWeights

__all__ = ["SurrogateOptions", "DEFAULT_STEPS", "DEFAULT_OFFSETS", "RANKED_STEPS",
           "RANKED_OFFSETS", "DECODE_MODES"]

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

DECODE_MODES: tuple[str, ...] = ("ranked", "tables")


@dataclass(frozen=True)
class SurrogateOptions(OptionsMixin):
    """What the ``surrogate`` formulation builds: its Hamiltonian, features and decoding.

    In the YAML and CLI options of the ``hqc`` planner these are top-level keys
    (``{"hamiltonian": "NC"}``); :class:`~hqcnbv.planners.hqc.options.HQCOptions` gathers
    them into this record.

    Parameters
    ----------
    hamiltonian : {"CH", "NC", "SQX"}
        Hamiltonian variant.
    weights : HamiltonianWeights
        Every lambda and gamma.
    structure : HamiltonianStructure
        Structural Hamiltonian choices (``zz_mode`` ...).
    features : FeatureOptions
        Feature definitions (unset keys: ``e_mode="candidates"`` and ``unknown_decay=None``
        in ranked mode, the :class:`FeatureOptions` defaults in tables mode).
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
    reference_ground : bool
        Record the exact ground energy of ``H`` in the diagnostics.
    """

    hamiltonian: str = "CH"
    weights: HamiltonianWeights = field(default_factory=HamiltonianWeights)
    structure: HamiltonianStructure = field(default_factory=HamiltonianStructure)
    features: FeatureOptions = None  # type: ignore[assignment]  # resolved by decode_mode
    decode: DecodeTables = None  # type: ignore[assignment]  # resolved by decode_mode
    decode_mode: str = "ranked"
    clip: bool | None = None
    reference_ground: bool = True

    def __post_init__(self) -> None:
        check_choice(self.hamiltonian, "hamiltonian", VARIANTS)
        check_choice(self.decode_mode, "decode_mode", DECODE_MODES)
        ranked = self.decode_mode == "ranked"
        object.__setattr__(self, "weights",
                           as_record(self.weights, HamiltonianWeights, "weights"))
        object.__setattr__(self, "structure",
                           as_record(self.structure, HamiltonianStructure, "structure"))
        feats: Any = self.features
        if feats is None or isinstance(feats, Mapping):
            base_f = {"e_mode": "candidates", "unknown_decay": None} if ranked else {}
            feats = {**base_f, **dict(feats or {})}
        object.__setattr__(self, "features", as_record(feats, FeatureOptions, "features"))
        dec: Any = self.decode
        if dec is None or isinstance(dec, Mapping):
            base = ({"steps": RANKED_STEPS, "offsets": RANKED_OFFSETS} if ranked
                    else {"steps": DEFAULT_STEPS, "offsets": DEFAULT_OFFSETS})
            dec = {**base, **dict(dec or {})}
        object.__setattr__(self, "decode", as_record(dec, DecodeTables, "decode"))
        if ranked:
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
        check_bool(self.reference_ground, "reference_ground")
