"""The exact ground-state solver: the Hamiltonian's ground state by diagonalisation, the control
of the experiments (a planner that samples the exact ground state instead of a variational
state) and the reference energy of the diagnostics (:func:`ground_energy`).
"""

from __future__ import annotations

import logging
from collections import OrderedDict
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse.linalg
from numpy.typing import NDArray

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_int, check_real

if TYPE_CHECKING:
    from qiskit.quantum_info import SparsePauliOp

__all__ = [
    "ExactOptions",
    "ExactSolver",
    "exact_ground_state",
    "ground_energy",
    "ground_space_probabilities",
    "lowest_eigenpairs",
]

logger = logging.getLogger(__name__)

_METHODS = ("auto", "dense", "sparse")


@dataclass(frozen=True)
class ExactOptions(OptionsMixin):
    """Options of the ``exact`` solver.

    Parameters
    ----------
    method : {"auto", "dense", "sparse"}
        Diagonalisation path (:func:`lowest_eigenpairs`'s Notes).
    dense_max_dim : int
        ``auto`` uses dense ``eigh`` up to this Hilbert-space dimension.
    degeneracy_tol : float
        Eigenvalues within this of the lowest belong to the ground space [energy units]
        (used by :meth:`ExactSolver.ground_space_probabilities`).
    """

    method: str = "auto"
    dense_max_dim: int = 64
    degeneracy_tol: float = 1e-8

    def __post_init__(self) -> None:
        check_choice(self.method, "method", _METHODS)
        check_int(self.dense_max_dim, "dense_max_dim", minimum=1)
        check_real(self.degeneracy_tol, "degeneracy_tol", low=0.0)


def _fix_phase(v: NDArray[np.complex128]) -> NDArray[np.complex128]:
    v = np.asarray(v, dtype=np.complex128)
    v = v / np.linalg.norm(v)
    mag = np.abs(v)
    i = int(np.flatnonzero(mag >= mag.max() - 1e-12)[0])
    return v * (np.conj(v[i]) / mag[i])


def _start_vector(dim: int) -> NDArray[np.float64]:
    # Deterministic and generic (no symmetry), so that Lanczos sees every symmetry sector.
    return np.random.default_rng(20250601).standard_normal(dim) + 0.1


def _sparse_matrix(h: SparsePauliOp) -> Any:
    """CSR matrix of ``h``; real when ``h`` has no imaginary entries (ARPACK's real symmetric
    driver is tens of times faster than the complex one for the HQC Hamiltonians, which hold
    only I, X and Z factors)."""
    mat = h.to_matrix(sparse=True).tocsr()
    if mat.nnz == 0 or not np.any(mat.data.imag):
        mat = scipy.sparse.csr_matrix((mat.data.real, mat.indices, mat.indptr), shape=mat.shape)
    return mat


#: The last few results of :func:`lowest_eigenpairs` by (operator, k, method): a planning step
#: asks for the same Hamiltonian's ground state more than once (decision and diagnostics).
_RECENT: OrderedDict[tuple[Any, ...], tuple[NDArray[np.float64], NDArray[np.complex128]]] = (
    OrderedDict())
_RECENT_SIZE = 4


