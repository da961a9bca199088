"""The options of the ``ibm`` device engine: which backend, how the circuit is compiled for it,
which execution path evaluates it, how its noise is scaled and whether readout errors are
mitigated. Credentials are never options (:class:`IBMOptions`'s Notes).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int, check_real
from hqcnbv.quantum.engines.base import check_shots

__all__ = ["IBMOptions", "PATHS", "MITIGATIONS", "ASSIGNMENTS", "FAST_MODELS", "METHODS",
           "RUNTIME_MODES", "looks_like_secret"]

PATHS: tuple[str, ...] = ("fast", "faithful", "runtime")
"""Execution paths: the named fast approximation, Aer with the device's noise model, and the
runtime's primitives (real hardware, or local testing mode for a fake backend)."""

MITIGATIONS: tuple[str, ...] = ("none", "readout")
ASSIGNMENTS: tuple[str, ...] = ("calibration", "measured")
FAST_MODELS: tuple[str, ...] = ("global", "local")
METHODS: tuple[str, ...] = ("density_matrix", "automatic", "statevector")
RUNTIME_MODES: tuple[str, ...] = ("job", "batch", "session")

# an IBM Quantum API key is 44 URL-safe characters; a classic token 128 hex digits
_SECRET = re.compile(r"[A-Za-z0-9_\-]{32,}")
_UUID = re.compile(r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")
_SECRET_KEYS = ("token", "apikey", "password", "secret")


def looks_like_secret(text: str) -> bool:
    """Whether ``text`` holds a run of 32 or more token characters (an API key or token);
    a UUID (a local job id) does not count."""
    return any(not _UUID.match(m.group(0)) for m in _SECRET.finditer(text))


def _check_name(value: Any, name: str, *, allow_none: bool) -> None:
    if value is None and allow_none:
        return
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(f"must be a non-empty string, got {value!r}", field=name)
    # a CRN names an instance (its account id is an identifier, not a credential)
    if looks_like_secret(value) and not (name == "instance" and value.startswith("crn:")):
        raise ConfigError("looks like an API token; credentials are never options: save the "
                          "account once with QiskitRuntimeService.save_account(...) and pass "
                          "its name as 'account'", field=name)


def _check_mapping(value: Any, name: str) -> None:
    if value is None:
        return
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise ConfigError("expected a mapping of option names to values", field=name)
    for key in value:
        if any(word in key.lower().replace("_", "") for word in _SECRET_KEYS):
            raise ConfigError(f"{key!r}: credentials are never options", field=name)


@dataclass(frozen=True)
class IBMOptions(OptionsMixin):
    """Options of the ``ibm`` engine.

    Parameters
    ----------
    backend : str
        A fake backend of ``qiskit_ibm_runtime.fake_provider`` by its name (``"fake_torino"``
        (Heron), ``"fake_sherbrooke"``, ``"fake_brisbane"`` (Eagle), ...), or the name of a
        real backend reachable through the saved account.
    optimization_level : int
        Preset pass manager level, 0-3 (default 3: on fake Torino, Sherbrooke and Brisbane it
        gave the highest estimated success probability at no more two-qubit gates than level
        2; the figures are in ``docs/paper-mapping.md``).
    seed_transpiler : int
        Seed of the transpiler's stochastic passes (layout, routing): same seed, same circuit.
        At most ``2**32 - 65`` (the transpiler takes 32-bit seeds; a 64-bit one overflows),
        so that every trial's seed fits.
    transpile_trials : int
        Compile with seeds ``seed_transpiler .. seed_transpiler + trials - 1`` and keep the
        circuit of highest estimated success probability (then fewest two-qubit gates, then
        lowest seed); the estimate varies by seed as much as by level.
    shots : int, optional
        Shots per measurement group and parameter set for the energies (default 1024).
        None: exact expectation values of the path's noise model (``fast`` and ``faithful``
        only; with ``method="density_matrix"`` on the faithful path).
    path : {"fast", "faithful", "runtime"}
        ``"fast"`` (default): the named approximation of :mod:`.fast` (the noiseless
        distribution, depolarised by the circuit's estimated fidelity, then the device's
        readout confusion). ``"faithful"``: Aer with the device's noise model
        (``NoiseModel.from_backend``). ``"runtime"``: the runtime's ``SamplerV2`` /
        ``EstimatorV2`` on the backend (real hardware, or local testing mode for a fake one).
    noise_scale : float
        Multiplies every calibrated gate and readout error and divides T1 and T2 (``0``:
        noiseless, the compiled circuit's ideal distribution). Local paths only.
    mitigation : {"none", "readout"}
        ``"readout"``: local readout-error mitigation (the inverse of the per-qubit assignment
        matrices applied to the measured distributions).
    assignment : {"calibration", "measured"}
        Where mitigation's assignment matrices come from: the backend's calibrated readout
        errors, or ``calibration_shots`` shots of the all-0 and all-1 states on the measured
        qubits, run on the same path.
    calibration_shots : int
        Shots per calibration circuit for ``assignment="measured"``.
    fast_model : {"local", "global"}
        The fast path's approximation (:mod:`.fast`): ``"local"`` (default,
        ``local-depolarizing``: each measured qubit depolarised by its own gates' errors) or
        ``"global"`` (``esp-depolarizing``: the uniform mixture by the estimated success
        probability). Local was the closer to the faithful path in total-variation distance
        on both fake devices (figures in ``docs/paper-mapping.md``).
    method : {"density_matrix", "automatic", "statevector"}
        Aer's method on the faithful path (density matrix: exact noisy state, shots are free).
    faithful_check : int
        Re-run the final sample of the first this-many planning steps (``prepare`` calls) on
        the faithful path and record the agreement in the diagnostics (fast path only).
    seed : int, optional
        Seed of the engine's draws (else the ``rng`` given to ``prepare``, else seed 0).
    account : str, optional
        Name of a saved ``QiskitRuntimeService`` account (real backends; default: the saved
        default account).
    instance : str, optional
        Runtime instance (CRN or hub/group/project) to select on the account.
    runtime_mode : {"job", "batch", "session"}
        Execution mode of the runtime primitives.
    sampler_options, estimator_options : mapping, optional
        Passed through to the runtime's ``SamplerV2`` / ``EstimatorV2`` (for example
        ``{"resilience_level": 1}`` or ``{"resilience": {"measure_mitigation": true}}``).
        With ``estimator_options`` set, the runtime path's energies use ``EstimatorV2`` on the
        laid-out observable; otherwise ``SamplerV2`` on the measurement groups.

    Notes
    -----
    A real backend is reached through an account saved with
    ``QiskitRuntimeService.save_account`` (named by ``account``), so no option, diagnostic or
    record ever holds a token.
    """

    backend: str = "fake_torino"
    optimization_level: int = 3
    seed_transpiler: int = 0
    transpile_trials: int = 4
    shots: int | None = 1024
    path: str = "fast"
    noise_scale: float = 1.0
    mitigation: str = "none"
    assignment: str = "calibration"
    calibration_shots: int = 8192
    fast_model: str = "local"
    method: str = "density_matrix"
    faithful_check: int = 0
    seed: int | None = None
    account: str | None = None
    instance: str | None = None
    runtime_mode: str = "job"
    sampler_options: Mapping[str, Any] | None = None
    estimator_options: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        _check_name(self.backend, "backend", allow_none=False)
        check_int(self.optimization_level, "optimization_level", minimum=0, maximum=3)
        check_int(self.seed_transpiler, "seed_transpiler", minimum=0, maximum=2**32 - 65)
        check_int(self.transpile_trials, "transpile_trials", minimum=1, maximum=64)
        check_shots(self.shots)
        check_choice(self.path, "path", PATHS)
        check_real(self.noise_scale, "noise_scale", low=0.0, high=100.0)
        check_choice(self.mitigation, "mitigation", MITIGATIONS)
        check_choice(self.assignment, "assignment", ASSIGNMENTS)
        check_int(self.calibration_shots, "calibration_shots", minimum=1)
        check_choice(self.fast_model, "fast_model", FAST_MODELS)
        check_choice(self.method, "method", METHODS)
        check_int(self.faithful_check, "faithful_check", minimum=0)
        check_int(self.seed, "seed", minimum=0, allow_none=True)
        _check_name(self.account, "account", allow_none=True)
        _check_name(self.instance, "instance", allow_none=True)
        check_choice(self.runtime_mode, "runtime_mode", RUNTIME_MODES)
        _check_mapping(self.sampler_options, "sampler_options")
        _check_mapping(self.estimator_options, "estimator_options")
        if self.is_fake:
            # a fake backend is known now (a real one only once the account is opened)
            from hqcnbv.quantum.engines.ibm.backends import fake_backend_names

            if self.backend.lower() not in fake_backend_names():
                raise ConfigError(f"unknown fake backend {self.backend!r} (known: "
                                  f"{', '.join(fake_backend_names())})", field="backend")
        if self.path == "runtime":
            if self.shots is None:
                raise ConfigError("the runtime path measures: shots must be an integer",
                                  field="shots")
            if self.noise_scale != 1.0:
                raise ConfigError("scales the noise of the local paths only (the runtime "
                                  "path runs the backend as it is)", field="noise_scale")
        elif self.shots is None and self.path == "faithful" and self.method != "density_matrix":
            raise ConfigError("exact expectations (shots null) on the faithful path need "
                              "method 'density_matrix'", field="shots")
        if self.faithful_check and self.path != "fast":
            raise ConfigError("checks the fast path against the faithful one (path 'fast' "
                              "only)", field="faithful_check")
        if (self.sampler_options or self.estimator_options) and self.path != "runtime":
            raise ConfigError("runtime primitive options apply to path 'runtime' only",
                              field="sampler_options" if self.sampler_options
                              else "estimator_options")

    @property
    def is_fake(self) -> bool:
        """Whether ``backend`` names a fake backend (``fake_*``)."""
        return self.backend.lower().startswith("fake_")

    def to_dict(self) -> dict[str, Any]:
        d = super().to_dict()
        for name in ("sampler_options", "estimator_options"):
            v = getattr(self, name)
            d[name] = dict(v) if v is not None else None
        return d
