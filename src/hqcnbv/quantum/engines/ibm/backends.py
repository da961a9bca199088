"""IBM backends for the ``ibm`` engine: fake (a snapshot of a device's calibration shipped with
``qiskit_ibm_runtime.fake_provider``) and real (through a saved ``QiskitRuntimeService``
account), both a ``BackendV2`` with a ``Target``; their record, and their scaled noise.
"""

from __future__ import annotations

import copy
import functools
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from hqcnbv.errors import ConfigError

__all__ = ["load_backend", "backend_record", "scaled_target", "restricted_target",
           "noise_model", "NoiseShim",
           "fake_backend_names", "require_runtime"]

log = logging.getLogger(__name__)

_BACKENDS: dict[tuple[str, str | None, str | None], Any] = {}
_NOISE: dict[tuple[Any, ...], Any] = {}
_TARGETS: dict[tuple[Any, ...], Any] = {}

#: Largest error a scaled calibration keeps (depolarising and readout bounds).
_MAX_GATE_ERROR = 0.75
_MAX_READOUT_ERROR = 0.5


def require_runtime() -> Any:
    """The ``qiskit_ibm_runtime`` module, or a ConfigError naming the ``ibm`` extra."""
    try:
        import qiskit_ibm_runtime
    except ImportError:
        raise ConfigError("the ibm engine needs qiskit-ibm-runtime: pip install 'hqcnbv[ibm]'",
                          field="backend") from None
    return qiskit_ibm_runtime


@functools.cache
def fake_backend_names() -> tuple[str, ...]:
    """Names of every fake backend of ``qiskit_ibm_runtime.fake_provider`` (``fake_*``)."""
    fp = require_runtime().fake_provider
    names = []
    for attr in dir(fp):
        if attr.startswith("Fake") and not attr.startswith(("FakeProvider", "FakeFractional")):
            names.append("fake_" + attr[4:].removesuffix("V2").lower())
    return tuple(sorted(set(names)))


def _fake(name: str) -> Any:
    fp = require_runtime().fake_provider
    stem = name[len("fake_"):]
    for attr in (f"Fake{stem.capitalize()}", f"Fake{stem.capitalize()}V2"):
        cls = getattr(fp, attr, None)
        if cls is not None:
            return cls()
    known = ", ".join(fake_backend_names())
    raise ConfigError(f"unknown fake backend {name!r} (known: {known})", field="backend")


def _real(name: str, account: str | None, instance: str | None) -> Any:
    runtime = require_runtime()
    try:
        service = runtime.QiskitRuntimeService(name=account, instance=instance)
    except Exception as exc:  # noqa: BLE001 - any failure to load the saved account
        # the message of a failed login never carries the token; keep only its type
        raise ConfigError(f"cannot open the saved IBM Quantum account"
                          f"{'' if account is None else ' ' + repr(account)} "
                          f"({type(exc).__name__}); save one with "
                          "QiskitRuntimeService.save_account(...)", field="account") from None
    try:
        return service.backend(name)
    except Exception as exc:  # noqa: BLE001 - unknown name, no access
        raise ConfigError(f"backend {name!r} is not available on the account "
                          f"({type(exc).__name__})", field="backend") from None


def load_backend(name: str, *, account: str | None = None, instance: str | None = None) -> Any:
    """The ``BackendV2`` named ``name`` (fake: ``fake_*``; else through the saved account).

    Cached per process by ``(name, account, instance)``.
    """
    key = (name.lower(), account, instance)
    if key not in _BACKENDS:
        _BACKENDS[key] = (_fake(name.lower()) if name.lower().startswith("fake_")
                          else _real(name, account, instance))
    return _BACKENDS[key]


def backend_record(backend: Any) -> dict[str, Any]:
    """What a record says about a backend: name, version, processor family, qubits, basis.

    Nothing of the account (no token, no instance) is included.
    """
    proc = getattr(backend, "processor_type", None)
    family = proc.get("family") if isinstance(proc, dict) else None
    revision = proc.get("revision") if isinstance(proc, dict) else None
    gates = sorted(n for n in backend.operation_names
                   if n not in ("delay", "measure", "reset", "if_else", "for_loop",
                                "switch_case", "while_loop", "barrier"))
    return {"name": str(backend.name), "version": str(getattr(backend, "backend_version", "")),
            "family": family, "revision": None if revision is None else str(revision),
            "num_qubits": int(backend.num_qubits), "basis_gates": gates,
            "fake": _is_fake(backend)}


def _is_fake(backend: Any) -> bool:
    try:
        from qiskit_ibm_runtime.fake_provider.fake_backend import FakeBackendV2
    except ImportError:  # pragma: no cover - the ibm extra is installed with the engine
        return False
    return isinstance(backend, FakeBackendV2)


