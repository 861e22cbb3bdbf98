"""The "ksg" estimator: brute-force exactness, Gaussian accuracy, conventions, errors."""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.special import digamma

from infomotiv import estimators
from infomotiv.estimators.ksg import KSGEstimator


# -- brute-force O(N^2) references of the documented formulas -----------------------
def _cheb(A: np.ndarray) -> np.ndarray:
    return np.abs(A[:, None, :] - A[None, :, :]).max(axis=-1)


def brute_ksg(X: np.ndarray, Y: np.ndarray, k: int, algorithm: int) -> float:
    """KSG algorithm 1 / 2 in nats, neighbours ordered by (distance, index),
    atoms (zero k-th distance) by Gao et al.'s rule, as documented."""
    return float(np.mean(brute_ksg_terms(X, Y, k, algorithm)))


def brute_ksg_terms(X: np.ndarray, Y: np.ndarray, k: int, algorithm: int) -> np.ndarray:
    """The per-point terms psi(N) + ... of brute_ksg."""
    X = X.reshape(len(X), -1)
    Y = Y.reshape(len(Y), -1)
    n = len(X)
    dz, dx, dy = _cheb(np.hstack((X, Y))), _cheb(X), _cheb(Y)
    idx = np.arange(n)
    terms = np.empty(n)
    for i in range(n):
        other = idx != i
        order = np.lexsort((idx, dz[i]))
        nb = order[order != i][:k]
        eps = dz[i, nb[-1]]
        if eps == 0.0:
            mz = np.sum(other & (dz[i] == 0))
            mx = np.sum(other & (dx[i] == 0))
            my = np.sum(other & (dy[i] == 0))
            terms[i] = digamma(mz) - digamma(mx + 1) - digamma(my + 1)
        elif algorithm == 1:
            nx = np.sum(other & (dx[i] < eps))
            ny = np.sum(other & (dy[i] < eps))
            terms[i] = digamma(k) - digamma(nx + 1) - digamma(ny + 1)
        else:
            ex, ey = dx[i, nb].max(), dy[i, nb].max()
            nx = np.sum(other & (dx[i] <= ex))
            ny = np.sum(other & (dy[i] <= ey))
            terms[i] = digamma(k) - 1.0 / k - digamma(nx) - digamma(ny)
    return digamma(n) + terms


def brute_kl(X: np.ndarray, k: int) -> float:
    """Kozachenko-Leonenko H in nats, max-norm; the order raised past duplicates."""
    return float(np.mean(brute_kl_terms(X, k)))


def brute_kl_terms(X: np.ndarray, k: int) -> np.ndarray:
    X = X.reshape(len(X), -1)
    n, d = X.shape
    D = _cheb(X)
    terms = np.empty(n)
    for i in range(n):
        row = np.sort(np.delete(D[i], i))
        m = int(np.sum(row == 0))
        ki = k if m < k else m + 1
        terms[i] = d * np.log(2 * row[ki - 1]) - digamma(ki)
    return digamma(n) + terms


def _sample(seed: int, n: int, d: int, kind: str) -> np.ndarray:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, d))
    if kind == "ties":  # coarse grid: many tied distances, some exact duplicates
        A = np.round(A * 3) / 3
    elif kind == "atoms":  # few values: most points have >= k copies
        A = rng.integers(0, 3, size=(n, d)).astype(float)
    return A


def _quiet(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return fn(*args, **kw)


# -- exactness --------------------------------------------------------------------
@settings(max_examples=40)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(8, 220),
    dx=st.integers(1, 3),
    dy=st.integers(1, 3),
    k=st.integers(1, 6),
    algorithm=st.sampled_from([1, 2]),
    kind=st.sampled_from(["continuous", "continuous", "ties", "atoms"]),
)
def test_mi_equals_brute_force(seed, n, dx, dy, k, algorithm, kind):
    X = _sample(seed, n, dx, kind)
    Y = 0.7 * X[:, :1] + _sample(seed + 1, n, dy, kind)
    if kind == "atoms":
        Y = np.round(Y)
    est = KSGEstimator(standardise=False, k=k, algorithm=algorithm, base="e")
    got = _quiet(est.mutual_information, X, Y)
    assert got == pytest.approx(brute_ksg(X, Y, k, algorithm), abs=1e-10)


