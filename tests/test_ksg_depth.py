"""KSG depth: Frenzel-Pompe conditional MI, transfer entropy, local values, significance."""

from __future__ import annotations

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import digamma

from infomotiv.estimators.base import _surrogate_orders
from infomotiv.estimators.ksg import KSGEstimator

from .reference_ar import ar_transfer_entropy, coupled_ar
from .test_ksg import _cheb, _quiet, _sample, brute_ksg


# -- brute-force O(N^2) reference of the documented formula ---------------------------
def brute_cmi_terms(X, Y, Z, k: int) -> np.ndarray:
    """Per-point Frenzel-Pompe terms in nats: eps_i = k-th distance in the joint
    max-norm space (ordered by distance, then row), counts strictly within eps_i
    in the (x, z), (y, z) and z spaces; an atom (eps_i = 0) uses psi(#copies)
    for psi(k) and counts copies (distance 0) instead."""
    X, Y, Z = (A.reshape(len(A), -1) for A in (X, Y, Z))
    n = len(X)
    dw = _cheb(np.hstack((X, Y, Z)))
    dxz, dyz, dz = _cheb(np.hstack((X, Z))), _cheb(np.hstack((Y, Z))), _cheb(Z)
    idx = np.arange(n)
    terms = np.empty(n)
    for i in range(n):
        other = idx != i
        order = np.lexsort((idx, dw[i]))
        eps = dw[i, order[order != i][k - 1]]
        # an atom counts its exact copies; otherwise points strictly within eps
        lead, r, strict = (digamma(k), eps, True) if eps > 0 else (None, 0.0, False)
        nxz, nyz, nz, nw = (
            np.sum(other & ((d[i] < r) if strict else (d[i] == r))) for d in (dxz, dyz, dz, dw)
        )
        lead = digamma(nw) if lead is None else lead
        terms[i] = lead - digamma(nxz + 1) - digamma(nyz + 1) + digamma(nz + 1)
    return terms


def _xyz(seed: int, n: int, dx: int, dy: int, dz: int, kind: str):
    Z = _sample(seed, n, dz, kind)
    X = _sample(seed + 1, n, dx, kind) + Z[:, :1]
    Y = _sample(seed + 2, n, dy, kind) + 0.5 * X[:, :1] - Z[:, :1]
    if kind == "atoms":
        X, Y = np.round(X), np.round(Y)
    return X, Y, Z


# -- exactness ----------------------------------------------------------------------
@settings(max_examples=40)
@given(
    seed=st.integers(0, 2**32 - 4),
    n=st.integers(8, 160),
    dx=st.integers(1, 3),
    dy=st.integers(1, 2),
    dz=st.integers(1, 3),
    k=st.integers(1, 6),
    kind=st.sampled_from(["continuous", "continuous", "ties", "atoms"]),
)
def test_cmi_equals_brute_force(seed, n, dx, dy, dz, k, kind):
    X, Y, Z = _xyz(seed, n, dx, dy, dz, kind)
    est = KSGEstimator(standardise=False, k=k, base="e")
    ref = brute_cmi_terms(X, Y, Z, k)
    assert _quiet(est.conditional_mutual_information, X, Y, Z) == pytest.approx(
        ref.mean(), abs=1e-10
    )
    local = _quiet(est.local_conditional_mutual_information, X, Y, Z)
    np.testing.assert_allclose(local, ref, atol=1e-10)


@pytest.mark.parametrize("dims", [(1, 1, 1), (2, 1, 3), (3, 2, 2)])
def test_cmi_equals_brute_force_at_500_points(dims):
    X, Y, Z = _xyz(11, 500, *dims, "continuous")
    ref = brute_cmi_terms(X, Y, Z, 4)
    for n_jobs in (1, 2):
        est = KSGEstimator(standardise=False, k=4, base="e", n_jobs=n_jobs)
        assert est.conditional_mutual_information(X, Y, Z) == pytest.approx(ref.mean(), abs=1e-10)