def restricted_target(target: Any, qubits: Sequence[int]) -> Any:
    """A ``Target`` of the same size holding only the instructions on ``qubits`` (copies of
    their calibration; variable-width instructions dropped)."""
    from qiskit.transpiler import Target

    keep = set(int(q) for q in qubits)
    out = Target(num_qubits=target.num_qubits, dt=target.dt,
                 qubit_properties=target.qubit_properties)
    for name in target.operation_names:
        # copies: a scaled target rewrites its errors in place, which must not reach the
        # backend's own calibration (the next run on the backend would see them)
        sub = {q: copy.copy(p) for q, p in target[name].items()
               if q is not None and set(q) <= keep}
        if sub:
            out.add_instruction(target.operation_from_name(name), sub, name=name)
    return out


def scaled_target(backend: Any, scale: float, qubits: Sequence[int] | None = None) -> Any:
    """``backend.target`` (restricted to ``qubits`` if given) with errors ``x scale`` and T1,
    T2 ``/ scale``.

    ``scale == 1`` without ``qubits`` returns the backend's own target (no copy). Cached per
    process.

    Notes
    -----
    Noise scaling (``noise_scale = s``): every calibrated gate and readout error is multiplied by
    ``s`` (clipped to the largest physical value), every T1 and T2 divided by ``s``. The scaled
    target feeds ``qiskit_aer.noise.NoiseModel.from_backend`` (the faithful path) and the fast
    path's fidelity estimate alike, so both paths scale the same calibration.
    """
    if scale == 1.0 and qubits is None:
        return backend.target
    key = (str(backend.name), str(getattr(backend, "backend_version", "")), float(scale),
           None if qubits is None else tuple(sorted(int(q) for q in qubits)))
    if key in _TARGETS:
        return _TARGETS[key]
    target = (copy.deepcopy(backend.target) if qubits is None
              else restricted_target(backend.target, qubits))
    if scale != 1.0:
        _scale_errors(target, scale)
    _TARGETS[key] = target
    return target


def _scale_errors(target: Any, scale: float) -> None:
    for name in target.operation_names:
        props = target[name]
        for p in props.values():
            if p is None or p.error is None:
                continue
            bound = _MAX_READOUT_ERROR if name == "measure" else _MAX_GATE_ERROR
            p.error = min(bound, float(p.error) * scale)
    props = target.qubit_properties
    if props:
        # the target hands out copies of its qubit properties: build new ones and set them
        target.qubit_properties = [None if qp is None else _scaled_qubit(qp, scale)
                                   for qp in props]


def _scaled_qubit(qp: Any, scale: float) -> Any:
    from qiskit.transpiler import QubitProperties

    def div(v: float | None) -> float | None:
        return None if v is None else (math.inf if scale == 0 else float(v) / scale)

    return QubitProperties(t1=div(qp.t1), t2=div(qp.t2), frequency=qp.frequency)


@dataclass(frozen=True)
class NoiseShim:
    """The parts of a ``BackendV2`` that ``NoiseModel.from_backend`` reads, with a given target.

    Lets the noise model be built from a scaled copy of the target without copying the
    backend object (a fake backend holds its own simulator).
    """

    name: str
    target: Any
    operation_names: list[str]
    dt: float | None
    version: int = 2


def noise_model(backend: Any, scale: float = 1.0, qubits: Sequence[int] | None = None
                ) -> Any:
    """``NoiseModel.from_backend`` of the backend with its noise scaled (None when ``scale``
    is 0), on ``qubits`` only if given (a circuit's qubits: the same noise on them, built in a
    fraction of the time on a 100+-qubit device). Cached per process.

    Notes
    -----
    Built noise models are cached per process (``NoiseModel.from_backend`` takes seconds on a
    133-qubit device).
    """
    if scale == 0.0:
        return None
    key = (str(backend.name), str(getattr(backend, "backend_version", "")), float(scale),
           None if qubits is None else tuple(sorted(int(q) for q in qubits)))
    if key not in _NOISE:
        import warnings

        from qiskit_aer.noise import NoiseModel

        shim = NoiseShim(str(backend.name), scaled_target(backend, scale, qubits),
                         list(backend.operation_names), getattr(backend, "dt", None))
        with warnings.catch_warnings():
            # T2 > 2 T1 on some qubits is truncated by Aer (its own warning says so)
            warnings.simplefilter("ignore", UserWarning)
            _NOISE[key] = NoiseModel.from_backend(shim)
        log.info("noise model of %s x%g built", backend.name, scale)
    return _NOISE[key]
