r"""The fast path: a named approximation of the device, ``esp-depolarizing``.

For a parameter set ``theta`` and a measurement basis, the measured distribution is modelled as

.. math:: \tilde p = A \bigl( F\, p_{\mathrm{ideal}}(\theta) + (1 - F)\, u \bigr),

- ``p_ideal``: the noiseless distribution of the logical circuit in that basis (the compiled
  circuit equals it to rounding; the fast statevector kernel computes it);
- ``F``: the circuit's *estimated success probability*, the product over every compiled gate
  of ``1 - e_g`` with ``e_g`` the backend's calibrated error of that gate on its qubits
  (times ``noise_scale``; ``rz`` is virtual and error-free);
- ``u``: the uniform distribution (a global depolarising channel);
- ``A``: the device's per-qubit readout confusion on the measured qubits
  (:mod:`.assignment`).

With shots, ``shots`` outcomes are drawn from ``p~`` (one multinomial draw per parameter set and
basis). Everything is a few vector operations on ``2^n`` entries, so an evaluation costs about as
much as the noiseless one.

Notes
-----
What it leaves out, and how far that takes it from the faithful path, is measured by
``benchmarks/bench_device.py`` (total-variation distance of the distributions and energy error on
fixed parameter points, on two devices; the figures are in ``docs/paper-mapping.md``). Local
errors (a gate error flips a few qubits rather than randomising all of them), amplitude damping
(a bias towards 0) and coherent errors are not modelled; the depolarising mixture damps every
non-identity Pauli expectation by the same factor ``F``.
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

__all__ = ["APPROXIMATION", "FastDevice", "estimated_fidelity"]

APPROXIMATION = "esp-depolarizing"
"""The name under which the fast path's model is recorded."""

_MAX_BATCH = 256


def estimated_fidelity(gate_errors: NDArray[np.float64], scale: float = 1.0) -> float:
    """``prod_g (1 - min(1, scale * e_g))``: the estimated success probability."""
    e = np.clip(np.asarray(gate_errors, dtype=np.float64) * scale, 0.0, 1.0)
    return float(np.prod(1.0 - e))


class FastDevice:
    """The ``esp-depolarizing`` model of one compiled ansatz (see the module docstring).

    Parameters
    ----------
    ansatz : Ansatz
    compiled : CompiledAnsatz
    readout : ndarray, shape (n, 2, 2)
        Assignment matrices of the measured qubits (identity for no readout error).
    scale : float
        Noise scale applied to the calibrated gate errors.
    """

    name = "fast"

    def __init__(self, ansatz: Ansatz, compiled: CompiledAnsatz, readout: NDArray[np.float64],
                 scale: float) -> None:
        self.n = ansatz.n_qubits
        self.program = Program(ansatz)
        self.fidelity = estimated_fidelity(compiled.gate_errors, scale)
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
        """``A (F p + (1 - F) u)`` of noiseless distributions ``(..., 2^n)``."""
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
        return {"approximation": APPROXIMATION, "estimated_fidelity": self.fidelity}
