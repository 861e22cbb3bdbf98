"""The "ksg" Theiler window (dynamic correlation exclusion) and the grid search.

References are plain numpy O(N^2) evaluations written here: for row i the
rows j with |i - j| <= w (of the same trial, when trial ids are given) are
removed from the neighbour ordering and from every count, psi(N) keeps the
full N (JIDT's convention). The grid search is checked against the k-d tree
on the same points (the tree itself is checked against brute force in
tests/test_ksg.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import digamma

from infomotiv.estimators import _ksg_kernels as K
from infomotiv.estimators.base import _surrogate_orders
from infomotiv.estimators.ksg import KSGEstimator

from .test_ksg import _cheb, _quiet, _sample


# -- brute-force references -------------------------------------------------------
def window_mask(n: int, w: int, trial: np.ndarray | None = None) -> np.ndarray:
    """ex[i, j]: row j is in row i's Theiler window (i itself included)."""
    idx = np.arange(n)
    ex = np.abs(idx[:, None] - idx[None, :]) <= w
    if trial is not None:
        ex &= trial[:, None] == trial[None, :]
    return ex


def _neighbours(d: np.ndarray, keep: np.ndarray, k: int) -> np.ndarray:
    """The first k allowed rows in the order (distance, row)."""
    order = np.lexsort((np.arange(len(d)), d))
    return order[keep[order]][:k]


def brute_ksg_terms(X, Y, k, algorithm, w, trial=None) -> np.ndarray:
    X = X.reshape(len(X), -1)
    Y = Y.reshape(len(Y), -1)
    n = len(X)
    dz, dx, dy = _cheb(np.hstack((X, Y))), _cheb(X), _cheb(Y)
    ex = window_mask(n, w, trial)
    terms = np.empty(n)
    for i in range(n):
        keep = ~ex[i]
        nb = _neighbours(dz[i], keep, k)
        eps = dz[i, nb[-1]]
        if eps == 0.0:
            mz, mx, my = (np.sum(keep & (d[i] == 0)) for d in (dz, dx, dy))
            terms[i] = digamma(mz) - digamma(mx + 1) - digamma(my + 1)
        elif algorithm == 1:
            nx, ny = (np.sum(keep & (d[i] < eps)) for d in (dx, dy))
            terms[i] = digamma(k) - digamma(nx + 1) - digamma(ny + 1)
        else:
            ex_, ey_ = dx[i, nb].max(), dy[i, nb].max()
            nx = np.sum(keep & (dx[i] <= ex_))
            ny = np.sum(keep & (dy[i] <= ey_))
            terms[i] = digamma(k) - 1.0 / k - digamma(nx) - digamma(ny)
    return digamma(n) + terms


def brute_kl_terms(X, k, w, trial=None) -> np.ndarray:
    X = X.reshape(len(X), -1)
    n, d = X.shape
    D = _cheb(X)
    ex = window_mask(n, w, trial)
    terms = np.empty(n)
    for i in range(n):
        row = np.sort(D[i][~ex[i]])
        m = int(np.sum(row == 0))
        ki = k if m < k else m + 1
        terms[i] = d * np.log(2 * row[ki - 1]) - digamma(ki)
    return digamma(n) + terms


def brute_cmi_terms(X, Y, Z, k, w, trial=None) -> np.ndarray:
    X, Y, Z = (A.reshape(len(A), -1) for A in (X, Y, Z))
    n = len(X)
    dw = _cheb(np.hstack((X, Y, Z)))
    dxz, dyz, dz = _cheb(np.hstack((X, Z))), _cheb(np.hstack((Y, Z))), _cheb(Z)
    ex = window_mask(n, w, trial)
    terms = np.empty(n)
    for i in range(n):
        keep = ~ex[i]
        eps = dw[i, _neighbours(dw[i], keep, k)[-1]]
        if eps > 0:
            lead = digamma(k)
            nxz, nyz, nz = (np.sum(keep & (d[i] < eps)) for d in (dxz, dyz, dz))
        else:
            nxz, nyz, nz, nw = (np.sum(keep & (d[i] == 0)) for d in (dxz, dyz, dz, dw))
            lead = digamma(nw)
        terms[i] = lead - digamma(nxz + 1) - digamma(nyz + 1) + digamma(nz + 1)
    return terms


def _est(**kw) -> KSGEstimator:
    return KSGEstimator(standardise=False, base="e", **kw)