def test_mi_equals_brute_force_at_500_points():
    rng = np.random.default_rng(5)
    X = rng.normal(size=(500, 2))
    Y = X @ np.array([[1.0], [0.5]]) + rng.normal(size=(500, 1))
    for algorithm in (1, 2):
        est = KSGEstimator(standardise=False, k=4, algorithm=algorithm, base="e")
        assert est.mutual_information(X, Y) == pytest.approx(
            brute_ksg(X, Y, 4, algorithm), abs=1e-10
        )


@settings(max_examples=30)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(8, 250),
    d=st.integers(1, 3),
    k=st.integers(1, 6),
    kind=st.sampled_from(["continuous", "ties", "atoms"]),
)
def test_entropy_equals_brute_force(seed, n, d, k, kind):
    X = _sample(seed, n, d, kind)
    assume(not np.all(X == X[0]))
    got = _quiet(KSGEstimator(standardise=False, k=k, base="e").entropy, X)
    assert got == pytest.approx(brute_kl(X, k), abs=1e-10)


def test_pi_is_brute_force_on_lagged_pairs():
    rng = np.random.default_rng(3)
    s = np.cumsum(rng.normal(size=(300, 2)), axis=0)
    for lag in (1, 4):
        got = KSGEstimator(standardise=False, k=3, algorithm=2, base="e").predictive_information(
            s, lag=lag
        )
        assert got == pytest.approx(brute_ksg(s[:-lag], s[lag:], 3, 2), abs=1e-10)


@pytest.mark.parametrize("algorithm", [1, 2])
def test_block_pi_is_ksg_of_hand_built_blocks(algorithm):
    s = np.cumsum(np.random.default_rng(6).normal(size=(250, 2)), axis=0)
    # past = 2, future = 3, lag = 1: P_t = (s_t, s_t+1), F_t = (s_t+2, s_t+3, s_t+4)
    n = 250 - 1 - 2 - 3 + 2
    P = np.hstack([s[0:n], s[1 : n + 1]])
    F = np.hstack([s[2 : n + 2], s[3 : n + 3], s[4 : n + 4]])
    got = KSGEstimator(standardise=False, algorithm=algorithm, base="e").predictive_information(
        s, past=2, future=3
    )
    assert got == pytest.approx(brute_ksg(P, F, 4, algorithm), abs=1e-10)


def test_local_values_are_the_per_point_terms():
    rng = np.random.default_rng(9)
    X = rng.normal(size=(200, 2))
    Y = X[:, :1] + rng.normal(size=(200, 1))
    for algorithm in (1, 2):
        est = KSGEstimator(standardise=False, algorithm=algorithm, base="e")
        loc = est.local_mutual_information(X, Y)
        np.testing.assert_allclose(loc, brute_ksg_terms(X, Y, 4, algorithm), atol=1e-10)
        assert loc.mean() == pytest.approx(est.mutual_information(X, Y), abs=1e-12)
        s = np.cumsum(X, axis=0)
        lpi = est.local_predictive_information(s)
        assert lpi.shape == (199,)
        assert lpi.mean() == pytest.approx(est.predictive_information(s), abs=1e-12)
    est = KSGEstimator(standardise=False, k=3)
    lh = est.local_entropy(X)
    np.testing.assert_allclose(lh * math.log(2), brute_kl_terms(X, 3), atol=1e-10)
    assert lh.mean() == pytest.approx(est.entropy(X), abs=1e-12)


# -- accuracy against closed forms ----------------------------------------------------
def _gaussian(seed: int, dx: int, dy: int, n: int):
    """Samples of a Gaussian with a random, well-conditioned covariance."""
    rng = np.random.default_rng(seed)
    D = dx + dy
    A = rng.normal(size=(D, D))
    cov = A @ A.T / D + 0.3 * np.eye(D)
    Z = rng.multivariate_normal(np.zeros(D), cov, size=n, method="cholesky")
    return Z[:, :dx], Z[:, dx:], cov


@settings(max_examples=15)
@given(seed=st.integers(0, 2**32 - 1), dx=st.integers(1, 3), dy=st.integers(1, 3))
def test_mi_matches_gaussian_closed_form(seed, dx, dy):
    X, Y, cov = _gaussian(seed, dx, dy, 4000)
    ld = lambda m: np.linalg.slogdet(m)[1]  # noqa: E731
    exact = 0.5 * (ld(cov[:dx, :dx]) + ld(cov[dx:, dx:]) - ld(cov))
    for algorithm in (1, 2):
        got = KSGEstimator(
            standardise=False, k=4, algorithm=algorithm, base="e"
        ).mutual_information(X, Y)
        # KSG's bias at this N is a few hundredths of a nat, growing with I and
        # the dimension (Kraskov et al. 2004, Figs. 4-5); sampling sd ~ 0.01.
        # Over 250 random covariances the worst error was 0.76 of this bound.
        assert abs(got - exact) < 0.06 + 0.06 * exact, (algorithm, got, exact)