def lowest_eigenpairs(h: SparsePauliOp, k: int = 1, *, method: str = "auto",
                      dense_max_dim: int = 64) -> tuple[NDArray[np.float64],
                                                        NDArray[np.complex128]]:
    """The ``k`` lowest eigenvalues (ascending) and eigenvectors (columns) of ``h``.

    The computation is deterministic (a fixed ARPACK start vector); the last few results are
    kept, keyed by the operator's Pauli table and coefficients, and handed out as copies.

    Parameters
    ----------
    h : SparsePauliOp
        A Hermitian operator on ``n`` qubits.
    k : int
        Number of eigenpairs (clipped to the dimension).
    method, dense_max_dim
        As in :class:`ExactOptions`.

    Returns
    -------
    values : ndarray of float64, shape (k,)
        Eigenvalues [energy units], ascending.
    vectors : ndarray of complex128, shape (2**n, k)
        Orthonormal eigenvectors, Qiskit index order (phases not fixed).

    Notes
    -----
    ``method="auto"`` (default): dense ``numpy.linalg.eigh`` for ``dim <= dense_max_dim`` (64,
    i.e. up to 6 qubits), otherwise ``scipy.sparse.linalg.eigsh(H, k=1, which="SA")`` on
    ``h.to_matrix(sparse=True)`` with a fixed, deterministic start vector, falling back to dense
    ``eigh`` if ARPACK fails or the residual ``||H v - E v||`` exceeds ``1e-6 (1 + |E|)``.
    ``"dense"`` / ``"sparse"`` force one path (``"sparse"`` still falls back on failure).
    """
    check_choice(method, "method", _METHODS)
    dim = 2 ** h.num_qubits
    k = max(1, min(int(k), dim))
    key = (h.num_qubits, h.paulis.x.tobytes(), h.paulis.z.tobytes(), h.paulis.phase.tobytes(),
           np.asarray(h.coeffs).tobytes(), k, method, dense_max_dim)
    hit = _RECENT.get(key)
    if hit is None:
        hit = _lowest_eigenpairs(h, k, method, dense_max_dim)
        _RECENT[key] = hit
        while len(_RECENT) > _RECENT_SIZE:
            _RECENT.popitem(last=False)
    return hit[0].copy(), hit[1].copy()


def _lowest_eigenpairs(h: SparsePauliOp, k: int, method: str, dense_max_dim: int
                       ) -> tuple[NDArray[np.float64], NDArray[np.complex128]]:
    """:func:`lowest_eigenpairs`, computed."""
    dim = 2 ** h.num_qubits
    use_dense = method == "dense" or (method == "auto" and dim <= dense_max_dim) or k >= dim - 1
    if not use_dense:
        mat = _sparse_matrix(h)
        off_diagonal = mat - scipy.sparse.diags(mat.diagonal())
        if k == 1 and off_diagonal.count_nonzero() == 0:
            # Diagonal (Z-only) Hamiltonian: the lowest entry is exact; pick the first minimum.
            diag = np.real(mat.diagonal())
            i = int(np.argmin(diag))
            vec = np.zeros((dim, 1), dtype=np.complex128)
            vec[i, 0] = 1.0
            return np.array([diag[i]], dtype=np.float64), vec
        try:
            vals, vecs = scipy.sparse.linalg.eigsh(mat, k=k, which="SA", v0=_start_vector(dim))
            order = np.argsort(vals)
            vals, vecs = np.real(vals[order]), vecs[:, order]
            res = np.linalg.norm(mat @ vecs - vecs * vals, axis=0)
            if np.all(res <= 1e-6 * (1.0 + np.abs(vals))):
                return vals.astype(np.float64), vecs.astype(np.complex128)
            logger.warning("eigsh residual %.3g too large; falling back to dense eigh",
                           float(res.max()))
        except (scipy.sparse.linalg.ArpackNoConvergence, scipy.sparse.linalg.ArpackError) as exc:
            logger.warning("eigsh failed (%s); falling back to dense eigh", exc)
    dense = np.asarray(h.to_matrix(), dtype=np.complex128)
    vals, vecs = np.linalg.eigh(dense)
    return vals[:k].astype(np.float64), vecs[:, :k].astype(np.complex128)


