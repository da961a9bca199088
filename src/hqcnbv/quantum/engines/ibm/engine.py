"""The ``ibm`` engine: the ansatz compiled for an IBM backend and evaluated on one of three paths
(:class:`IBMEngine`'s Notes say which path for what).
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.engines.base import check_problem, resolve_rng
from hqcnbv.quantum.engines.ibm.assignment import calibrated_matrices, measured_matrices
from hqcnbv.quantum.engines.ibm.backends import backend_record, load_backend, scaled_target
from hqcnbv.quantum.engines.ibm.compiler import CompiledAnsatz, compile_best, structure_key
from hqcnbv.quantum.engines.ibm.fast import FastDevice, estimated_fidelity
from hqcnbv.quantum.engines.ibm.options import IBMOptions
from hqcnbv.quantum.engines.ibm.problem import (
    DeviceProblem,
    DiagonalDeviceProblem,
    FaithfulCheck,
)

__all__ = ["IBMEngine"]

log = logging.getLogger(__name__)

_CHECK_SEED = 14_000
"""Base seed of the faithful checks' own draws (offset by the step)."""


class IBMEngine:
    """An IBM backend, fake or real, as an engine (Notes).

    Notes
    -----
    ``IBMEngine(IBMOptions(backend="fake_torino", path="fast"))``. The engine is built once per
    planner; it compiles each ansatz structure once (:func:`~.compiler.compile_best`, cached by
    :func:`~.compiler.structure_key`), builds each path's device once per compiled ansatz, and
    every ``prepare`` (one per planning step) binds a new cost to them, so a step only binds
    parameters and runs.

    Which path for what:

    - ``fast`` (default): exploration runs and sweeps under a device's noise (about as fast as the
      noiseless simulator); an approximation, named in every record (``esp-depolarizing`` or
      ``local-depolarizing``), whose distance from the faithful path is measured and reported;
    - ``faithful``: Aer with the device's full noise model; seconds per evaluation, so a few steps
      or a check of the fast path (``faithful_check``), not a sweep;
    - ``runtime``: the real device through the saved account (or a fake one in local testing
      mode); every job id is recorded.

    Randomness: the ``seed`` option, else the ``rng`` given to ``prepare``, else the engine's own
    generator seeded with 0 at construction (so a planner that passes no generator still gives
    the same episode for the same seed).
    """

    name = "ibm"
    Options = IBMOptions

    def __init__(self, options: IBMOptions | None = None) -> None:
        self.options = options or IBMOptions()
        self._backend: Any = None
        self._compiled: dict[tuple[Any, ...], CompiledAnsatz] = {}
        self._devices: dict[tuple[Any, ...], Any] = {}
        self._mitigation: dict[tuple[Any, ...], NDArray[np.float64]] = {}
        self._fallback = np.random.default_rng(0)
        self.n_prepared = 0
        self.backend  # noqa: B018 - a missing account is an error when the engine is made

    # -- the backend and the compiled circuit ---------------------------------------------
    @property
    def backend(self) -> Any:
        """The ``BackendV2`` (loaded when the engine is made)."""
        if self._backend is None:
            o = self.options
            self._backend = load_backend(o.backend, account=o.account, instance=o.instance)
        return self._backend

    def compile(self, ansatz: Ansatz) -> CompiledAnsatz:
        """The ansatz compiled for the backend (once per ansatz structure)."""
        key = structure_key(ansatz.circuit)
        if key not in self._compiled:
            o = self.options
            self._compiled[key] = compile_best(ansatz, self.backend,
                                               optimization_level=o.optimization_level,
                                               seed_transpiler=o.seed_transpiler,
                                               trials=o.transpile_trials)
            c = self._compiled[key]
            log.info("compiled for %s: depth %d, %d two-qubit gates, layout %s",
                     self.backend.name, c.depth, c.two_qubit_gates, list(c.final_layout))
        return self._compiled[key]

    def readout_matrices(self, compiled: CompiledAnsatz) -> NDArray[np.float64]:
        """The calibrated (scaled) assignment matrices of the measured qubits."""
        scale = self.options.noise_scale if self.options.path != "runtime" else 1.0
        if scale == 0.0:
            return np.tile(np.eye(2), (compiled.n_qubits, 1, 1))
        return calibrated_matrices(scaled_target(self.backend, scale, compiled.final_layout),
                                   compiled.final_layout)

    def device(self, ansatz: Ansatz, path: str | None = None) -> Any:
        """The device object of ``path`` (default: the option) for ``ansatz`` (built once)."""
        path = path or self.options.path
        compiled = self.compile(ansatz)
        key = (structure_key(ansatz.circuit), path)
        if key not in self._devices:
            o = self.options
            if path == "fast":
                dev: Any = FastDevice(ansatz, compiled, self.readout_matrices(compiled),
                                      o.noise_scale, o.fast_model)
            elif path == "faithful":
                from hqcnbv.quantum.engines.ibm.faithful import FaithfulDevice

                dev = FaithfulDevice(self.backend, compiled, self.readout_matrices(compiled),
                                     o.noise_scale, o.method)
            else:
                from hqcnbv.quantum.engines.ibm.runtime import RuntimeDevice

                dev = RuntimeDevice(self.backend, compiled, mode=o.runtime_mode,
                                    sampler_options=o.sampler_options,
                                    estimator_options=o.estimator_options)
            self._devices[key] = dev
        return self._devices[key]

    def mitigation_matrices(self, ansatz: Ansatz) -> NDArray[np.float64] | None:
        """The assignment matrices that mitigation inverts (None without mitigation)."""
        o = self.options
        if o.mitigation == "none":
            return None
        compiled = self.compile(ansatz)
        key = structure_key(ansatz.circuit)
        if key not in self._mitigation:
            if o.assignment == "calibration":
                mats = self.readout_matrices(compiled)
            else:
                gen = np.random.default_rng(o.seed if o.seed is not None else 0)
                zeros, ones = self.device(ansatz).calibration(o.calibration_shots, gen)
                mats = measured_matrices(zeros, ones)
            self._mitigation[key] = mats
        return self._mitigation[key]

    # -- the engine protocol --------------------------------------------------------------
    def prepare(self, ansatz: Ansatz, hamiltonian: Any, *,
                rng: np.random.Generator | None = None,
                objective: Any = None) -> DeviceProblem | DiagonalDeviceProblem:
        """Bind ``ansatz`` and a cost (a ``SparsePauliOp``, or a ``DiagonalCost`` / CVaR on a
        Z-only operator) to the path; ``rng`` feeds the shots."""
        o = self.options
        compiled = self.compile(ansatz)
        gen = resolve_rng(o.seed, rng) or self._fallback
        check = None
        if o.faithful_check and self.n_prepared < o.faithful_check:
            check = FaithfulCheck(self.device(ansatz, "faithful"),
                                  _CHECK_SEED + self.n_prepared)
        self.n_prepared += 1
        kw: dict[str, Any] = {"shots": o.shots, "mitigation": self.mitigation_matrices(ansatz),
                              "rng": gen, "record": self.describe(compiled), "check": check}
        device = self.device(ansatz)
        diag, obj = _resolve(ansatz, hamiltonian, objective)
        if diag is not None:
            return DiagonalDeviceProblem(ansatz, diag, obj, compiled, device, **kw)
        check_problem(ansatz, hamiltonian)
        return DeviceProblem(ansatz, hamiltonian, compiled, device,
                             estimator=o.path == "runtime" and o.estimator_options is not None,
                             **kw)

    def describe(self, compiled: CompiledAnsatz | None = None) -> dict[str, Any]:
        """What a record says about this engine: the backend, path, noise and mitigation (and
        the compiled circuit's fidelity estimate); never the account."""
        o = self.options
        out: dict[str, Any] = {"engine": self.name, "backend": backend_record(self.backend),
                               "path": o.path, "noise_scale": o.noise_scale,
                               "mitigation": o.mitigation}
        if o.mitigation != "none":
            out["assignment"] = o.assignment
        if compiled is not None:
            out["estimated_fidelity"] = estimated_fidelity(
                compiled.gate_errors, o.noise_scale if o.path != "runtime" else 1.0)
        return out

    def close(self) -> None:
        """Close a runtime batch or session opened by this engine."""
        for dev in self._devices.values():
            close = getattr(dev, "close", None)
            if callable(close):
                close()


def _resolve(ansatz: Ansatz, cost: Any, objective: Any) -> tuple[Any, Any]:
    """``(diagonal, objective)`` as every engine reads them (:mod:`..costs`)."""
    from hqcnbv.quantum.engines.costs import resolve_cost

    return resolve_cost(ansatz, cost, objective)