@settings(max_examples=15)
@given(rho=st.floats(-0.95, 0.95))
def test_bivariate_correlation(rho):
    rng = np.random.default_rng(11)
    x = rng.normal(size=3000)
    y = rho * x + math.sqrt(1 - rho * rho) * rng.normal(size=3000)
    exact_bits = -0.5 * math.log2(1 - rho * rho)
    got = estimators.get("ksg", standardise=False).mutual_information(x, y)
    assert abs(got - exact_bits) < 0.05 + 0.03 * exact_bits


@settings(max_examples=10)
@given(seed=st.integers(0, 2**32 - 1), d=st.integers(1, 3))
def test_entropy_matches_gaussian_closed_form(seed, d):
    X, _, cov = _gaussian(seed, d, 1, 4000)
    cov = cov[:d, :d]
    exact = 0.5 * (d * math.log(2 * math.pi * math.e) + np.linalg.slogdet(cov)[1])
    got = KSGEstimator(standardise=False, k=4, base="e").entropy(X)
    # KL's bias grows with d and with the anisotropy of the covariance (the
    # max-norm balls are axis-aligned); worst of 250 random cases: 0.68 of this
    assert abs(got - exact) < 0.06 * d, (got, exact)


def test_entropy_of_uniform():
    x = np.random.default_rng(2).uniform(0, 4, size=(5000, 2))
    # H = log(4^2) = 4 bits; boundary effects bias KL slightly up
    assert abs(KSGEstimator(standardise=False).entropy(x) - 4.0) < 0.1


# -- threads, noise and duplicates ---------------------------------------------------
@pytest.mark.parametrize("dx", [1, 2, 3])
def test_result_independent_of_thread_count(dx):
    rng = np.random.default_rng(dx)
    X = rng.normal(size=(3000, dx))
    Y = X[:, :1] + rng.normal(size=(3000, 2))
    for algorithm in (1, 2):
        one = KSGEstimator(standardise=False, algorithm=algorithm, n_jobs=1)
        two = KSGEstimator(standardise=False, algorithm=algorithm, n_jobs=2)
        every = KSGEstimator(standardise=False, algorithm=algorithm, n_jobs=-1)
        assert one.mutual_information(X, Y) == two.mutual_information(X, Y)
        assert one.mutual_information(X, Y) == every.mutual_information(X, Y)
        assert one.entropy(X) == two.entropy(X)


def test_duplicates_warn_and_stay_finite():
    x = np.repeat(np.arange(10.0), 8)
    y = np.repeat(np.arange(10.0) % 3, 8)
    est = KSGEstimator(standardise=False, base="e")
    with pytest.warns(UserWarning, match="exact duplicates"):
        mi = est.mutual_information(x, y)
    assert mi == pytest.approx(brute_ksg(x, y, 4, 1), abs=1e-10)
    with pytest.warns(UserWarning, match="exact duplicates"):
        h = est.entropy(x)
    assert math.isfinite(h)
    # constant data: no information, Gao et al.'s rule gives psi(N-1) - psi(N)
    c = np.zeros(50)
    with pytest.warns(UserWarning):
        assert est.mutual_information(c, c) == pytest.approx(-1 / 49, abs=1e-12)
    with pytest.raises(ValueError, match="identical"):
        _quiet(est.entropy, c)


def test_atoms_give_plug_in_information():
    # discrete X = Y with 4 equiprobable values: I = log 4 nats
    x = np.tile(np.arange(4.0), 500)
    got = _quiet(KSGEstimator(standardise=False, base="e").mutual_information, x, x)
    assert got == pytest.approx(math.log(4), abs=0.01)


def test_no_warning_on_continuous_data():
    x = np.random.default_rng(0).normal(size=(200, 2))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        KSGEstimator(standardise=False).mutual_information(x[:, 0], x[:, 1])
        KSGEstimator(standardise=False).entropy(x)


