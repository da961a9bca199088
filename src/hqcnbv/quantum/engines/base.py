"""The engine interface: how energies, probabilities and samples of an ansatz are computed. An
:class:`Engine` is a named, option-carrying factory; :meth:`Engine.prepare` binds it to one
ansatz and one Hamiltonian and returns a :class:`PreparedProblem` (whose Notes hold the
conventions every engine shares) that the optimiser calls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray
from qiskit.quantum_info import SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import check_count, show_number
from hqcnbv.foundation.registry import Registry
from hqcnbv.quantum.ansatz import Ansatz

__all__ = [
    "Engine",
    "PreparedProblem",
    "PauliTerms",
    "MeasurementGroup",
    "ENGINES",
    "make_engine",
    "engine_names",
    "engine_class",
    "sample_counts",
    "pauli_terms",
    "measurement_groups",
    "check_problem",
    "check_thetas",
    "resolve_rng",
]


@runtime_checkable
class PreparedProblem(Protocol):
    """An ansatz and a Hamiltonian bound to an engine.

    Attributes
    ----------
    n_evaluations : int
        Parameter sets evaluated so far by :meth:`energies` (not by ``probabilities`` or
        ``sample``).

    Notes
    -----
    Conventions shared by every engine:

    - ``energies(thetas)`` takes a batch ``(B, P)`` and returns ``(B,)`` real energies
      ``<psi(theta)|H|psi(theta)>``; ``n_evaluations`` counts the parameter sets it evaluated.
    - ``probabilities(theta)`` returns the ``2**n`` outcome probabilities, index ``k`` having
      qubit ``i`` in bit ``i`` of ``k`` (Qiskit's little-endian order).
    - ``sample(theta, shots, rng)`` returns Qiskit bitstring counts (qubit 0 rightmost).
    - All randomness comes from an explicit ``np.random.Generator``: ``sample`` takes one; engines
      whose *energies* are random (finite shots, noise trajectories) take a ``seed`` option or the
      ``rng`` passed to ``prepare``.
    """

    n_evaluations: int

    def energies(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """Energies of a batch, ``(B, P) -> (B,)``."""
        ...

    def probabilities(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Outcome probabilities of one parameter set, ``(P,) -> (2**n,)``."""
        ...

    def sample(self, theta: NDArray[np.float64], shots: int,
               rng: np.random.Generator) -> dict[str, int]:
        """``shots`` measurement outcomes as Qiskit bitstring counts."""
        ...


@runtime_checkable
class Engine(Protocol):
    """A way of evaluating the ansatz (fast statevector, Qiskit reference, Aer).

    Attributes
    ----------
    name : str
        Registry name.
    options : Any
        Frozen options dataclass with ``to_dict``.
    """

    name: str
    options: Any

    def prepare(self, ansatz: Ansatz, hamiltonian: SparsePauliOp, *,
                rng: np.random.Generator | None = None, objective: Any = None
                ) -> PreparedProblem:
        """Bind to an ansatz and a Hamiltonian.

        ``rng`` feeds engines whose energies are random (finite shots, Gaussian precision,
        noisy trajectories) when their ``seed`` option is not set; exact engines ignore it.
        The built-in engines also take a :class:`~hqcnbv.quantum.diagonal.DiagonalCost` as
        the Hamiltonian and an ``objective`` (``None``/``"expectation"`` or a
        :class:`~hqcnbv.quantum.objectives.CVaR`; see :mod:`hqcnbv.quantum.engines.costs`).
        """
        ...


# ---------------------------------------------------------------------------------------------
# registry

ENGINES = Registry("engine", {
    "statevector": "hqcnbv.quantum.engines.statevector:StatevectorEngine",
    "qiskit": "hqcnbv.quantum.engines.qiskit_engine:QiskitEngine",
    "aer": "hqcnbv.quantum.engines.aer:AerEngine",
    "ibm": "hqcnbv.quantum.engines.ibm:IBMEngine",
}, group="hqcnbv.engines")
"""Every engine by name; other packages add theirs through the ``hqcnbv.engines`` entry points."""

engine_names = ENGINES.names
engine_class = ENGINES.get
make_engine = ENGINES.make


# ---------------------------------------------------------------------------------------------
# shared helpers


def resolve_rng(seed: int | None, rng: np.random.Generator | None) -> np.random.Generator | None:
    """The generator an engine draws from: the ``seed`` option first, else ``rng``, else None."""
    if seed is not None:
        return np.random.default_rng(seed)
    if rng is not None:
        return np.random.default_rng(rng)
    return None


def sample_counts(probabilities: NDArray[np.float64], shots: int,
                  rng: np.random.Generator) -> dict[str, int]:
    """Draw ``shots`` outcomes from a probability vector (one multinomial draw from ``rng``).

    Parameters
    ----------
    probabilities : ndarray, shape (2**n,)
        Index ``k`` has qubit ``i`` in bit ``i``; renormalised (rounding) before drawing.
    shots : int
        Number of outcomes, at least 1.
    rng : Generator

    Returns
    -------
    dict
        Qiskit bitstring (qubit 0 rightmost) -> count, outcomes in increasing index order.
    """
    p = np.asarray(probabilities, dtype=np.float64)
    size = p.shape[0] if p.ndim == 1 else 0
    if size < 2 or size & (size - 1):
        raise ConfigError(f"need a vector of 2**n probabilities, got shape {p.shape}",
                          field="probabilities")
    if not isinstance(shots, int | np.integer) or isinstance(shots, bool) or shots < 1:
        raise ConfigError(f"must be a positive integer, got {shots!r}", field="shots")
    n = size.bit_length() - 1
    p = np.clip(p, 0.0, None)
    p = p / p.sum()
    counts = rng.multinomial(int(shots), p)
    return {format(int(k), f"0{n}b"): int(counts[k]) for k in np.flatnonzero(counts)}


@dataclass(frozen=True)
class PauliTerms:
    """A Hermitian Pauli sum in symplectic form: ``H = sum_j c_j i^{|x_j & z_j|} X^x_j Z^z_j``.

    ``X^x Z^z`` on qubits by bit (qubit ``i`` is bit ``i`` of the masks), so term ``j`` maps
    ``|k>`` to ``c_j i^{|x & z|} (-1)^{|z & k|} |k ^ x>``; each qubit with both bits set is a
    ``Y = i X Z``.

    Attributes
    ----------
    x, z : ndarray of int64, shape (T,)
        Masks.
    coeffs : ndarray of float, shape (T,)
        Real coefficients of the Hermitian label-form Paulis (``I``, ``X``, ``Y``, ``Z``).
    n_qubits : int
    """

    x: NDArray[np.int64]
    z: NDArray[np.int64]
    coeffs: NDArray[np.float64]
    n_qubits: int


def pauli_terms(hamiltonian: SparsePauliOp, *, tol: float = 1e-12) -> PauliTerms:
    """Symplectic masks and real coefficients of ``hamiltonian`` (ConfigError if not Hermitian).

    Terms are not merged; a non-Hermitian operator is one whose label-form coefficients have
    an imaginary part above ``tol`` times the largest coefficient.
    """
    if not isinstance(hamiltonian, SparsePauliOp):
        raise ConfigError(f"expected a SparsePauliOp, got {type(hamiltonian).__name__}",
                          field="hamiltonian")
    paulis = hamiltonian.paulis
    n = hamiltonian.num_qubits
    weights = 1 << np.arange(n, dtype=np.int64)
    xb = np.asarray(paulis.x, dtype=np.int64)
    zb = np.asarray(paulis.z, dtype=np.int64)
    # label form: P = (-i)^phase * sigma_string (paulis.phase is the label phase)
    c = np.asarray(hamiltonian.coeffs, dtype=np.complex128) * (
        (-1j) ** np.asarray(paulis.phase, dtype=np.int64))
    scale = max(1.0, float(np.abs(c).max(initial=0.0)))
    if np.abs(c.imag).max(initial=0.0) > tol * scale:
        raise ConfigError("the Hamiltonian is not Hermitian (complex Pauli coefficients)",
                          field="hamiltonian")
    return PauliTerms(x=xb @ weights, z=zb @ weights, coeffs=c.real.copy(), n_qubits=n)


@dataclass(frozen=True)
class MeasurementGroup:
    """Terms measured together after one basis change (qubit-wise commuting).

    Attributes
    ----------
    basis : str
        One character per qubit, by qubit index (``basis[i]`` is qubit ``i``): ``"Z"`` (no
        change), ``"X"`` (``H`` before measuring) or ``"Y"`` (``S^dagger`` then ``H``).
    masks : ndarray of int64, shape (T,)
        Support of each term; in the rotated basis term ``j`` has eigenvalue
        ``(-1)^{|masks[j] & k|}`` on outcome ``k``.
    coeffs : ndarray of float, shape (T,)
    """

    basis: str
    masks: NDArray[np.int64]
    coeffs: NDArray[np.float64]


def measurement_groups(terms: PauliTerms) -> tuple[float, tuple[MeasurementGroup, ...]]:
    """Greedy qubit-wise-commuting grouping, in term order (as hardware would measure).

    Returns
    -------
    constant : float
        Sum of the identity terms' coefficients (measured for free).
    groups : tuple of MeasurementGroup
    """
    n = terms.n_qubits
    constant = 0.0
    bases: list[list[str]] = []
    members: list[list[tuple[int, float]]] = []
    for x, z, c in zip(terms.x.tolist(), terms.z.tolist(), terms.coeffs.tolist(), strict=True):
        if x == 0 and z == 0:
            constant += c
            continue
        ops = ["XYZ"[0 if (x >> q) & 1 and not (z >> q) & 1 else 1 if (x >> q) & 1 else 2]
               if ((x | z) >> q) & 1 else "I" for q in range(n)]
        for b, m in zip(bases, members, strict=True):
            if all(o == "I" or bo in ("I", o) for o, bo in zip(ops, b, strict=True)):
                for q, o in enumerate(ops):
                    if o != "I":
                        b[q] = o
                m.append((x | z, c))
                break
        else:
            bases.append(ops)
            members.append([(x | z, c)])
    groups = tuple(MeasurementGroup(
        basis="".join("Z" if o == "I" else o for o in b),
        masks=np.array([s for s, _ in m], dtype=np.int64),
        coeffs=np.array([c for _, c in m], dtype=np.float64)) for b, m in zip(
            bases, members, strict=True))
    return constant, groups


def check_problem(ansatz: Ansatz, hamiltonian: SparsePauliOp) -> None:
    """ConfigError unless the Hamiltonian acts on the ansatz's qubits."""
    if not isinstance(hamiltonian, SparsePauliOp):
        raise ConfigError(f"expected a SparsePauliOp, got {type(hamiltonian).__name__}",
                          field="hamiltonian")
    if hamiltonian.num_qubits != ansatz.n_qubits:
        raise ConfigError(f"Hamiltonian on {hamiltonian.num_qubits} qubits, ansatz on "
                          f"{ansatz.n_qubits}", field="hamiltonian")


def check_thetas(thetas: NDArray[np.float64], n_params: int, *,
                 batch: bool) -> NDArray[np.float64]:
    """``thetas`` as a float array of shape ``(B, P)`` (``batch``) or ``(P,)``."""
    a = np.asarray(thetas, dtype=np.float64)
    if batch:
        if a.ndim == 1 and a.shape[0] == n_params:
            a = a[None, :]
        ok = a.ndim == 2 and a.shape[1] == n_params
    else:
        ok = a.shape == (n_params,)
    if not ok:
        want = f"(B, {n_params})" if batch else f"({n_params},)"
        raise ConfigError(f"parameters must have shape {want}, got {a.shape}", field="thetas")
    if not np.all(np.isfinite(a)):
        raise ConfigError("parameters must be finite", field="thetas")
    return a


def check_shots(shots: int | None, field: str = "shots") -> None:
    """ConfigError unless ``shots`` is None or a positive integer."""
    if shots is not None and (not isinstance(shots, int) or isinstance(shots, bool)
                              or shots < 1):
        raise ConfigError(f"must be a positive integer or null, got {show_number(shots)}",
                          field=field)
    if shots is not None:
        check_count(shots, field, minimum=1, limit="max_shots")


def check_unit(value: float, field: str) -> None:
    """ConfigError unless ``value`` is a finite number in ``[0, 1]``."""
    if not (isinstance(value, int | float) and not isinstance(value, bool)
            and math.isfinite(value) and 0.0 <= value <= 1.0):
        raise ConfigError(f"must be a number in [0, 1], got {value!r}", field=field)
