"""The fast path: two named approximations of the device's noise (``local-depolarizing``, the
default, and ``esp-depolarizing``), a few vector operations on the noiseless distribution, so
an evaluation costs about as much as the noiseless one.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.quantum.ansatz import Ansatz
from hqcnbv.quantum.engines._program import I2, SDG, H, Program, apply_chunks, chunk_krons
from hqcnbv.quantum.engines.ibm.assignment import apply_assignment
from hqcnbv.quantum.engines.ibm.compiler import CompiledAnsatz

__all__ = ["APPROXIMATIONS", "REPORTED_TVD", "FastDevice", "estimated_fidelity", "qubit_fidelities"]

APPROXIMATIONS: dict[str, str] = {"global": "esp-depolarizing", "local": "local-depolarizing"}
"""The name under which each fast model is recorded."""

REPORTED_TVD: dict[str, float] = {"global": 0.2838, "local": 0.2128}
"""The largest total-variation distance from the faithful path measured for each model
(``docs/paper-mapping.md``): over fake Torino and fake Sherbrooke, the five parameter points and
both measurement bases of a T1 step (exact distributions, no shot noise). Recorded in every
fast-path step's diagnostics as ``reported_tvd``."""

_MAX_BATCH = 256


def estimated_fidelity(gate_errors: NDArray[np.float64], scale: float = 1.0) -> float:
    """``prod_g (1 - min(1, scale * e_g))``: the estimated success probability."""
    e = np.clip(np.asarray(gate_errors, dtype=np.float64) * scale, 0.0, 1.0)
    return float(np.prod(1.0 - e))


def qubit_fidelities(compiled: CompiledAnsatz, scale: float = 1.0) -> NDArray[np.float64]:
    """``f_i``: the product of the Pauli fidelities of the gates on the final physical qubit of
    logical qubit ``i`` (:class:`FastDevice`'s Notes)."""
    f: dict[int, float] = {}
    for e, qubits in zip(compiled.gate_errors, compiled.gate_qubits, strict=True):
        d = 2 ** len(qubits)
        pauli = 1.0 - min(1.0, float(e) * scale * d / (d - 1))
        for q in qubits:
            f[q] = f.get(q, 1.0) * max(0.0, pauli)
    return np.array([f.get(p, 1.0) for p in compiled.final_layout], dtype=np.float64)