@settings(max_examples=15)
@given(seed=st.integers(0, 2**32 - 4), n=st.integers(10, 300), k=st.integers(1, 5))
def test_cmi_is_symmetric_and_ignores_sample_order(seed, n, k):
    X, Y, Z = _xyz(seed, n, 2, 1, 1, "continuous")
    est = KSGEstimator(standardise=False, k=k, base="e")
    ref = est.conditional_mutual_information(X, Y, Z)
    assert est.conditional_mutual_information(Y, X, Z) == pytest.approx(ref, abs=1e-12)
    p = np.random.default_rng(seed).permutation(n)
    assert est.conditional_mutual_information(X[p], Y[p], Z[p]) == pytest.approx(ref, abs=1e-12)


def test_local_values_average_to_the_estimates():
    X, Y, Z = _xyz(3, 400, 2, 1, 1, "continuous")
    est = KSGEstimator(standardise=False, k=3)
    loc = est.local_conditional_mutual_information(X, Y, Z)
    assert loc.shape == (400,)
    assert loc.mean() == pytest.approx(est.conditional_mutual_information(X, Y, Z), abs=1e-12)
    src, tgt = coupled_ar(400, 0.5, 0.6, 0.4, seed=4)
    lte = est.local_transfer_entropy(src, tgt, k=2, l=2, lag=1)
    assert lte.shape == (400 - 2,)
    assert lte.mean() == pytest.approx(est.transfer_entropy(src, tgt, k=2, l=2), abs=1e-12)


def test_algorithm_2_uses_the_frenzel_pompe_form():
    X, Y, Z = _xyz(5, 300, 1, 2, 1, "continuous")
    one = KSGEstimator(standardise=False, algorithm=1).conditional_mutual_information(X, Y, Z)
    two = KSGEstimator(standardise=False, algorithm=2).conditional_mutual_information(X, Y, Z)
    assert two == one


@pytest.mark.parametrize("k, l, lag", [(1, 1, 1), (2, 3, 1), (3, 1, 2), (1, 2, 4)])
def test_te_is_cmi_of_hand_built_embedding(k, l, lag):
    rng = np.random.default_rng(k * 100 + l * 10 + lag)
    T = 300
    src = rng.normal(size=(T, 2))
    tgt = np.cumsum(rng.normal(size=T)) * 0.1
    t0 = max(k - 1, lag + l - 2)
    ts = np.arange(t0, T - 1)
    fut = tgt[ts + 1]
    past = np.column_stack([tgt[ts - k + 1 + j] for j in range(k)])
    source = np.hstack([src[ts + 2 - lag - l + j] for j in range(l)])
    got = KSGEstimator(standardise=False, k=3, base="e").transfer_entropy(
        src, tgt, k=k, l=l, lag=lag
    )
    assert got == pytest.approx(brute_cmi_terms(fut, source, past, 3).mean(), abs=1e-10)


def test_noise_jitters_each_series_once():
    """With noise, TE is Frenzel-Pompe on the embedding of the jittered series
    (the same noisy value in the future and in the history)."""
    rng = np.random.default_rng(12)
    src = np.round(rng.normal(size=300) * 2)
    tgt = np.round(np.r_[0.0, src[:-1]] + rng.normal(size=300))
    est = KSGEstimator(standardise=False, k=3, noise=1e-3, seed=4, base="e")
    js, jt = est._jitter(src[:, None], 1), est._jitter(tgt[:, None], 0)
    ref = brute_cmi_terms(jt[1:], js[:-1], jt[:-1], 3).mean()
    assert est.transfer_entropy(src, tgt) == pytest.approx(ref, abs=1e-10)
    assert np.isfinite(ref)


# -- accuracy against closed forms --------------------------------------------------
#: absolute tolerances (nats), sized from sweeps of the cases below (see comments)
TOL_CMI = 0.04
#: 15 AR runs at T = 20000: max |TE error| 0.014, max |TE| uncoupled 0.010
TOL_TE = 0.025


