"""The faithful path: Aer with the device's noise model (what ``AerSimulator.from_backend``
builds, on the compiled circuit's qubits only), on the compiled circuits, a whole batch per
Aer call.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from qiskit.circuit import QuantumCircuit

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.engines.ibm.assignment import apply_assignment, histogram
from hqcnbv.quantum.engines.ibm.backends import noise_model
from hqcnbv.quantum.engines.ibm.compiler import CompiledAnsatz, active_qubits

__all__ = ["FaithfulDevice", "simulator"]


def simulator(backend: Any, scale: float, method: str,
              qubits: Sequence[int] | None = None) -> Any:
    """An ``AerSimulator`` with the backend's noise model scaled by ``scale`` (on ``qubits``
    only, if given).

    Notes
    -----
    The noise model is ``qiskit_aer.noise.NoiseModel.from_backend`` of the backend (its noise
    scaled, :mod:`.backends`): per native gate a depolarising error and thermal relaxation from its
    calibrated error, duration and the qubits' T1/T2, and per measured qubit its readout error.
    It is what ``AerSimulator.from_backend(backend)`` builds, built on the compiled circuit's
    qubits only (the same errors on them, built in a fraction of the time on a 100+-qubit
    device).
    """
    from qiskit_aer import AerSimulator

    model = noise_model(backend, scale, qubits)
    kw: dict[str, Any] = {} if model is None else {"noise_model": model}
    if method != "automatic":
        kw["method"] = method
    return AerSimulator(**kw)


class FaithfulDevice:
    """Aer with the device's noise model on one compiled ansatz (Notes).

    Parameters
    ----------
    backend : BackendV2
    compiled : CompiledAnsatz
    readout : ndarray, shape (n, 2, 2)
        The noise model's assignment matrices of the measured qubits (for exact
        distributions).
    scale : float
    method : str
        Aer simulation method.

    Notes
    -----
    One Aer call evaluates a whole batch: each measurement circuit is compiled once and run with
    ``parameter_binds`` holding every parameter set of the batch (no Python-side binding). Aer
    truncates the 100+-qubit ISA circuit to the qubits it touches. With the default
    ``method="density_matrix"`` the noisy state is exact, so the shots cost nothing extra
    (measured faster than Aer's automatic choice, trajectories, on these circuits). Exact
    distributions (:meth:`exact`) come from ``save_probabilities`` on the density matrix with the
    readout confusion applied.
    """

    name = "faithful"

    def __init__(self, backend: Any, compiled: CompiledAnsatz, readout: NDArray[np.float64],
                 scale: float, method: str = "density_matrix") -> None:
        self.compiled = compiled
        self.n = compiled.n_qubits
        self.readout = np.asarray(readout, dtype=np.float64)
        self.method = method
        used = sorted(set(active_qubits(compiled.circuit)) | set(compiled.final_layout))
        self.sim = simulator(backend, scale, method, used)
        self._exact: dict[str, QuantumCircuit] = {}
        self.n_runs = 0

    def _binds(self, thetas: NDArray[np.float64]) -> list[dict[Any, list[float]]]:
        return [{p: thetas[:, j].tolist() for j, p in enumerate(self.compiled.parameters)}]

    def _run(self, circuit: QuantumCircuit, thetas: NDArray[np.float64], **kw: Any) -> Any:
        with_params = bool(circuit.parameters)
        res = self.sim.run([circuit], parameter_binds=self._binds(thetas) if with_params
                           else None, **kw).result()
        if not res.success:
            raise ConfigError(f"Aer failed: {res.status}", field="path")
        self.n_runs += thetas.shape[0]
        return res

    def counts(self, circuit: QuantumCircuit, thetas: NDArray[np.float64], shots: int,
               seed: int | None) -> NDArray[np.float64]:
        """Frequencies ``(B, 2^n)`` of ``shots`` shots of a measurement circuit per parameter
        set (one Aer call for the batch)."""
        kw: dict[str, Any] = {"shots": shots}
        if seed is not None:
            kw["seed_simulator"] = seed
        res = self._run(circuit, thetas, **kw)
        return np.stack([histogram(res.get_counts(b), self.n) for b in range(thetas.shape[0])])

    def _exact_circuit(self, basis: str) -> QuantumCircuit:
        if basis not in self._exact:
            qc = self.compiled.measurement_circuit(basis).remove_final_measurements(
                inplace=False)
            assert qc is not None
            qc.save_probabilities(list(self.compiled.final_layout))  # type: ignore[attr-defined]
            self._exact[basis] = qc
        return self._exact[basis]

    def exact(self, thetas: NDArray[np.float64], bases: Sequence[str]) -> NDArray[np.float64]:
        """Exact measured distributions ``(G, B, 2^n)`` (density matrix + readout)."""
        if self.method == "statevector":
            raise ConfigError("exact distributions need method 'density_matrix' or "
                              "'automatic'", field="method")
        out = np.empty((len(bases), thetas.shape[0], 1 << self.n))
        for g, basis in enumerate(bases):
            res = self._run(self._exact_circuit(basis), thetas, method="density_matrix")
            probs = np.stack([np.asarray(res.data(b)["probabilities"], dtype=np.float64)
                              for b in range(thetas.shape[0])])
            out[g] = apply_assignment(probs, self.readout)
        return out

    def distributions(self, thetas: NDArray[np.float64], bases: Sequence[str],
                      shots: int | None, rng: np.random.Generator | None
                      ) -> NDArray[np.float64]:
        """Measured distributions ``(G, B, 2^n)``: shot frequencies, or exact with ``shots``
        None."""
        if shots is None:
            return self.exact(thetas, bases)
        assert rng is not None
        return np.stack([self.counts(self.compiled.measurement_circuit(b), thetas, shots,
                                     int(rng.integers(2**31 - 1))) for b in bases])

    def calibration(self, shots: int, rng: np.random.Generator
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Measured distributions of all-0 and all-1 on the measured qubits."""
        zeros, ones = (self.counts(qc, np.zeros((1, 0)), shots, int(rng.integers(2**31 - 1)))[0]
                       for qc in self.compiled.calibration_circuits())
        return zeros, ones

    def info(self) -> dict[str, Any]:
        """The simulation method."""
        return {"method": self.method}
