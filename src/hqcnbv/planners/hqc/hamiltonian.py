"""The five-component HQC-NBV cost Hamiltonian ``H = H_dir + H_dist + H_adj + H_orient + H_coh``,
each a :class:`SparsePauliOp` on the layout's ``n`` qubits, built from
:class:`~hqcnbv.planners.hqc.features.Features` only; every choice the paper leaves open is an
option (:class:`HamiltonianStructure`, :class:`HamiltonianWeights`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from qiskit.quantum_info import PauliList, SparsePauliOp

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_choice, check_real
from hqcnbv.planners.hqc.features.records import Features
from hqcnbv.quantum.encoding import QubitLayout

__all__ = [
    "HamiltonianWeights",
    "HamiltonianStructure",
    "VARIANTS",
    "COMPONENTS",
    "build_hamiltonian",
    "hamiltonian_components",
    "h_dir",
    "h_dist",
    "h_adj",
    "h_orient",
    "h_coh",
    "direction_coefficients",
    "coh_pairs",
    "pauli_terms",
]

VARIANTS: tuple[str, ...] = ("CH", "NC", "SQX")
COMPONENTS: tuple[str, ...] = ("dir", "dist", "adj", "orient", "coh")
"""The five components of ``H``, in the order they are summed."""
_ZZ_MODES = ("parity", "paper")
_COUPLINGS = ("adjacent", "all", "none")

Term = tuple[str, list[int], float]


@dataclass(frozen=True)
class HamiltonianWeights(OptionsMixin):
    """Every weight of the Hamiltonian (the paper gives no values; see docs/paper-mapping.md).

    Parameters
    ----------
    l_dir : float
        ``lambda_dir`` of ``alpha_Z1``, ``alpha_Z2``.
    l_diag : float
        ``lambda_diag`` of ``alpha_ZZ`` (equal to ``l_dir`` for the exact direction ordering).
    l_dist : float
        ``lambda_dist``.
    l_adj : float
        ``lambda_adj``.
    l_orient : float
        ``lambda_orient`` of the orientation Z terms.
    l_orient_x : float
        ``lambda_orient-X`` of the orientation X terms.
    gamma : float
        Decay factor ``gamma`` of the orientation X terms.
    l_couple : float
        Weight of the orientation ZZ couplings (not in the paper).
    l_coh : float
        ``lambda_coh`` of the XX terms.
    l_coh_x : float
        Weight of the coherence single-qubit X terms (not in the paper).
    """

    l_dir: float = 1.0
    l_diag: float = 1.0
    l_dist: float = 3.0
    l_adj: float = 3.0
    l_orient: float = 20.0
    l_orient_x: float = 0.1
    gamma: float = 0.7
    l_couple: float = 0.25
    l_coh: float = 0.2
    l_coh_x: float = 0.1

    def __post_init__(self) -> None:
        for name in ("l_dir", "l_diag", "l_dist", "l_adj", "l_orient", "l_orient_x", "gamma",
                     "l_couple", "l_coh", "l_coh_x"):
            check_real(getattr(self, name), name)


@dataclass(frozen=True)
class HamiltonianStructure(OptionsMixin):
    """Structural choices where the paper leaves room.

    Parameters
    ----------
    zz_mode : {"parity", "paper"}
        ``alpha_ZZ`` of ``H_dir``: the direction code's parity coefficient or the paper's
        literal diagonal formula.
    couple : {"adjacent", "all", "none"}
        Orientation ZZ pairs: ``(i, i+1)``, every ``i < j``, or none.
    nc_keeps_orient_x : bool
        Whether variant ``NC`` keeps the orientation X terms.

    Notes
    -----
    ``alpha_ZZcouple`` of ``H_orient`` (no formula in the paper) is
    ``-lambda_couple * rho * (1 - D) * b_i * b_j``, so the coupling reinforces the same target
    heading as the Z terms with the same confidence ``rho (1 - D)`` (its minimum is at
    ``Z_i Z_j = b_i b_j``). Variant ``NC`` keeps only Z-based terms: it drops ``H_coh`` *and*
    the orientation X terms (the literal reading of "retaining only the problem-encoding
    Z-based terms").
    """

    zz_mode: str = "parity"
    couple: str = "adjacent"
    nc_keeps_orient_x: bool = False

    def __post_init__(self) -> None:
        check_choice(self.zz_mode, "zz_mode", _ZZ_MODES)
        check_choice(self.couple, "couple", _COUPLINGS)


def _op(terms: Sequence[Term], n: int) -> SparsePauliOp:
    """A SparsePauliOp from ``(paulis, qubits, coeff)`` terms (``0 * I`` if empty).

    The same operator as ``SparsePauliOp.from_sparse_list`` (tested), built from the
    symplectic arrays in one go: from_sparse_list costs ~2 ms per component here, a sizeable
    part of a planning step.
    """
    if not terms:
        terms = [("", [], 0.0)]
    z = np.zeros((len(terms), n), dtype=bool)
    x = np.zeros((len(terms), n), dtype=bool)
    for i, (paulis, qubits, _c) in enumerate(terms):
        if len(set(qubits)) != len(qubits) or not all(0 <= q < n for q in qubits):
            raise ConfigError(f"bad qubits {list(qubits)} for {paulis!r} on {n} qubits",
                              field="qubits")
        for ch, q in zip(paulis, qubits, strict=True):
            if ch not in "XYZ":
                raise ConfigError(f"unknown Pauli {ch!r}", field="paulis")
            z[i, q] = ch in "YZ"
            x[i, q] = ch in "XY"
    return SparsePauliOp(PauliList.from_symplectic(z, x),
                         np.array([float(c) for _, _, c in terms], dtype=np.complex128))


def _layout(layout: Any) -> Any:
    return QubitLayout() if layout is None else layout


def direction_coefficients(f: Features, weights: HamiltonianWeights, *,
                           zz_mode: str = "parity") -> tuple[float, float, float]:
    """``(alpha_Z1, alpha_Z2, alpha_ZZ)`` of ``H_dir``.

    ``alpha_Z1 = l_dir tanh(e_W + e_S - e_E - e_N)``, ``alpha_Z2 = l_dir tanh(e_N + e_S - e_E
    - e_W)``; ``alpha_ZZ = l_diag tanh(e_N + e_W - e_E - e_S)`` (``"parity"``) or
    ``l_diag tanh(e_SE + e_NE - e_SW - e_NW)`` (``"paper"``).

    Notes
    -----
    The paper's ``alpha_ZZ`` does not match the direction code's parity (``Z0 Z1 = +1`` for E
    and S, ``-1`` for N and W); ``"parity"`` is the parity Walsh coefficient of the direction
    scores. With ``lambda_diag == lambda_dir`` the four direction energies are then ordered
    exactly as ``-e_E, -e_N, -e_W, -e_S``: every pairwise difference is
    ``2 lambda (tanh a +- tanh b)`` whose sign equals that of ``a +- b`` because ``tanh`` is odd
    and increasing, and ``a +- b`` is the exact difference.
    """
    check_choice(zz_mode, "zz_mode", _ZZ_MODES)
    a1 = weights.l_dir * math.tanh(f.e_W + f.e_S - f.e_E - f.e_N)
    a2 = weights.l_dir * math.tanh(f.e_N + f.e_S - f.e_E - f.e_W)
    if zz_mode == "parity":
        a3 = weights.l_diag * math.tanh(f.e_N + f.e_W - f.e_E - f.e_S)
    else:
        a3 = weights.l_diag * math.tanh(f.e_SE + f.e_NE - f.e_SW - f.e_NW)
    return a1, a2, a3


def _dir_terms(f: Features, w: HamiltonianWeights, layout: Any, zz_mode: str) -> list[Term]:
    q0, q1 = layout.dir
    a1, a2, a3 = direction_coefficients(f, w, zz_mode=zz_mode)
    return [("Z", [q0], a1), ("Z", [q1], a2), ("ZZ", [q0, q1], a3)]


def _dist_terms(f: Features, w: HamiltonianWeights, layout: Any) -> list[Term]:
    return [("Z", [q], w.l_dist * 2.0 ** -(i + 1) * f.proximity)
            for i, q in enumerate(layout.dist)]


def _adj_terms(f: Features, w: HamiltonianWeights, layout: Any) -> list[Term]:
    return [("Z", [q], w.l_adj * 2.0 ** -(i + 1) * (1.0 - f.c)) for i, q in enumerate(layout.adj)]


def _orient_z_terms(f: Features, w: HamiltonianWeights, layout: Any, couple: str) -> list[Term]:
    qs = tuple(layout.orient)
    conf = f.rho * (1.0 - f.D)
    terms: list[Term] = [("Z", [q], w.l_orient * 2.0 ** -(i + 1) * conf * f.b[i])
                         for i, q in enumerate(qs)]
    if couple == "adjacent":
        pairs = [(i, i + 1) for i in range(len(qs) - 1)]
    elif couple == "all":
        pairs = [(i, j) for i in range(len(qs)) for j in range(i + 1, len(qs))]
    else:
        pairs = []
    terms += [("ZZ", [qs[i], qs[j]], -w.l_couple * conf * f.b[i] * f.b[j]) for i, j in pairs]
    return terms


def _orient_x_terms(f: Features, w: HamiltonianWeights, layout: Any) -> list[Term]:
    return [("X", [q], w.l_orient_x * f.D * w.gamma ** i) for i, q in enumerate(layout.orient)]


def coh_pairs(layout: Any) -> list[tuple[int, int]]:
    """The XX pairs ``P`` of ``H_coh``: (dir, adj), (dist, adj), (dir, orient) first qubits.

    Notes
    -----
    These are the pairs the ansatz's inter-group CNOTs connect.
    """
    d, s, a, o = layout.dir[0], layout.dist[0], layout.adj[0], layout.orient[0]
    return [(d, a), (s, a), (d, o)]


def _coh_x_terms(f: Features, w: HamiltonianWeights, layout: Any) -> list[Term]:
    return [("X", [q], w.l_coh_x * (1.0 - f.c)) for q in range(layout.n_qubits)]


def _coh_xx_terms(f: Features, w: HamiltonianWeights, layout: Any) -> list[Term]:
    return [("XX", [i, j], w.l_coh * (1.0 - f.c)) for i, j in coh_pairs(layout)]


def h_dir(f: Features, *, weights: HamiltonianWeights | None = None, layout: Any = None,
          zz_mode: str = "parity") -> SparsePauliOp:
    """``H_dir = alpha_Z1 Z_q0 + alpha_Z2 Z_q1 + alpha_ZZ Z_q0 Z_q1`` on the direction qubits."""
    layout = _layout(layout)
    return _op(_dir_terms(f, weights or HamiltonianWeights(), layout, zz_mode), layout.n_qubits)


def h_dist(f: Features, *, weights: HamiltonianWeights | None = None,
           layout: Any = None) -> SparsePauliOp:
    """``H_dist = sum_i l_dist 2^-(i+1) (d_obs / d_max) Z_(l_dist + i)``."""
    layout = _layout(layout)
    return _op(_dist_terms(f, weights or HamiltonianWeights(), layout), layout.n_qubits)


def h_adj(f: Features, *, weights: HamiltonianWeights | None = None,
          layout: Any = None) -> SparsePauliOp:
    """``H_adj = sum_i l_adj 2^-(i+1) (1 - c) Z_(l_adj + i)``."""
    layout = _layout(layout)
    return _op(_adj_terms(f, weights or HamiltonianWeights(), layout), layout.n_qubits)


def h_orient(f: Features, *, weights: HamiltonianWeights | None = None, layout: Any = None,
             couple: str = "adjacent", include_x: bool = True) -> SparsePauliOp:
    """``H_orient``: Z terms ``l_orient 2^-(i+1) rho (1-D) b_i``, X terms
    ``l_orient_x D gamma^i`` and ZZ couplings ``-l_couple rho (1-D) b_i b_j``."""
    layout = _layout(layout)
    w = weights or HamiltonianWeights()
    terms = _orient_z_terms(f, w, layout, couple)
    if include_x:
        terms += _orient_x_terms(f, w, layout)
    return _op(terms, layout.n_qubits)


def h_coh(f: Features, *, weights: HamiltonianWeights | None = None, layout: Any = None,
          include_xx: bool = True) -> SparsePauliOp:
    """``H_coh = sum_i l_coh_x (1-c) X_i + sum_(i,j) in P l_coh (1-c) X_i X_j``.

    Notes
    -----
    The paper gives no formula for ``alpha_X_i``; ``l_coh_x (1 - c)`` applies to every qubit
    the same unexplored-area scaling the paper gives ``alpha_XX``.
    """
    layout = _layout(layout)
    w = weights or HamiltonianWeights()
    terms = _coh_x_terms(f, w, layout)
    if include_xx:
        terms += _coh_xx_terms(f, w, layout)
    return _op(terms, layout.n_qubits)


def hamiltonian_components(
    features: Features,
    *,
    variant: str = "CH",
    weights: HamiltonianWeights | None = None,
    layout: Any = None,
    structure: HamiltonianStructure | None = None,
) -> dict[str, SparsePauliOp]:
    """The five components ``dir, dist, adj, orient, coh`` of the variant's Hamiltonian.

    ``CH``: all terms; ``NC``: no ``H_coh`` and no orientation X terms (identity ``coh``);
    ``SQX``: ``H_coh``'s single-qubit X terms only.
    """
    n = _layout(layout).n_qubits
    terms = _component_terms(features, variant=variant, weights=weights, layout=layout,
                             structure=structure)
    return {k: _op(terms[k], n) for k in COMPONENTS}


def _component_terms(
    features: Features,
    *,
    variant: str,
    weights: HamiltonianWeights | None,
    layout: Any,
    structure: HamiltonianStructure | None,
) -> dict[str, list[Term]]:
    """The terms of :func:`hamiltonian_components`, component by component."""
    check_choice(variant, "hamiltonian", VARIANTS)
    layout = _layout(layout)
    w = weights or HamiltonianWeights()
    s = structure or HamiltonianStructure()
    orient = _orient_z_terms(features, w, layout, s.couple)
    if variant != "NC" or s.nc_keeps_orient_x:
        orient += _orient_x_terms(features, w, layout)
    coh: list[Term] = []
    if variant == "CH":
        coh = _coh_x_terms(features, w, layout) + _coh_xx_terms(features, w, layout)
    elif variant == "SQX":
        coh = _coh_x_terms(features, w, layout)
    return {
        "dir": _dir_terms(features, w, layout, s.zz_mode),
        "dist": _dist_terms(features, w, layout),
        "adj": _adj_terms(features, w, layout),
        "orient": orient,
        "coh": coh,
    }


def build_hamiltonian(
    features: Features,
    *,
    variant: str = "CH",
    weights: HamiltonianWeights | None = None,
    layout: Any = None,
    structure: HamiltonianStructure | None = None,
) -> SparsePauliOp:
    """``H = H_dir + H_dist + H_adj + H_orient + H_coh`` for the variant (``CH``, ``NC``,
    ``SQX``), simplified (duplicate Paulis summed, zero terms dropped).

    Notes
    -----
    A qubit in ``|0>`` has ``Z = +1`` and one in ``|1>`` has ``Z = -1``, so a term
    ``alpha Z_i`` with ``alpha > 0`` favours bit 1 when the energy is minimised. Pauli labels
    are little-endian (qubit ``i`` is character ``n-1-i``); every term is built with
    :meth:`SparsePauliOp.from_sparse_list` from explicit qubit indices.

    Examples
    --------
    >>> from hqcnbv.quantum.encoding import QubitLayout
    >>> f = Features(0.5, 0, 0, 0, 0, 0, 0, 0, 4.0, 8.0, 0.2, 0.3, 0.5, 0.0,
    ...              (-1, -1, -1, -1), 8.0, 10, True)
    >>> build_hamiltonian(f, layout=QubitLayout()).num_qubits
    10
    """
    terms = _component_terms(features, variant=variant, weights=weights, layout=layout,
                             structure=structure)
    return _op([t for k in COMPONENTS for t in terms[k]],
               _layout(layout).n_qubits).simplify(atol=1e-12)


def pauli_terms(op: SparsePauliOp) -> list[list[Any]]:
    """``[[label, coeff], ...]`` of an operator (real coefficients), for diagnostics."""
    return [[str(p), float(complex(c).real)] for p, c in zip(op.paulis.to_labels(), op.coeffs,
                                                             strict=True)]
