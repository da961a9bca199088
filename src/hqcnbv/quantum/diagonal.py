"""Diagonal cost Hamiltonians: ``H_J = sum_x J(x) |x><x|`` and its exact Pauli-Z expansion (the
Walsh–Hadamard transform of :func:`walsh_coefficients`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.validation import check_real

__all__ = [
    "DiagonalCost",
    "walsh_coefficients",
    "walsh_pauli_op",
    "diagonal_of",
    "as_diagonal",
]


def _check_values(values: ArrayLike, field_name: str = "values") -> NDArray[np.float64]:
    """``values`` as a finite float vector of length ``2**n``, ``n >= 1``."""
    try:
        v = np.array(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError("must be a vector of real numbers", field=field_name) from None
    size = v.shape[0] if v.ndim == 1 else 0
    if size < 2 or size & (size - 1):
        raise ConfigError(f"need 2**n values (n >= 1), got shape {v.shape}", field=field_name)
    if not np.all(np.isfinite(v)):
        raise ConfigError("values must be finite", field=field_name)
    return v


@dataclass(frozen=True, eq=False)
class DiagonalCost:
    """A diagonal cost ``H_J = sum_k J[k] |k><k|`` on ``n`` qubits.

    Parameters
    ----------
    values : array_like, shape (2**n,)
        ``J`` [cost units] by basis-state index (qubit ``i`` in bit ``i`` of the index).
        Copied and made read-only.

    Attributes
    ----------
    values : ndarray of float, shape (2**n,)
    n_qubits : int
        ``n``.
    order : ndarray of int64, shape (2**n,)
        Basis states by increasing ``J`` (stable: ties by increasing index). CVaR and the
        lowest-cost readout use it.

    Notes
    -----
    The cost ``J`` of every basis state of ``n`` qubits is indexed as every probability vector of
    the package (Qiskit's little-endian order: index ``k`` has qubit ``i`` in bit ``i``). The
    engines accept it directly (the statevector engine weights its exact probabilities by ``J``;
    the sampling engines look sampled bitstrings up in ``J``), so the Pauli form is only needed
    where an operator is (Qiskit's estimators, drawing, tests).

    Examples
    --------
    >>> c = DiagonalCost([3.0, 1.0, 2.0, 0.5])
    >>> c.n_qubits, c.argmin, c.bitstring(c.argmin)
    (2, 3, '11')
    """

    values: NDArray[np.float64]
    n_qubits: int = field(init=False)
    order: NDArray[np.int64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        v = _check_values(self.values)
        v.setflags(write=False)
        order = np.argsort(v, kind="stable").astype(np.int64)
        order.setflags(write=False)
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "n_qubits", v.shape[0].bit_length() - 1)
        object.__setattr__(self, "order", order)

    @property
    def size(self) -> int:
        """``2**n``."""
        return int(self.values.shape[0])

    @property
    def argmin(self) -> int:
        """The basis state of lowest ``J`` (lowest index on ties)."""
        return int(self.order[0])

    @property
    def minimum(self) -> float:
        """``min J``."""
        return float(self.values[self.order[0]])

    def bitstring(self, index: int) -> str:
        """Qiskit bitstring (qubit 0 rightmost) of basis state ``index``."""
        return format(int(index), f"0{self.n_qubits}b")

    def rank(self, index: int) -> int:
        """0-based rank of state ``index`` by ``J``: the number of states of strictly lower
        ``J`` (so every state tied with the minimum has rank 0)."""
        return int(np.count_nonzero(self.values < self.values[int(index)]))

    def pauli_op(self, *, atol: float = 0.0) -> SparsePauliOp:
        """The exact Z-string expansion, :func:`walsh_pauli_op` of ``values``."""
        return walsh_pauli_op(self.values, atol=atol)

    def unit(self) -> DiagonalCost:
        """``J`` rescaled to ``[0, 1]``, ``(J - min J) / (max J - min J)`` (all 0 if flat):
        the same order, argmin and CVaR tails on one scale."""
        lo, hi = float(self.values.min()), float(self.values.max())
        if hi <= lo:
            return DiagonalCost(np.zeros_like(self.values))
        return DiagonalCost(np.asarray((self.values - lo) / (hi - lo), dtype=np.float64))

    def with_values(self, values: ArrayLike) -> DiagonalCost:
        """A cost on the same qubits with new values (ConfigError on another size)."""
        new = DiagonalCost(np.asarray(values))
        if new.n_qubits != self.n_qubits:
            raise ConfigError(f"cost on {new.n_qubits} qubits, expected {self.n_qubits}",
                              field="values")
        return new

    def to_dict(self) -> dict[str, Any]:
        """``{"values": [...], "n_qubits": n}`` (JSON-serialisable)."""
        return {"values": self.values.tolist(), "n_qubits": self.n_qubits}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> DiagonalCost:
        """Inverse of :meth:`to_dict` (``n_qubits``, if given, must match)."""
        cost = cls(np.asarray(data["values"], dtype=np.float64))
        if "n_qubits" in data and int(data["n_qubits"]) != cost.n_qubits:
            raise ConfigError(f"n_qubits {data['n_qubits']} does not match {cost.size} values",
                              field="n_qubits")
        return cost


def walsh_coefficients(values: ArrayLike) -> NDArray[np.float64]:
    r"""Coefficients ``c_z`` of ``H_J = sum_z c_z Z^z`` (fast Walsh–Hadamard transform).

    Parameters
    ----------
    values : array_like, shape (2**n,)
        ``J`` by basis-state index.

    Returns
    -------
    ndarray of float, shape (2**n,)
        ``c[z]``: the coefficient of the Z-string on the qubits set in ``z``
        (``c[0]`` is the mean of ``J``).

    Notes
    -----
    Walsh–Hadamard expansion. Every real diagonal operator is a sum of Z-strings,

    .. math:: H_J = \sum_{z=0}^{2^n-1} c_z Z^z, \qquad Z^z = \prod_{i: z_i = 1} Z_i,

    with ``<k|Z^z|k> = (-1)^{|z & k|}``, so ``J(k) = sum_z c_z (-1)^{|z & k|}``: ``J`` is the
    Walsh–Hadamard transform of ``c``, and since the transform matrix ``W`` satisfies
    ``W W = 2^n I``, ``c = W J / 2^n``. The fast transform computes it in ``n 2^n`` additions.
    Up to ``2^n`` terms are non-zero; only exact zeros (or, with ``atol``, coefficients of
    magnitude at most ``atol``) are dropped.
    """
    c = _check_values(values).copy()
    size = c.shape[0]
    h = 1
    while h < size:
        # butterflies (a, b) -> (a + b, a - b) over pairs at distance h, all at once
        v = c.reshape(-1, 2, h)
        a = v[:, 0, :].copy()
        v[:, 0, :] += v[:, 1, :]
        v[:, 1, :] = a - v[:, 1, :]
        h *= 2
    return c / size


def walsh_pauli_op(values: ArrayLike, *, atol: float = 0.0) -> SparsePauliOp:
    """The exact Z-only ``SparsePauliOp`` whose diagonal is ``values``.

    Parameters
    ----------
    values : array_like, shape (2**n,)
        ``J`` by basis-state index.
    atol : float
        Drop terms with ``|c_z| <= atol`` (default 0: only exact zeros). The identity term is
        always kept, so the operator is never empty.

    Returns
    -------
    SparsePauliOp
        Terms in increasing ``z`` (the identity first), at most ``2**n``.
    """
    check_real(atol, "atol", low=0.0)
    c = walsh_coefficients(values)
    n = c.shape[0].bit_length() - 1
    keep = np.flatnonzero(np.abs(c) > atol)
    if keep.size == 0 or keep[0] != 0:
        keep = np.concatenate([[0], keep])
    # symplectic form: z bits of term j are the bits of keep[j], no x bits
    zbits = ((keep[:, None] >> np.arange(n)[None, :]) & 1).astype(bool)
    from qiskit.quantum_info import PauliList

    paulis = PauliList.from_symplectic(zbits, np.zeros_like(zbits))
    return SparsePauliOp(paulis, c[keep].astype(np.complex128))


def diagonal_of(op: SparsePauliOp, *, require_diagonal: bool = True) -> NDArray[np.float64]:
    """The diagonal ``<k|op|k>`` for every basis state ``k`` (inverse of :func:`walsh_pauli_op`).

    Parameters
    ----------
    op : SparsePauliOp
        Hermitian on its diagonal (an imaginary diagonal part is a ConfigError).
    require_diagonal : bool
        ConfigError if ``op`` has a term with an X or Y factor (default); with False those
        terms are ignored (they have a zero diagonal).

    Returns
    -------
    ndarray of float, shape (2**n,)
    """
    if not isinstance(op, SparsePauliOp):
        raise ConfigError(f"expected a SparsePauliOp, got {type(op).__name__}",
                          field="hamiltonian")
    n = op.num_qubits
    x = np.asarray(op.paulis.x, dtype=bool)
    z = np.asarray(op.paulis.z, dtype=np.int64)
    has_x = x.any(axis=1)
    if require_diagonal and has_x.any():
        raise ConfigError("the operator has X or Y terms (not diagonal)", field="hamiltonian")
    c = np.asarray(op.coeffs, dtype=np.complex128) * (
        (-1j) ** np.asarray(op.paulis.phase, dtype=np.int64))
    c = c[~has_x]
    masks = z[~has_x] @ (1 << np.arange(n, dtype=np.int64))
    # accumulate coefficients by Z-mask, then invert the transform: J = W c
    coeffs = np.zeros(1 << n, dtype=np.complex128)
    np.add.at(coeffs, masks, c)
    scale = max(1.0, float(np.abs(coeffs).max(initial=0.0)))
    if np.abs(coeffs.imag).max(initial=0.0) > 1e-12 * scale:
        raise ConfigError("the operator's diagonal is not real", field="hamiltonian")
    return walsh_coefficients(coeffs.real) * (1 << n)


def as_diagonal(cost: DiagonalCost | SparsePauliOp | ArrayLike) -> DiagonalCost:
    """A :class:`DiagonalCost` from itself, a Z-only ``SparsePauliOp`` or a value vector."""
    if isinstance(cost, DiagonalCost):
        return cost
    if isinstance(cost, SparsePauliOp):
        return DiagonalCost(diagonal_of(cost))
    return DiagonalCost(np.asarray(cost))