def _logdet(m: np.ndarray) -> float:
    return float(np.linalg.slogdet(m)[1])


def gaussian_cmi(cov: np.ndarray, ix, iy, iz) -> float:
    """I(X;Y|Z) of a Gaussian: 1/2 log(|S_xz| |S_yz| / (|S_xyz| |S_z|))."""
    sub = lambda idx: cov[np.ix_(idx, idx)]  # noqa: E731
    xz, yz, xyz = ix + iz, iy + iz, ix + iy + iz
    return 0.5 * (_logdet(sub(xz)) + _logdet(sub(yz)) - _logdet(sub(xyz)) - _logdet(sub(iz)))


@settings(max_examples=12)
@given(
    seed=st.integers(0, 2**32 - 1),
    dx=st.integers(1, 2),
    dy=st.integers(1, 2),
    dz=st.integers(1, 2),
)
def test_cmi_matches_gaussian_closed_form(seed, dx, dy, dz):
    rng = np.random.default_rng(seed)
    D = dx + dy + dz
    A = rng.normal(size=(D, D))
    cov = A @ A.T / D + 0.3 * np.eye(D)
    W = rng.multivariate_normal(np.zeros(D), cov, size=4000, method="cholesky")
    ix, iy, iz = list(range(dx)), list(range(dx, dx + dy)), list(range(dx + dy, D))
    exact = gaussian_cmi(cov, ix, iy, iz)
    got = KSGEstimator(standardise=False, k=4, base="e").conditional_mutual_information(
        W[:, ix], W[:, iy], W[:, iz]
    )
    # Bias of Frenzel-Pompe at N = 4000, k = 4 grows with the dimension and the
    # information; sampling sd ~ 0.01-0.02 nats. A 120-case sweep of this
    # distribution had max |error| 0.043 nats and max |error| - 0.1 I < 0.025.
    assert abs(got - exact) < TOL_CMI + 0.1 * exact


@pytest.mark.parametrize("a, b, c", [(0.5, 0.6, 0.4), (0.3, 0.8, 0.8), (-0.4, 0.2, 0.6)])
def test_te_of_coupled_ar_processes(a, b, c):
    src, tgt = coupled_ar(20000, a, b, c, seed=int(10 * (a + b + c)) % 97)
    est = KSGEstimator(standardise=False, k=4, base="e")
    exact = ar_transfer_entropy(a, b, c)
    assert exact > 0.05
    assert est.transfer_entropy(src, tgt) == pytest.approx(exact, abs=TOL_TE)
    # Y_{t+1} depends on its own past only: no transfer from X to Y
    assert abs(est.transfer_entropy(tgt, src)) < TOL_TE


# -- significance ----------------------------------------------------------------------
def test_significance_detects_dependence_and_not_independence():
    est = KSGEstimator(standardise=False, k=4)
    X, Y, Z = _xyz(8, 600, 1, 1, 1, "continuous")
    dep = est.significance("cmi", X, Y, Z, n=99, seed=1)
    assert dep.p_value == pytest.approx(1 / 100)
    rng = np.random.default_rng(2)
    ps = []
    for i in range(20):
        z = rng.normal(size=250)
        ps.append(
            est.significance(
                "cmi", z + rng.normal(size=250), z + rng.normal(size=250), z, n=39, seed=i
            ).p_value
        )
    assert 0.25 < np.mean(ps) < 0.75  # p is ~uniform under conditional independence
    src, tgt = coupled_ar(600, 0.5, 0.6, 0.4, seed=3)
    assert est.significance("te", src, tgt, n=99).p_value == pytest.approx(1 / 100)
    assert est.significance("te", tgt, src, n=99).p_value > 0.05


