"""The oracle bound's compiled kernels against the plain NumPy/SciPy expressions they replace,
bit for bit, on seeded random 0/1 matrices."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp

from hqcnbv.planners.oracle import dominated_rows, greedy_cover, lagrangian_bound
from hqcnbv.planners.oracle._kernels import BinaryCSR


def _random_01(rng: np.random.Generator, n: int, k: int, density: float) -> sp.csr_matrix:
    """A random 0/1 CSR matrix (bool), some rows empty, sorted indices."""
    dense = rng.random((n, k)) < density
    dense[rng.random(n) < 0.1] = False
    return sp.csr_matrix(dense)


def _spread(rng: np.random.Generator, k: int) -> np.ndarray:
    """Values over many magnitudes: their float sums depend on the order of the additions."""
    return rng.random(k) * np.exp(rng.normal(0.0, 12.0, k))


def _bits(x: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64).view(np.int64)


SHAPES = [(0, 5), (1, 7), (3, 40), (4, 40), (9, 33), (57, 120), (203, 64), (130, 300)]


@pytest.mark.parametrize(("n", "k"), SHAPES)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_row_sums_equal_scipy_bit_for_bit(n, k, seed):
    rng = np.random.default_rng(seed)
    m = _random_01(rng, n, k, rng.uniform(0.05, 0.6))
    a = BinaryCSR(m)
    ref_a = m.astype(np.float64).tocsr()
    for _ in range(3):
        x = _spread(rng, k)
        np.testing.assert_array_equal(_bits(a.row_sums(x)), _bits(ref_a @ x))


def test_the_order_test_can_fail():
    # the values make the order matter: a sum in another order differs on some row, so the
    # comparison above would catch a kernel that reordered the additions
    rng = np.random.default_rng(5)
    m = _random_01(rng, 57, 120, 0.4)
    x = _spread(rng, 120)
    ref = m.astype(np.float64).tocsr() @ x
    backwards = np.array([sum(float(v) for v in x[m.indices[m.indptr[r]:m.indptr[r + 1]]][::-1])
                          for r in range(m.shape[0])])
    assert np.any(_bits(backwards) != _bits(ref))
    np.testing.assert_array_equal(_bits(BinaryCSR(m).row_sums(x)), _bits(ref))


@pytest.mark.parametrize(("n", "k"), SHAPES)
@pytest.mark.parametrize("seed", [0, 3])
def test_reduced_costs_and_counts_equal_scipy(n, k, seed):
    rng = np.random.default_rng(seed)
    m = _random_01(rng, n, k, rng.uniform(0.05, 0.6))
    a = BinaryCSR(m)
    ref_a = m.astype(np.float64).tocsr()
    for scale in (0.01, 0.1, 1.0):
        u = rng.random(k) * scale
        red, taken = a.reduced_costs(u)
        ref_red = 1.0 - ref_a @ u
        np.testing.assert_array_equal(_bits(red), _bits(ref_red))
        chosen = np.flatnonzero(ref_red < 0.0)
        ref_taken = np.asarray(ref_a[chosen].sum(axis=0)).ravel()
        np.testing.assert_array_equal(_bits(taken), _bits(ref_taken))
        np.testing.assert_array_equal(
            _bits(taken), _bits(ref_a.T @ (ref_red < 0.0).astype(np.float64)))


def test_stored_entries_not_one_use_scipy():
    # an explicit zero: the 0/1 kernels do not apply, SciPy's products are used
    m = sp.csr_matrix((np.array([1.0, 0.0, 1.0]), np.array([0, 1, 2]), np.array([0, 2, 3])),
                      shape=(2, 3))
    x = np.array([1.0, 10.0, 100.0])
    np.testing.assert_array_equal(BinaryCSR(m).row_sums(x), [1.0, 100.0])
    red, taken = BinaryCSR(m).reduced_costs(x)
    np.testing.assert_array_equal(red, [0.0, -99.0])
    np.testing.assert_array_equal(taken, [0.0, 0.0, 1.0])


def _dominated_brute(m: sp.csr_matrix) -> np.ndarray:
    """A row is dropped if empty, or a subset of a larger row, or equal to an earlier row."""
    sets = [set(m.indices[m.indptr[r]:m.indptr[r + 1]].tolist()) for r in range(m.shape[0])]
    out = np.zeros(len(sets), dtype=bool)
    for r, s in enumerate(sets):
        out[r] = not s or any(
            p != r and s <= q and (len(q) > len(s) or p < r) for p, q in enumerate(sets))
    return out


@pytest.mark.parametrize("seed", range(12))
def test_dominated_rows_equal_brute_force(seed):
    rng = np.random.default_rng(seed)
    n, k = int(rng.integers(1, 60)), int(rng.integers(1, 150))
    m = _random_01(rng, n, k, rng.uniform(0.02, 0.5))
    lil = m.tolil()
    for _ in range(n // 3):  # plant subsets and copies of other rows
        src, dst = rng.integers(0, n, 2)
        cols = m.indices[m.indptr[src]:m.indptr[src + 1]]
        lil[dst, :] = False
        keep = cols[rng.random(cols.size) < rng.choice([0.5, 1.0])]
        for c in keep:
            lil[dst, c] = True
    m = lil.tocsr()
    expected = _dominated_brute(m)
    got = dominated_rows(m.copy())
    np.testing.assert_array_equal(got, expected)
    assert expected.any() and not expected.all()


def test_dominated_rows_unsorted_indices():
    # rows {2, 0} and {0, 2, 1} given out of order: the first is inside the second
    m = sp.csr_matrix((np.ones(5, dtype=bool), np.array([2, 0, 1, 2, 0]), np.array([0, 2, 5])),
                      shape=(2, 3))
    np.testing.assert_array_equal(dominated_rows(m), [True, False])


def _lagrangian_plain(mat, weights, need, iterations=300):
    """The subgradient loop with SciPy's products, as before the compiled kernels."""
    if need <= 0:
        return 0.0
    a = mat.astype(np.float64).tocsr()
    at = a.T.tocsr()
    w = weights.astype(np.float64)
    n, k = a.shape
    sizes = np.asarray(a @ w).ravel()
    u = np.full(k, 1.0 / max(float(sizes.max()), 1.0))
    best = 0.0
    target_ub = float(n)
    g = greedy_cover(mat, weights, need)
    if g is not None:
        target_ub = float(len(g))
    step_scale = 2.0
    since = 0
    for _ in range(iterations):
        red = 1.0 - a @ u
        x = red < 0.0
        ratio = np.argsort(u / w, kind="stable")
        cum = np.cumsum(w[ratio])
        m = int(np.searchsorted(cum, need - 1e-9))
        y = np.zeros(k)
        y[ratio[:m]] = 1.0
        if m < k:
            y[ratio[m]] = (need - (cum[m - 1] if m > 0 else 0.0)) / w[ratio[m]]
        val = float(red[x].sum() + u @ y)
        if val > best + 1e-9:
            best, since = val, 0
        else:
            since += 1
            if since >= 20:
                step_scale, since = step_scale / 2.0, 0
        chosen = np.flatnonzero(x)
        taken = (np.asarray(a[chosen].sum(axis=0)).ravel() if 4 * chosen.size < n
                 else at @ x.astype(np.float64))
        sub = y - taken
        nrm = float(sub @ sub)
        if nrm <= 1e-18 or step_scale < 1e-6:
            break
        u = np.maximum(0.0, u + step_scale * (target_ub - val) / nrm * sub)
    return best


@pytest.mark.parametrize("seed", range(6))
def test_lagrangian_bound_equals_the_plain_loop(seed):
    rng = np.random.default_rng(seed)
    n, k = int(rng.integers(5, 90)), int(rng.integers(5, 200))
    m = _random_01(rng, n, k, rng.uniform(0.03, 0.3))
    m = m[np.diff(m.indptr) > 0]
    keep = np.bincount(m.indices, minlength=k) > 0
    m = sp.csr_matrix(m[:, np.flatnonzero(keep)])
    w = rng.integers(1, 6, m.shape[1]).astype(np.int64)
    need = int(math.ceil(0.8 * w.sum()))
    got = lagrangian_bound(m, w, need, iterations=150)
    assert np.float64(got).view(np.int64) == np.float64(
        _lagrangian_plain(m, w, need, iterations=150)).view(np.int64)
    g = greedy_cover(m, w, need)
    assert lagrangian_bound(m, w, need, iterations=150,
                            upper=m.shape[0] if g is None else len(g)) == got