# -- the window against brute force ------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 2),
    n=st.integers(12, 160),
    dx=st.integers(1, 2),
    k=st.integers(1, 5),
    w=st.integers(0, 6),
    algorithm=st.sampled_from([1, 2]),
    kind=st.sampled_from(["continuous", "continuous", "ties", "atoms"]),
)
def test_mi_with_window_equals_brute_force(seed, n, dx, k, w, algorithm, kind):
    n = max(n, 2 * w + k + 2)  # every row keeps at least k candidates
    X = _sample(seed, n, dx, kind)
    Y = 0.7 * X[:, :1] + _sample(seed + 1, n, 1, kind)
    if kind == "atoms":
        Y = np.round(Y)
    est = _est(k=k, algorithm=algorithm, theiler=w)
    got = _quiet(est.local_mutual_information, X, Y)
    np.testing.assert_allclose(got, brute_ksg_terms(X, Y, k, algorithm, w), atol=1e-10)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(12, 160),
    d=st.integers(1, 3),
    k=st.integers(1, 5),
    w=st.integers(0, 6),
    kind=st.sampled_from(["continuous", "ties"]),
)
def test_entropy_with_window_equals_brute_force(seed, n, d, k, w, kind):
    n = max(n, 2 * w + k + 2)
    X = _sample(seed, n, d, kind)
    if kind == "ties":  # keep a distinct value outside every window
        X[0] = 10.0
        X[-1] = -10.0
    got = _quiet(_est(k=k, theiler=w).local_entropy, X)
    np.testing.assert_allclose(got, brute_kl_terms(X, k, w), atol=1e-10)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 3),
    n=st.integers(12, 140),
    k=st.integers(1, 5),
    w=st.integers(0, 6),
    kind=st.sampled_from(["continuous", "ties", "atoms"]),
)
def test_cmi_with_window_equals_brute_force(seed, n, k, w, kind):
    n = max(n, 2 * w + k + 2)
    Z = _sample(seed, n, 1, kind)
    X = _sample(seed + 1, n, 1, kind) + Z
    Y = _sample(seed + 2, n, 2, kind) + 0.5 * X - Z
    est = _est(k=k, theiler=w)
    got = _quiet(est.local_conditional_mutual_information, X, Y, Z)
    np.testing.assert_allclose(got, brute_cmi_terms(X, Y, Z, k, w), atol=1e-10)


@pytest.mark.parametrize("algorithm", [1, 2])
def test_pi_and_te_windows_are_on_time_steps(algorithm):
    rng = np.random.default_rng(4)
    s = np.cumsum(rng.normal(size=(260, 1)), axis=0)  # strongly autocorrelated
    w = 5
    est = _est(k=3, algorithm=algorithm, theiler=w)
    got = est.predictive_information(s, lag=2)
    want = brute_ksg_terms(s[:-2], s[2:], 3, algorithm, w).mean()
    assert got == pytest.approx(want, abs=1e-10)
    # the window changes the estimate on autocorrelated data (a real exclusion)
    assert abs(got - _est(k=3, algorithm=algorithm).predictive_information(s, lag=2)) > 1e-3
    src = rng.normal(size=240)
    tgt = np.r_[0.0, 0.8 * src[:-1]] + 0.3 * np.cumsum(rng.normal(size=240))
    te = _est(k=3, theiler=w).transfer_entropy(src, tgt, k=2, l=1)
    fut, source, past = _est(k=3)._te_xyz(src.reshape(-1, 1), tgt.reshape(-1, 1), 2, 1, 1)
    assert te == pytest.approx(brute_cmi_terms(fut, source, past, 3, w).mean(), abs=1e-10)


def test_window_with_trial_ids_excludes_within_trials_only():
    rng = np.random.default_rng(8)
    X = np.cumsum(rng.normal(size=(150, 1)), axis=0)
    Y = X + rng.normal(size=(150, 1))
    trial = np.repeat([0, 1, 2], [40, 70, 40])
    est = _est(k=3, theiler=4)
    parts = _quiet(est._ksg_parts, X, Y, trial)
    got = K.ksg_local(*parts)
    np.testing.assert_allclose(got, brute_ksg_terms(X, Y, 3, 1, 4, trial), atol=1e-10)
    # rows of other trials are never excluded: this differs from one long series
    assert not np.allclose(got, brute_ksg_terms(X, Y, 3, 1, 4))
    cmi = K.cmi_local(*est._cmi_parts(X, Y, X[::-1].copy(), "x", trial))
    np.testing.assert_allclose(cmi, brute_cmi_terms(X, Y, X[::-1], 3, 4, trial), atol=1e-10)
    logr, kk = K.kl_terms(X, 3, 1, w=4, trial=trial)
    np.testing.assert_allclose(
        K.kl_local(logr, kk, 1.0), brute_kl_terms(X, 3, 4, trial), atol=1e-10
    )


def test_window_zero_is_the_plain_estimator_bit_for_bit():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(400, 1))
    Y = np.round(X + rng.normal(size=(400, 1)), 1)
    for algorithm in (1, 2):
        a = _quiet(KSGEstimator(algorithm=algorithm).mutual_information, X, Y)
        b = _quiet(KSGEstimator(algorithm=algorithm, theiler=0).mutual_information, X, Y)
        assert a == b