def test_noise_is_seeded_and_removes_ties():
    x = np.repeat(np.arange(20.0), 10)
    y = x % 7
    a = KSGEstimator(standardise=False, noise=1e-6, seed=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # jittered: no duplicates left
        v1 = a.mutual_information(x, y)
        h = a.entropy(x)
    assert math.isfinite(h)
    assert v1 == KSGEstimator(standardise=False, noise=1e-6, seed=1).mutual_information(x, y)
    assert v1 != KSGEstimator(standardise=False, noise=1e-6, seed=2).mutual_information(x, y)
    # tiny jitter on continuous data changes almost nothing
    rng = np.random.default_rng(4)
    u, w = rng.normal(size=(2, 500))
    plain = KSGEstimator(standardise=False).mutual_information(u, u + w)
    assert KSGEstimator(standardise=False, noise=1e-10).mutual_information(
        u, u + w
    ) == pytest.approx(plain, abs=1e-6)


def test_sample_order_does_not_matter():
    rng = np.random.default_rng(8)
    X = rng.normal(size=(400, 2))
    Y = X[:, ::-1] + rng.normal(size=(400, 2))
    perm = rng.permutation(400)
    est = KSGEstimator(standardise=False, base="e")
    assert est.mutual_information(X[perm], Y[perm]) == pytest.approx(
        est.mutual_information(X, Y), abs=1e-12
    )


# -- parameters and errors ------------------------------------------------------------
def test_registered_and_params():
    est = estimators.get("ksg", k=3, algorithm=2)
    assert isinstance(est, KSGEstimator) and est.discrete is False
    assert est.get_params() == {
        "k": 3,
        "algorithm": 2,
        "base": 2,
        "noise": 0.0,
        "seed": 0,
        "n_jobs": 1,
        "standardise": True,
        "theiler": 0,
    }


@pytest.mark.parametrize(
    "params, exc, word",
    [
        ({"k": 0}, ValueError, "k"),
        ({"k": 2.5}, TypeError, "k"),
        ({"algorithm": 3}, ValueError, "algorithm"),
        ({"noise": -0.1}, ValueError, "noise"),
        ({"noise": "a"}, TypeError, "noise"),
        ({"seed": -1}, ValueError, "seed"),
        ({"n_jobs": 0}, ValueError, "n_jobs"),
        ({"n_jobs": 1.0}, TypeError, "n_jobs"),
        ({"base": 1}, ValueError, "base"),
    ],
)
def test_bad_params(params, exc, word):
    with pytest.raises(exc, match=word):
        KSGEstimator(**params)


def test_too_few_samples_for_k():
    est = KSGEstimator(standardise=False, k=4)
    with pytest.raises(ValueError, match="k=4 needs at least 5 samples"):
        est.mutual_information(np.arange(4.0), np.arange(4.0))
    with pytest.raises(ValueError, match="k=4"):
        est.entropy(np.arange(3.0))


@pytest.mark.parametrize("k", [1, 4])
def test_smallest_sample_for_k(k):
    rng = np.random.default_rng(k)
    X, Y = rng.normal(size=(2, k + 1, 2))
    for algorithm in (1, 2):
        got = KSGEstimator(
            standardise=False, k=k, algorithm=algorithm, base="e"
        ).mutual_information(X, Y)
        assert got == pytest.approx(brute_ksg(X, Y, k, algorithm), abs=1e-10)
    assert KSGEstimator(standardise=False, k=k, base="e").entropy(X) == pytest.approx(
        brute_kl(X, k), abs=1e-10
    )


def test_many_duplicates_stay_fast():
    # exact copies are skipped as a block: a search over all of them would be
    # O(N^2), minutes at this N
    x = np.random.default_rng(0).integers(0, 2, size=(100_000, 2)).astype(float)
    est = KSGEstimator(standardise=False, base="e")
    t = time.perf_counter()
    h = _quiet(est.entropy, x)
    mi = _quiet(est.mutual_information, x[:, 0], x[:, 1])
    assert time.perf_counter() - t < 10.0
    assert h == pytest.approx(_kl_of_unit_lattice_atoms(x), abs=1e-9)
    assert abs(mi) < 1e-3


def _kl_of_unit_lattice_atoms(x: np.ndarray) -> float:
    """KL with raised orders on 4 equally spaced atoms: every r_i = 1."""
    n, d = x.shape
    _, inverse, counts = np.unique(x, axis=0, return_inverse=True, return_counts=True)
    ks = counts[inverse.ravel()]
    return float(digamma(n) - digamma(ks).mean() + d * np.log(2.0))
