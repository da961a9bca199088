r"""The team cost of one round, ``J(x_1..x_K) = sum_i u_i(x_i) +
sum_{i<j} w_ij(x_i, x_j)`` (:class:`TeamCost`), and the basis-state index of an assignment."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.quantum.diagonal import DiagonalCost

__all__ = ["TeamCost", "MAX_TABLE_QUBITS", "assignment_index", "index_assignment"]

MAX_TABLE_QUBITS = 24
"""Largest ``K b`` whose joint table :meth:`TeamCost.diagonal` builds (``2^24`` float64 =
128 MiB)."""


def assignment_index(assignments: ArrayLike, bits: int) -> NDArray[np.int64]:
    """Basis-state indices ``sum_i x_i 2^(i bits)`` of assignments ``(..., K)``."""
    a = np.asarray(assignments, dtype=np.int64)
    shifts = bits * np.arange(a.shape[-1], dtype=np.int64)
    return np.asarray(np.sum(a << shifts, axis=-1), dtype=np.int64)


def index_assignment(index: ArrayLike, n_robots: int, bits: int) -> NDArray[np.int64]:
    """Assignments ``(..., K)`` of basis-state indices (inverse of :func:`assignment_index`)."""
    k = np.asarray(index, dtype=np.int64)[..., None]
    shifts = bits * np.arange(n_robots, dtype=np.int64)
    return np.asarray((k >> shifts) & ((1 << bits) - 1), dtype=np.int64)


@dataclass(frozen=True, eq=False)
class TeamCost:
    """The pairwise team cost of one round.

    Parameters
    ----------
    u : array_like, shape (K, 2**b)
        ``u[i, c]``: robot ``i``'s own cost of its code ``c`` [cost units].
    w : sequence of array_like, shape (2**b, 2**b)
        ``w[p][c_i, c_j]`` for the ``p``-th pair ``(i, j)`` of :attr:`pairs` [cost units].
    pairs : sequence of (int, int), optional
        The robot pairs ``i < j`` of ``w``; default: every pair in lexicographic order.
    used : array_like of bool, shape (K, 2**b), optional
        Codes that name a real view (default: all); the rest are padding.
    gains : array_like of int, shape (K, 2**b), optional
        Unknown cells each view sees [cells] (for the pairwise and union gains).
    cells : sequence of sequence of ndarray, optional
        ``cells[i][c]``: flat indices of the cells view ``c`` of robot ``i`` sees.

    Attributes
    ----------
    n_robots, bits : int
        ``K`` and ``b``.

    Notes
    -----
    An assignment ``x = (x_1, .., x_K)`` gives every robot ``i`` one code ``x_i`` of its
    ``b``-bit candidate list (``2^b`` codes; the unused ones padded with a large ``u``).
    ``u_i`` is robot ``i``'s eq.-1 cost, ``w_ij`` the pair term (cells both views would see,
    plus a proximity penalty); how they are built from a map is
    :mod:`hqcnbv.planners.team.build`, so that the solvers can be run on synthetic instances
    (:mod:`hqcnbv.planners.team.synthetic`).

    The pairwise sum counts a cell seen by three views twice where the union counts it once:
    :meth:`union_gain` is the true number of distinct cells the ``K`` views see (needs the
    views' cell sets), :meth:`pairwise_gain` the estimate ``sum_i g_i - sum_{i<j} |V_i &
    V_j|`` that ``J`` is built on.
    """

    u: NDArray[np.float64]
    w: tuple[NDArray[np.float64], ...]
    pairs: tuple[tuple[int, int], ...] = ()
    used: NDArray[np.bool_] | None = None
    gains: NDArray[np.int64] | None = None
    cells: tuple[tuple[NDArray[np.int64], ...], ...] | None = None
    overlaps: tuple[NDArray[np.int64], ...] | None = field(default=None, repr=False)
    n_robots: int = field(init=False)
    bits: int = field(init=False)

    def __post_init__(self) -> None:
        u = np.array(self.u, dtype=np.float64)
        if u.ndim != 2 or u.shape[0] < 1 or u.shape[1] < 2 or u.shape[1] & (u.shape[1] - 1):
            raise ConfigError(f"u must be (K, 2**b), got shape {u.shape}", field="u")
        k, n = u.shape
        pairs = tuple(self.pairs) or tuple((i, j) for i in range(k) for j in range(i + 1, k))
        if len(self.w) != len(pairs):
            raise ConfigError(f"{len(self.w)} pair tables for {len(pairs)} pairs", field="w")
        ws = []
        for (i, j), wp in zip(pairs, self.w, strict=True):
            if not 0 <= i < j < k:
                raise ConfigError(f"pair ({i}, {j}) is not i < j < {k}", field="pairs")
            a = np.array(wp, dtype=np.float64)
            if a.shape != (n, n):
                raise ConfigError(f"w of pair ({i}, {j}) has shape {a.shape}", field="w")
            a.setflags(write=False)
            ws.append(a)
        if not (np.all(np.isfinite(u)) and all(np.all(np.isfinite(a)) for a in ws)):
            raise ConfigError("costs must be finite", field="u")
        u.setflags(write=False)
        used = (np.ones(u.shape, dtype=bool) if self.used is None
                else np.array(self.used, dtype=bool))
        if used.shape != u.shape or not used.any(axis=1).all():
            raise ConfigError("used must be (K, 2**b) with a used code per robot",
                              field="used")
        used.setflags(write=False)
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "w", tuple(ws))
        object.__setattr__(self, "pairs", pairs)
        object.__setattr__(self, "used", used)
        object.__setattr__(self, "n_robots", k)
        object.__setattr__(self, "bits", n.bit_length() - 1)

    # -- sizes ------------------------------------------------------------------------------
    @property
    def n_codes(self) -> int:
        """``2^b``, codes per robot."""
        return int(self.u.shape[1])

    @property
    def n_qubits(self) -> int:
        """``K b``."""
        return self.n_robots * self.bits

    @property
    def n_assignments(self) -> int:
        """``2^(K b)``."""
        return 1 << self.n_qubits

    def used_codes(self, robot: int) -> NDArray[np.int64]:
        """The used codes of ``robot``, increasing."""
        assert self.used is not None
        return np.flatnonzero(self.used[robot]).astype(np.int64)

    # -- evaluation -------------------------------------------------------------------------
    def evaluate(self, assignments: ArrayLike) -> NDArray[np.float64] | float:
        """``J`` of one assignment ``(K,)`` or a batch ``(B, K)`` [cost units]."""
        a = np.asarray(assignments, dtype=np.int64)
        one = a.ndim == 1
        a = np.atleast_2d(a)
        if a.shape[1] != self.n_robots:
            raise ConfigError(f"assignments need {self.n_robots} codes, got {a.shape[1]}",
                              field="assignments")
        if a.size and (a.min() < 0 or a.max() >= self.n_codes):
            raise ConfigError(f"codes must lie in [0, {self.n_codes})", field="assignments")
        out = self.u[np.arange(self.n_robots)[None, :], a].sum(axis=1)
        for (i, j), wp in zip(self.pairs, self.w, strict=True):
            out += wp[a[:, i], a[:, j]]
        return float(out[0]) if one else np.asarray(out, dtype=np.float64)

    def diagonal(self, *, max_qubits: int = MAX_TABLE_QUBITS) -> DiagonalCost:
        """``J`` of every assignment as a :class:`DiagonalCost` on ``K b`` qubits, in the
        register order below (ConfigError above ``max_qubits``).

        Notes
        -----
        Register order: ``K`` registers of ``b`` qubits, register ``i`` on qubits ``i b .. i b +
        b - 1``, so the basis-state index of ``x`` is ``k = sum_i x_i 2^(i b)`` (robot 0 in the
        lowest bits, Qiskit's little-endian order inside each register: qubit ``i b + q`` is bit
        ``q`` of ``x_i``; :func:`assignment_index`). The table is built robot by robot by
        broadcasting, ``2^(K b)`` float64 values, refused above ``max_qubits`` (default 24:
        128 MiB).
        """
        return DiagonalCost(self.table(max_qubits=max_qubits))

    def table(self, *, max_qubits: int = MAX_TABLE_QUBITS) -> NDArray[np.float64]:
        """The joint table ``(2^(K b),)`` of :meth:`diagonal` as a plain array."""
        if self.n_qubits > max_qubits:
            raise ConfigError(f"a table of 2^{self.n_qubits} values exceeds the cap of "
                              f"2^{max_qubits}", field="max_qubits")
        k, n = self.n_robots, self.n_codes
        # axis r of the K-dim array is robot K-1-r: C order puts robot 0 in the lowest bits
        t = np.zeros((n,) * k)
        for i in range(k):
            t += self.u[i].reshape(_axis_shape(k, i, n))
        for (i, j), wp in zip(self.pairs, self.w, strict=True):
            # axes of robots j > i come first: wp.T has j on its first axis
            shape = [1] * k
            shape[k - 1 - j] = n
            shape[k - 1 - i] = n
            t += wp.T.reshape(shape)
        return t.reshape(-1)

    # -- gains ------------------------------------------------------------------------------
    def pairwise_gain(self, assignment: Sequence[int]) -> int:
        """``sum_i g_i - sum_{i<j} |V_i & V_j|``, the gain ``J``'s pair terms model [cells]."""
        if self.gains is None or self.overlaps is None:
            raise ConfigError("the cost carries no gains", field="gains")
        a = [int(c) for c in assignment]
        total = sum(int(self.gains[i, c]) for i, c in enumerate(a))
        for (i, j), ov in zip(self.pairs, self.overlaps, strict=True):
            total -= int(ov[a[i], a[j]])
        return total

    def union_gain(self, assignment: Sequence[int]) -> int:
        """Distinct cells seen by any of the ``K`` views [cells] (needs :attr:`cells`)."""
        if self.cells is None:
            raise ConfigError("the cost carries no cell sets", field="cells")
        parts = [self.cells[i][int(c)] for i, c in enumerate(assignment)]
        return int(np.unique(np.concatenate(parts)).size) if parts else 0

    def to_dict(self) -> dict[str, Any]:
        """Sizes and terms (JSON-serialisable; not the cell sets)."""
        assert self.used is not None
        return {"n_robots": self.n_robots, "bits": self.bits, "u": self.u.tolist(),
                "w": [a.tolist() for a in self.w], "pairs": [list(p) for p in self.pairs],
                "used": self.used.tolist()}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TeamCost:
        """Inverse of :meth:`to_dict`."""
        return cls(np.asarray(data["u"]), tuple(np.asarray(a) for a in data["w"]),
                   pairs=tuple(tuple(p) for p in data.get("pairs", ())),  # type: ignore[misc]
                   used=None if data.get("used") is None else np.asarray(data["used"]))


def _axis_shape(k: int, robot: int, n: int) -> tuple[int, ...]:
    shape = [1] * k
    shape[k - 1 - robot] = n
    return tuple(shape)