def exact_ground_state(h: SparsePauliOp, *, method: str = "auto",
                       dense_max_dim: int = 64) -> tuple[float, NDArray[np.complex128]]:
    """Lowest eigenvalue of ``h`` and a normalised eigenvector.

    Returns
    -------
    energy : float
        Ground-state energy [energy units].
    state : ndarray of complex128, shape (2**n,)
        A unit ground-state vector in Qiskit index order, phase fixed (largest component real
        positive). For a degenerate ground space: some vector in it (Notes).

    Notes
    -----
    The returned eigenvector is normalised, in Qiskit's little-endian index order
    (``h.to_matrix()`` order: qubit 0 is the least significant bit of the basis index), and its
    global phase is fixed so that its largest-magnitude component (the first one on ties within
    1e-12) is real positive. If the ground space is degenerate the vector is *some* unit vector in
    it (deterministic for a given Hamiltonian and method, but not canonical); for a
    basis-independent answer use :func:`ground_space_probabilities`.

    Examples
    --------
    >>> from qiskit.quantum_info import SparsePauliOp
    >>> e, v = exact_ground_state(SparsePauliOp.from_list([("Z", 1.0)]))
    >>> float(e), [float(abs(a)) for a in v]
    (-1.0, [0.0, 1.0])
    """
    vals, vecs = lowest_eigenpairs(h, 1, method=method, dense_max_dim=dense_max_dim)
    return float(vals[0]), _fix_phase(vecs[:, 0])


def ground_energy(h: SparsePauliOp) -> float:
    """Lowest eigenvalue of ``h`` [energy units]."""
    return exact_ground_state(h)[0]


def ground_space_probabilities(h: SparsePauliOp, tol: float = 1e-8, *, method: str = "auto",
                               dense_max_dim: int = 64) -> NDArray[np.float64]:
    """Basis probabilities of the uniform mixture over the (near-)degenerate ground space.

    Parameters
    ----------
    h : SparsePauliOp
        The Hamiltonian.
    tol : float
        Eigenvalues ``<= E_0 + tol`` span the ground space [energy units].

    Returns
    -------
    ndarray of float64, shape (2**n,)
        ``sum_j |v_j|^2 / d`` over an orthonormal basis ``v_1..v_d`` of the ground space (Qiskit
        index order); sums to 1 and does not depend on the basis chosen.

    Notes
    -----
    Returns ``diag(Pi) / d``: the computational-basis probabilities averaged over an orthonormal
    basis of the ``d``-dimensional (near-)degenerate ground space (eigenvalues within ``tol`` of
    the lowest), i.e. the measurement distribution of the uniform mixture of ground states; it
    does not depend on which basis the eigensolver returned.
    """
    check_real(tol, "tol", low=0.0)
    dim = 2 ** h.num_qubits
    k = 1
    while True:
        k = min(max(2 * k, 4), dim)
        vals, vecs = lowest_eigenpairs(h, k, method=method, dense_max_dim=dense_max_dim)
        inside = vals <= vals[0] + tol
        if not inside[-1] or k == dim:
            break
    probs = np.sum(np.abs(vecs[:, inside]) ** 2, axis=1)
    return np.asarray(probs / probs.sum(), dtype=np.float64)


class ExactSolver:
    """Exact diagonalisation of a Hamiltonian (the ``exact`` control of the ``hqc`` planner).

    Notes
    -----
    It sits beside the variational optimizers of :mod:`hqcnbv.quantum.optimizers` but is not one:
    an optimizer minimises a black-box energy function, while this solver needs the Hamiltonian
    itself (:meth:`solve`, :func:`exact_ground_state`).
    """

    name = "exact"
    Options = ExactOptions

    def __init__(self, options: ExactOptions | None = None):
        self.options = options or ExactOptions()

    def solve(self, h: SparsePauliOp) -> tuple[float, NDArray[np.complex128]]:
        """Ground-state energy [energy units] and a unit ground state
        (:func:`exact_ground_state`'s Notes)."""
        o = self.options
        return exact_ground_state(h, method=o.method, dense_max_dim=o.dense_max_dim)

    def ground_space_probabilities(self, h: SparsePauliOp) -> NDArray[np.float64]:
        """:func:`ground_space_probabilities` with this solver's options."""
        o = self.options
        return ground_space_probabilities(h, o.degeneracy_tol, method=o.method,
                                          dense_max_dim=o.dense_max_dim)