def test_null_is_cmi_of_the_same_surrogates():
    X, Y, Z = _xyz(9, 200, 1, 2, 1, "continuous")
    est = KSGEstimator(standardise=False, k=3, base="e")
    res = est.significance("cmi", X, Y, Z, n=15, seed=7)
    perms = _surrogate_orders(200, 15, "permutation", None, 7)
    brute = [brute_cmi_terms(X, Y[p], Z, 3).mean() for p in perms]
    np.testing.assert_allclose(res.null, brute, atol=1e-10)
    src, tgt = coupled_ar(300, 0.5, 0.6, 0.4, seed=5)
    res = est.significance("te", src, tgt, n=10, method="block", block_size=20, seed=2)
    perms = _surrogate_orders(299, 10, "block", 20, 2)
    brute = [brute_cmi_terms(tgt[1:], src[:-1][p], tgt[:-1], 3).mean() for p in perms]
    np.testing.assert_allclose(res.null, brute, atol=1e-10)


@pytest.mark.parametrize("algorithm", [1, 2])
def test_mi_and_pi_nulls_are_ksg_of_the_same_surrogates(algorithm):
    X = _sample(3, 150, 2, "ties")
    Y = X[:, :1] + _sample(4, 150, 1, "ties")
    est = KSGEstimator(standardise=False, k=3, algorithm=algorithm, base="e")
    res = _quiet(est.significance, "mi", X, Y, n=8, seed=3)
    perms = _surrogate_orders(150, 8, "permutation", None, 3)
    brute = [brute_ksg(X, Y[p], 3, algorithm) for p in perms]
    np.testing.assert_allclose(res.null, brute, atol=1e-10)
    s = np.cumsum(X, axis=0)
    res = est.significance("pi", s, lag=2, n=8, seed=4)
    perms = _surrogate_orders(148, 8, "permutation", None, 4)
    brute = [brute_ksg(s[:-2], s[2:][p], 3, algorithm) for p in perms]
    np.testing.assert_allclose(res.null, brute, atol=1e-10)


def test_null_does_not_depend_on_thread_count():
    src, tgt = coupled_ar(800, 0.5, 0.6, 0.4, seed=6)
    before = numba.get_num_threads()
    nulls = []
    try:
        for n_jobs in (1, 2, -1):
            est = KSGEstimator(standardise=False, k=4, n_jobs=n_jobs, noise=1e-4)
            nulls.append(est.significance("te", src, tgt, n=20, seed=5).null)
            nulls.append(est.significance("pi", tgt, n=20, seed=5).null)
    finally:
        numba.set_num_threads(before)
    for j in range(2, len(nulls)):
        np.testing.assert_array_equal(nulls[j], nulls[j % 2])


# -- errors ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "call, exc, match",
    [
        (lambda e, s: e.conditional_mutual_information(s, s, s[:-2]), ValueError, "x and z"),
        (lambda e, s: e.conditional_mutual_information(s, s[:-1], s), ValueError, "x and y"),
        (
            lambda e, s: e.conditional_mutual_information(s, s, np.r_[s[:-1], np.nan]),
            ValueError,
            "z contains 1 NaN",
        ),
        (lambda e, s: e.conditional_mutual_information(s[:4], s[:4], s[:4]), ValueError, "k=4"),
        (lambda e, s: e.local_conditional_mutual_information(s, s, "a"), TypeError, "z must"),
        (lambda e, s: e.transfer_entropy(s, s, l=0), ValueError, "l must be >= 1"),
        (lambda e, s: e.transfer_entropy(s, s, lag=1.5), TypeError, "lag"),
        (lambda e, s: e.transfer_entropy(s[:5], s[:5]), ValueError, "k=4 .* embedded time steps"),
        (lambda e, s: e.local_transfer_entropy(s, np.r_[s[:-1], np.inf]), ValueError, "target"),
        (lambda e, s: e.significance("cmi", s, s, n=5), TypeError, "takes 3 data"),
        (lambda e, s: e.significance("te", s, s, n=5, past=2), TypeError, "unexpected"),
    ],
)
def test_bad_input(call, exc, match):
    est = KSGEstimator(standardise=False, k=4)
    s = np.random.default_rng(9).normal(size=100)
    with pytest.raises(exc, match=match):
        call(est, s)