class FastDevice:
    r"""The fast path's noise model of one compiled ansatz (Notes).

    Parameters
    ----------
    ansatz : Ansatz
    compiled : CompiledAnsatz
    readout : ndarray, shape (n, 2, 2)
        Assignment matrices of the measured qubits (identity for no readout error).
    scale : float
        Noise scale applied to the calibrated gate errors.
    model : {"local", "global"}
        Which approximation (Notes).

    Notes
    -----
    For a parameter set ``theta`` and a measurement basis, the measured distribution is modelled
    from the noiseless distribution ``p_ideal(theta)`` of the logical circuit in that basis (the
    compiled circuit equals it to rounding; the fast statevector kernel computes it) and the
    backend's calibration:

    - ``esp-depolarizing`` (``fast_model="global"``): a global depolarising channel weighted by
      the circuit's *estimated success probability*,

      .. math:: \tilde p = A \bigl( F\, p_{\mathrm{ideal}} + (1 - F)\, u \bigr), \qquad
                F = \prod_g (1 - e_g),

      with ``e_g`` the calibrated error of compiled gate ``g`` on its qubits (times
      ``noise_scale``; ``rz`` is virtual and error-free) and ``u`` the uniform distribution;
    - ``local-depolarizing`` (``fast_model="local"``, the default): one depolarising channel per
      measured qubit just before the measurement, ``p~ = A (D_{n-1} x ... x D_0) p_ideal`` with
      ``D_i = [[(1+f_i)/2, (1-f_i)/2], [(1-f_i)/2, (1+f_i)/2]]``, where ``f_i`` is the product of
      the Pauli fidelities ``1 - e_g d_g / (d_g - 1)`` (``d_g = 2^k`` for a ``k``-qubit gate) of
      the gates on the physical qubit that ends up holding logical qubit ``i``.

    ``A`` is the device's per-qubit readout confusion on the measured qubits (:mod:`.assignment`).
    With shots, ``shots`` outcomes are drawn from ``p~`` (one multinomial draw per parameter set
    and basis).

    The global model damps every non-identity Pauli expectation by the same ``F``, where the
    device damps a few-qubit term less than a circuit-wide product; the local model damps each
    qubit by the errors of its own gates only, ignoring that an early error spreads through later
    entangling gates (and attributes a routed qubit's gates to its final physical qubit). Neither
    models amplitude damping (a bias towards 0) or coherent errors. Their distances from the
    faithful path are in ``docs/paper-mapping.md``.
    """

    name = "fast"

    def __init__(self, ansatz: Ansatz, compiled: CompiledAnsatz, readout: NDArray[np.float64],
                 scale: float, model: str = "local") -> None:
        self.n = ansatz.n_qubits
        self.model = model
        self.program = Program(ansatz)
        self.fidelity = estimated_fidelity(compiled.gate_errors, scale)
        self.qubit_fidelity = qubit_fidelities(compiled, scale)
        # the local model as per-qubit (symmetric flip) matrices, the readout after them
        f = self.qubit_fidelity
        self._flips = np.stack([[[(1 + x) / 2, (1 - x) / 2], [(1 - x) / 2, (1 + x) / 2]]
                                for x in f]).reshape(self.n, 2, 2)
        self.readout = np.asarray(readout, dtype=np.float64)
        self._rotations: dict[str, tuple[NDArray[np.complex128], NDArray[np.complex128],
                                         NDArray[np.complex128]] | None] = {}
        self.n_runs = 0

    def _rotation(self, basis: str) -> tuple[NDArray[np.complex128], NDArray[np.complex128],
                                             NDArray[np.complex128]] | None:
        if basis not in self._rotations:
            if set(basis) == {"Z"}:
                self._rotations[basis] = None
            else:
                mats = np.stack([H if c == "X" else H @ SDG if c == "Y" else I2 for c in basis])
                lo, mid, hi = chunk_krons(mats[None], self.program.chunks)
                self._rotations[basis] = (lo[0], mid[0], hi[0])
        return self._rotations[basis]

    def ideal(self, thetas: NDArray[np.float64], bases: Sequence[str]) -> NDArray[np.float64]:
        """Noiseless distributions ``(G, B, 2^n)`` in each basis (``basis[i]``: qubit ``i``)."""
        out = np.empty((len(bases), thetas.shape[0], 1 << self.n))
        for s in range(0, thetas.shape[0], _MAX_BATCH):
            psi = self.program.run_kernel(np.ascontiguousarray(thetas[s:s + _MAX_BATCH]))
            for g, basis in enumerate(bases):
                rot = self._rotation(basis)
                phi = psi if rot is None else apply_chunks(psi, rot[0], rot[1], rot[2],
                                                           self.program.chunks)
                out[g, s:s + _MAX_BATCH] = phi.real ** 2 + phi.imag ** 2
        return out

    def noisy(self, ideal: NDArray[np.float64]) -> NDArray[np.float64]:
        """The model's measured distributions of noiseless ones ``(..., 2^n)``."""
        if self.model == "local":
            mixed = apply_assignment(ideal, self._flips)
        else:
            f = self.fidelity
            mixed = f * ideal + (1.0 - f) / ideal.shape[-1]
        return apply_assignment(mixed, self.readout)

    def distributions(self, thetas: NDArray[np.float64], bases: Sequence[str],
                      shots: int | None, rng: np.random.Generator | None
                      ) -> NDArray[np.float64]:
        """Measured distributions ``(G, B, 2^n)``: exact (``shots`` None) or the frequencies of
        ``shots`` draws."""
        p = self.noisy(self.ideal(thetas, bases))
        self.n_runs += len(bases) * thetas.shape[0]
        if shots is None:
            return p
        assert rng is not None
        p = np.clip(p, 0.0, None)
        p /= p.sum(axis=-1, keepdims=True)
        flat = p.reshape(-1, p.shape[-1])
        return (rng.multinomial(shots, flat) / shots).reshape(p.shape)

    def calibration(self, shots: int, rng: np.random.Generator
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Measured distributions of all-0 and all-1 (preparation assumed perfect)."""
        k = 1 << self.n
        delta = np.zeros((2, k))
        delta[0, 0] = delta[1, k - 1] = 1.0
        p = apply_assignment(delta, self.readout)
        draws = rng.multinomial(shots, np.clip(p, 0.0, None) / p.sum(axis=1, keepdims=True))
        return draws[0] / shots, draws[1] / shots

    def info(self) -> dict[str, Any]:
        """The model's name and fidelity estimate."""
        out: dict[str, Any] = {"approximation": APPROXIMATIONS[self.model],
                               "reported_tvd": REPORTED_TVD[self.model],
                               "estimated_fidelity": self.fidelity}
        if self.model == "local":
            out["qubit_fidelities"] = [round(float(x), 6) for x in self.qubit_fidelity]
        return out
