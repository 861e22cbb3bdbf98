"""The plane grid of KSG algorithm 1 on one x and one y column (issue 24).

The reference is a plain numpy O(N^2) evaluation written here: for each row i
the max-norm distances to every other row, sorted; eps_i is the k-th of them
and, where it is 0, dups_i is the number of other rows at distance 0. The
public estimate is checked against tests/test_ksg.py's brute-force KSG.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from infomotiv.estimators import _ksg_kernels as K
from infomotiv.estimators.ksg import KSGEstimator

from .test_ksg import _quiet, brute_ksg


def brute_eps(Z: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    d = np.abs(Z[:, None, :] - Z[None, :, :]).max(axis=-1)
    np.fill_diagonal(d, np.inf)  # the point itself is no neighbour
    eps = np.sort(d, axis=1)[:, k - 1]
    dups = np.where(eps == 0.0, (d == 0.0).sum(axis=1), 0)
    return eps, dups


def _points(kind: str, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.normal(size=n)
    y = 0.8 * x + 0.6 * rng.normal(size=n)
    if kind == "ties":  # a coarse lattice: many tied distances, some copies
        x, y = np.round(x * 3) / 3, np.round(y * 3) / 3
    elif kind == "atoms":  # few values: most points have >= k exact copies
        x, y = rng.integers(0, 3, size=n) * 1.0, rng.integers(0, 2, size=n) * 1.0
    elif kind == "equal":  # every point the same (signed zeros included)
        x, y = np.where(rng.random(n) < 0.5, 0.0, -0.0), np.full(n, 2.5)
    elif kind == "x constant":  # one column without spread: one cell along it
        x = np.full(n, -1.0)
    elif kind == "outliers":  # a huge range: almost every point in one cell
        x[:2] = [1e300, -1e300]
        y[-1] = 1e308
    elif kind == "cauchy":  # heavy tails
        x, y = rng.standard_cauchy(size=n), rng.standard_cauchy(size=n)
    elif kind == "line":  # all points on the diagonal
        y = x.copy()
    elif kind == "clusters":  # tight clusters far apart
        c = rng.integers(0, 4, size=n) * 1000.0
        x, y = x * 1e-3 + c, y * 1e-3 - c
    return np.ascontiguousarray(np.column_stack((x, y)))


KINDS = ["normal", "ties", "atoms", "equal", "x constant", "outliers", "cauchy", "line", "clusters"]


def _plane_eps(Z: np.ndarray, k: int, threads: int = 1):
    """eps and dups from the plane itself (not the fallback), serial or chunked."""
    n = Z.shape[0]
    plane = K.build_plane(Z)
    eps, dups = np.empty(n), np.empty(n, np.int64)
    if threads == 1:
        K._plane_range(plane, k, 0, n, eps, dups)
    else:
        K._plane_par(plane, k, K.chunk_bounds(n, 8 * threads), eps, dups)
    return eps, dups


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("k", [1, 3, 4, 5, 8])
def test_plane_equals_brute_force(kind, k):
    for n in (k + 1, k + 2, 30, 700):
        Z = _points(kind, n, seed=n + k)
        ref_eps, ref_dups = brute_eps(Z, k)
        # the plane's own search, even where joint_eps would not use it
        eps, dups = _plane_eps(Z, k)
        np.testing.assert_array_equal(eps, ref_eps)
        np.testing.assert_array_equal(dups, ref_dups)
        # and the driver, which may fall back to joint_knn (tree or 3-D grid)
        for threads in (1, 2):
            eps, dups = K.joint_eps(Z, k, 1, threads)
            np.testing.assert_array_equal(eps, ref_eps)
            np.testing.assert_array_equal(dups, ref_dups)


def test_plane_parallel_chunks_equal_serial():
    Z = _points("normal", 5000, seed=3)
    for k in (2, 4, 6):
        a = _plane_eps(Z, k)
        b = _plane_eps(Z, k, threads=3)
        for u, v in zip(a, b, strict=True):
            np.testing.assert_array_equal(u, v)


@pytest.mark.parametrize("kind", ["normal", "ties", "cauchy", "line", "clusters"])
def test_plane_equals_the_tree_at_larger_n(kind):
    # the k-d tree's k-th distance (checked against brute force in test_ksg.py)
    Z = _points(kind, 20000, seed=11)
    for k in (1, 4, 7):
        eps, _, _, dups = K.joint_knn(Z, k, 1, 1)
        got = K.joint_eps(Z, k, 1, 1)
        np.testing.assert_array_equal(got[0], eps)
        np.testing.assert_array_equal(got[1], dups)


def test_plane_is_used_on_smooth_data_and_left_on_clustered():
    assert K.build_plane(_points("normal", 20000, 1))[8] <= K.GRID_MAX_OCCUPANCY
    assert K.build_plane(_points("equal", 200, 1))[8] > K.GRID_MAX_OCCUPANCY
    assert K.build_plane(_points("outliers", 2000, 1))[8] > K.GRID_MAX_OCCUPANCY


@settings(max_examples=40)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(6, 200),
    k=st.integers(1, 5),
    kind=st.sampled_from(KINDS),
)
def test_mi_through_the_plane_equals_brute_force(seed, n, k, kind):
    Z = _points(kind, n, seed % 1000)
    X, Y = Z[:, :1], Z[:, 1:]
    est = KSGEstimator(standardise=False, k=k, algorithm=1, base="e")
    got = _quiet(est.mutual_information, X, Y)
    assert got == pytest.approx(brute_ksg(X, Y, k, 1), abs=1e-10)


# -- the bucket sort of one-column marginals ----------------------------------------
@pytest.mark.parametrize(
    "kind", ["normal", "ties", "signed zeros", "cauchy", "clusters", "outliers"]
)
def test_bucket_sort_equals_a_sort_and_the_value_index(kind):
    rng = np.random.default_rng(7)
    for n in (1, 2, 3, 40, 3000):
        x = rng.normal(size=n)
        if kind == "ties":
            x = np.round(x * 2) / 2
        elif kind == "signed zeros":
            x = np.where(rng.random(n) < 0.5, 0.0, -0.0)
        elif kind == "cauchy":
            x = rng.standard_cauchy(size=n)
        elif kind == "clusters":  # crowded buckets: the argsort branch
            x = x * 1e-9 + rng.integers(0, 3, size=n) * 1e3
        elif kind == "outliers" and n > 2:
            x[:2] = [1e308, -1e308]  # the span overflows: one bucket
        X = np.ascontiguousarray(x[:, None])
        order, xs, (tab, lo, inv) = K._bucket_sorted(X, 0)
        np.testing.assert_array_equal(xs, np.sort(x))
        np.testing.assert_array_equal(x[order], xs)
        assert sorted(order.tolist()) == list(range(n))
        ref_tab, ref_lo, ref_inv = K.value_index(xs)
        np.testing.assert_array_equal(tab, ref_tab)
        assert (lo, inv) == (ref_lo, ref_inv)
        # and the counts it feeds equal a brute-force count
        with np.errstate(over="ignore"):
            scale = np.std(x)
        r = np.abs(rng.normal(size=n)) * (scale if np.isfinite(scale) else 1.0)
        for strict in (True, False):
            got = K.marginal_counts(X, r, strict, 1)
            with np.errstate(over="ignore"):  # 1e308 - -1e308 is inf, as in the kernel
                d = np.abs(x[:, None] - x[None, :])
            # a zero radius always counts with <= (exact copies)
            closed = (not strict) | (r[:, None] == 0.0)
            inside = (d < r[:, None]) | (closed & (d == r[:, None]))
            np.testing.assert_array_equal(got, inside.sum(1) - 1)
