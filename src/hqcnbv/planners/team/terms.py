"""The pair terms ``w_ij`` and the pose blocking of the team cost, from
the views' cell sets and goal points (:func:`team_cost_of_views`, shared by the map builder and
the synthetic instances)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse
from numpy.typing import NDArray

from hqcnbv.planners.team.cost import TeamCost

__all__ = ["view_masks", "team_cost_of_views", "default_conflict"]


def view_masks(cells: Sequence[Sequence[NDArray[np.int64]]], n_cells: int
               ) -> tuple[scipy.sparse.csr_array, ...]:
    """Per robot, the sparse ``(2^b, n_cells)`` 0/1 matrix of the cells each view sees."""
    out = []
    for views in cells:
        idx = [np.asarray(v, dtype=np.int64) for v in views]
        rows = np.repeat(np.arange(len(idx)), [v.size for v in idx])
        cols = np.concatenate(idx) if idx else np.zeros(0, dtype=np.int64)
        out.append(scipy.sparse.csr_array((np.ones(rows.size, dtype=np.int64), (rows, cols)),
                                          shape=(len(idx), n_cells)))
    return tuple(out)


def default_conflict(u: NDArray[np.float64], used: NDArray[np.bool_]) -> float:
    """``1 + sum_i span_i`` of the used codes' ``u`` (see :func:`team_cost_of_views`)."""
    span = sum(float(np.ptp(u[i, used[i]])) for i in range(u.shape[0]))
    return 1.0 + span


def team_cost_of_views(u: NDArray[np.float64], cells: Sequence[Sequence[NDArray[np.int64]]],
                       goals: NDArray[np.float64], poses: NDArray[np.float64], *,
                       n_cells: int, gain_scale: float, separation: float,
                       used: NDArray[np.bool_], gains: NDArray[np.int64],
                       conflict: float | None = None,
                       blockers: NDArray[np.float64] | None = None,
                       extra: Sequence[NDArray[np.float64]] | None = None) -> TeamCost:
    """The :class:`TeamCost` of per-robot unary costs and views.

    Parameters
    ----------
    u : ndarray, shape (K, 2^b)
        Each robot's own cost per code [cost units] (padding included).
    cells : sequence of sequence of ndarray
        ``cells[i][c]``: flat indices of the cells robot ``i``'s view ``c`` sees (empty for
        padding).
    goals : ndarray, shape (K, 2^b, 2)
        Goal point ``(x, y)`` of every code [units] (anything for padding).
    poses : ndarray, shape (K, 2)
        The robots' current ``(x, y)`` [units].
    n_cells : int
        Size of the flat cell index space.
    gain_scale : float
        Cells per unit of cost [cells].
    separation : float
        Two clearances [units].
    used : ndarray of bool, shape (K, 2^b)
    gains : ndarray of int, shape (K, 2^b)
        ``|V|`` per code [cells].
    conflict : float, optional
        Cost of a conflict; default :func:`default_conflict`.
    blockers : ndarray, shape (M, 2), optional
        ``(x, y)`` of robots outside the cost [units]; they block goals as ``poses`` do.
    extra : sequence of ndarray, shape (2^b, 2^b), optional
        More pair terms [cost units], pairs ``i < j`` in lexicographic order, added to
        ``w`` (the default conflict then also exceeds their largest values' sum).

    Notes
    -----
    For robots ``i < j`` and codes ``a, b``:

    ``w_ij(a, b) = |V_ia & V_jb| / gain_scale + conflict * [ |g_ia - g_jb| < separation ]``

    with ``V`` a view's visible unknown cells, ``g`` its goal point [units] and
    ``separation`` two clearances (two robot radii). A robot's current pose blocks the
    others' goals: ``u_j(b)`` gains ``conflict`` where ``|g_jb - p_i| < separation`` for
    another robot's pose ``p_i``. ``conflict`` defaults to ``1 + sum_i span_i`` (``span_i``
    the spread of robot ``i``'s used ``u``), so that a conflict costs more than any change of
    the robots' own terms can win. Padded (unused) codes never conflict: their ``u`` already
    puts them last.
    """
    k = u.shape[0]
    u = np.array(u, dtype=np.float64)
    pen = default_conflict(u, used) if conflict is None else float(conflict)
    if conflict is None and extra is not None:
        pen += sum(float(e.max(initial=0.0)) for e in extra)
    masks = view_masks(cells, n_cells)
    # the others' current poses block a goal
    for j in range(k):
        for i in range(k):
            if i != j:
                near = np.hypot(*(goals[j] - poses[i]).T) < separation
                u[j] += pen * (near & used[j])
        for bx, by in (() if blockers is None else blockers):
            near = np.hypot(goals[j][:, 0] - bx, goals[j][:, 1] - by) < separation
            u[j] += pen * (near & used[j])
    ws: list[NDArray[np.float64]] = []
    overlaps = []
    for i in range(k):
        for j in range(i + 1, k):
            ov = np.asarray((masks[i] @ masks[j].T).toarray(), dtype=np.int64)
            d = np.linalg.norm(goals[i][:, None, :] - goals[j][None, :, :], axis=-1)
            clash = (d < separation) & used[i][:, None] & used[j][None, :]
            w = ov / gain_scale + pen * clash
            ws.append(w if extra is None else w + extra[len(ws)])
            overlaps.append(ov)
    cell_sets = tuple(tuple(np.asarray(c, dtype=np.int64) for c in views) for views in cells)
    return TeamCost(u, tuple(ws), used=used, gains=np.asarray(gains, dtype=np.int64),
                    cells=cell_sets, overlaps=tuple(overlaps))
