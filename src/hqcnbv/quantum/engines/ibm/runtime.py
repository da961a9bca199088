"""The runtime path: ``qiskit_ibm_runtime``'s ``SamplerV2`` / ``EstimatorV2`` on a backend, real
(IBM Quantum through the saved account) or fake (the runtime's local testing mode, Aer with
the fake's noise); every job id is kept.
"""

from __future__ import annotations

import contextlib
import logging
import warnings
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.circuit import QuantumCircuit
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.engines.ibm.assignment import histogram
from hqcnbv.quantum.engines.ibm.backends import require_runtime
from hqcnbv.quantum.engines.ibm.compiler import CompiledAnsatz

__all__ = ["RuntimeDevice"]

log = logging.getLogger(__name__)


@contextlib.contextmanager
def _v2_primitives() -> Iterator[None]:
    """Build a V2 primitive without its deprecation notice (runtime >= 0.50 announces
    client-side successors; the V2 primitives remain the documented interface here)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r"The (Sampler|Estimator)V2 class is "
                                "deprecated", category=DeprecationWarning)
        yield


class RuntimeDevice:
    """The runtime primitives on one compiled ansatz (Notes).

    Parameters
    ----------
    backend : BackendV2
    compiled : CompiledAnsatz
    mode : {"job", "batch", "session"}
    sampler_options, estimator_options : mapping, optional
        Passed through to the primitives.

    Notes
    -----
    Every job id is kept (:attr:`job_ids`) and lands in the step's diagnostics.

    - Distributions (measurement groups, bitstring lookup, samples): one ``SamplerV2`` job per
      call holding one PUB per measurement circuit, each with the whole batch of parameter sets.
    - Energies with ``estimator_options`` (the runtime's resilience options, passed through: for
      example ``{"resilience_level": 1}``): one ``EstimatorV2`` job on the ISA circuit and the
      laid-out observable (``SparsePauliOp.apply_layout``), the runtime grouping and mitigating as
      it is told.

    ``runtime_mode`` ``"batch"`` or ``"session"`` opens one ``Batch`` / ``Session`` on first use;
    :meth:`close` closes it (the engine's ``close``).
    """

    name = "runtime"

    def __init__(self, backend: Any, compiled: CompiledAnsatz, *, mode: str = "job",
                 sampler_options: Mapping[str, Any] | None = None,
                 estimator_options: Mapping[str, Any] | None = None) -> None:
        self.backend = backend
        self.compiled = compiled
        self.n = compiled.n_qubits
        self.mode_name = mode
        self.sampler_options = dict(sampler_options or {})
        self.estimator_options = (None if estimator_options is None
                                  else dict(estimator_options))
        self.local = isinstance(backend, require_runtime().fake_provider.fake_backend
                                .FakeBackendV2)
        self.job_ids: list[str] = []
        self.n_runs = 0
        self._mode: Any = None

    def _execution_mode(self) -> Any:
        if self._mode is None:
            rt = require_runtime()
            if self.mode_name == "job":
                self._mode = self.backend
            else:
                cls = rt.Batch if self.mode_name == "batch" else rt.Session
                self._mode = cls(backend=self.backend)
        return self._mode

    def _options(self, base: Mapping[str, Any], seed: int | None) -> dict[str, Any]:
        opts = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in base.items()}
        if self.local and seed is not None:
            # local testing mode only: hardware has no simulator seed
            opts.setdefault("simulator", {})["seed_simulator"] = seed
        return opts

    def _submit(self, primitive: Any, pubs: list[Any], **kw: Any) -> Any:
        try:
            job = primitive.run(pubs, **kw)
        except Exception as exc:  # noqa: BLE001 - the runtime's own errors, by type
            raise ConfigError(f"the runtime rejected the job ({type(exc).__name__}: {exc})",
                              field="path") from None
        self.job_ids.append(str(job.job_id()))
        log.info("runtime job %s on %s", self.job_ids[-1], self.backend.name)
        return job.result()

    def counts(self, circuits: Sequence[QuantumCircuit], thetas: NDArray[np.float64],
               shots: int, seed: int | None) -> NDArray[np.float64]:
        """Frequencies ``(C, B, 2^n)`` of each circuit at each parameter set (one job)."""
        rt = require_runtime()
        with _v2_primitives():
            sampler = rt.SamplerV2(mode=self._execution_mode(),
                                   options=self._options(self.sampler_options, seed))
        pubs = [(qc, thetas) if qc.parameters else (qc,) for qc in circuits]
        res = self._submit(sampler, pubs, shots=shots)
        out = np.empty((len(circuits), thetas.shape[0], 1 << self.n))
        for c, qc in enumerate(circuits):
            data = res[c].data.meas
            if qc.parameters:
                for b in range(thetas.shape[0]):
                    out[c, b] = histogram(data.get_counts(b), self.n)
            else:
                out[c, :] = histogram(data.get_counts(), self.n)
        self.n_runs += len(circuits) * thetas.shape[0]
        return out

    def distributions(self, thetas: NDArray[np.float64], bases: Sequence[str],
                      shots: int | None, rng: np.random.Generator | None
                      ) -> NDArray[np.float64]:
        """Measured frequencies ``(G, B, 2^n)`` from one sampler job."""
        if shots is None:
            raise ConfigError("the runtime path measures: shots must be an integer",
                              field="shots")
        seed = None if rng is None else int(rng.integers(2**31 - 1))
        return self.counts([self.compiled.measurement_circuit(b) for b in bases], thetas,
                           shots, seed)

    def energies(self, observable: SparsePauliOp, thetas: NDArray[np.float64], shots: int,
                 seed: int | None) -> NDArray[np.float64]:
        """``<H>`` per parameter set from one ``EstimatorV2`` job (``observable`` laid out
        on the backend's qubits)."""
        rt = require_runtime()
        opts = self._options(self.estimator_options or {}, seed)
        opts.setdefault("default_shots", shots)
        with _v2_primitives():
            estimator = rt.EstimatorV2(mode=self._execution_mode(), options=opts)
        res = self._submit(estimator, [(self.compiled.circuit, observable, thetas)])
        self.n_runs += thetas.shape[0]
        return np.asarray(res[0].data.evs, dtype=np.float64).reshape(thetas.shape[0])

    def calibration(self, shots: int, rng: np.random.Generator
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Measured distributions of all-0 and all-1 on the measured qubits (one job)."""
        out = self.counts(self.compiled.calibration_circuits(), np.zeros((1, 0)), shots,
                          int(rng.integers(2**31 - 1)))
        return out[0, 0], out[1, 0]

    def close(self) -> None:
        """Close the batch or session, if one was opened."""
        if self._mode is not None and self._mode is not self.backend:
            self._mode.close()
        self._mode = None

    def info(self) -> dict[str, Any]:
        """Job ids and the execution mode (no account details)."""
        return {"job_ids": list(self.job_ids), "runtime_mode": self.mode_name,
                "local_testing_mode": self.local}