def test_surrogates_keep_the_window():
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.normal(size=120))
    y = x + rng.normal(size=120)
    res = _est(k=3, theiler=3).significance("mi", x, y, n=6, seed=5)
    perms = _surrogate_orders(120, 6, "permutation", None, 5)
    brute = [brute_ksg_terms(x, y[p], 3, 1, 3).mean() for p in perms]
    np.testing.assert_allclose(res.null, brute, atol=1e-10)


def test_window_errors():
    with pytest.raises(ValueError, match="theiler"):
        KSGEstimator(theiler=-1)
    with pytest.raises(TypeError):
        KSGEstimator(theiler=1.5)
    x = np.arange(20.0)
    with pytest.raises(ValueError, match="theiler=8 leaves fewer than k=4"):
        KSGEstimator(theiler=8).mutual_information(x, x**2)
    est = _est(k=2, theiler=1)
    with pytest.raises(ValueError, match="consecutive"):
        est._ksg_parts(x[:, None], x[:, None], np.array([0, 1] * 10))
    with pytest.raises(ValueError, match="shape"):
        est._ksg_parts(x[:, None], x[:, None], np.zeros(5, int))


# -- grid search == k-d tree ----------------------------------------------------------
@pytest.mark.parametrize("kind", ["normal", "cauchy", "ties", "line", "clustered"])
@pytest.mark.parametrize("d", [1, 2, 3])
def test_grid_neighbours_equal_the_tree(kind, d):
    rng = np.random.default_rng(d)
    n = 6000
    if kind == "normal":
        P = rng.normal(size=(n, d))
    elif kind == "cauchy":  # heavy tails: a sparse bounding box
        P = rng.standard_cauchy(size=(n, d))
    elif kind == "ties":
        P = np.round(rng.normal(size=(n, d)) * 4) / 4
    elif kind == "line":  # all points on one diagonal
        P = np.repeat(rng.normal(size=(n, 1)), d, axis=1)
    else:  # tight clusters far apart
        P = rng.normal(size=(n, d)) * 1e-3 + rng.integers(0, 5, size=(n, 1)) * 100.0
    P = np.ascontiguousarray(P)
    tr = K._NO_TRIALS
    for w in (0, 3):
        out_t = [np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64)]
        K._joint_range(K.build_tree(P), 4, max(1, d - 1), 0, n, *out_t, P, w, tr)
        grid = K.build_grid(P)
        out_g = [np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64)]
        K._grid_joint_range(grid, 4, max(1, d - 1), d - max(1, d - 1), 0, n, *out_g, w, tr)
        for a, b in zip(out_t, out_g, strict=True):
            np.testing.assert_array_equal(a, b)


def test_radix_sort_orders_signed_zeros_and_infinities():
    v = np.array([0.0, -0.0, np.inf, -np.inf, 1e-310, -1e-310, 3.0, -3.0, 2.5, 2.5])
    order = K._argsort_float(v)
    assert np.all(np.diff(v[order]) >= 0)
    assert sorted(order) == list(range(len(v)))


# -- the window with trials (the public API): time distance inside a trial only -----
def test_window_of_pooled_trials_stays_inside_each_trial():
    rng = np.random.default_rng(21)
    lens = [40, 70, 40]
    xs = [rng.normal(size=(n, 1)) for n in lens]
    ys = [0.6 * x + rng.normal(size=x.shape) for x in xs]
    trial = np.repeat(np.arange(3), lens)
    X, Y = np.concatenate(xs), np.concatenate(ys)
    est = _est(k=3, theiler=4)
    local = _quiet(est.local_mutual_information, xs, ys)
    np.testing.assert_allclose(np.concatenate(local), brute_ksg_terms(X, Y, 3, 1, 4, trial),
                               atol=1e-10)  # fmt: skip
    mi = _quiet(est.mutual_information, xs, ys)
    assert mi == pytest.approx(brute_ksg_terms(X, Y, 3, 1, 4, trial).mean(), abs=1e-10)
    # one long series excludes rows across the boundaries: another number
    assert _quiet(est.mutual_information, X, Y) != pytest.approx(mi, abs=1e-12)
    h = _quiet(est.entropy, xs)
    assert h == pytest.approx(brute_kl_terms(X, 3, 4, trial).mean(), abs=1e-10)
    # lagged pairs (PI) of trials: pairs formed inside each trial, windows on their rows
    pi = _quiet(est.predictive_information, xs)
    past = np.concatenate([x[:-1] for x in xs])
    fut = np.concatenate([x[1:] for x in xs])
    pair_trial = np.repeat(np.arange(3), [n - 1 for n in lens])
    ref = brute_ksg_terms(past, fut, 3, 1, 4, pair_trial).mean()
    assert pi == pytest.approx(ref, abs=1e-10)
    with pytest.raises(NotImplementedError, match="theiler > 0 is not supported"):
        est.significance("mi", xs, ys, n=20)
