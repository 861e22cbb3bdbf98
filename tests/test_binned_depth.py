"""Binned estimator depth: bias corrections, local values, CMI, TE, block PI, significance."""

import math

import numba
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from infomotiv import estimators
from infomotiv.estimators._correction_kernels import CORRECTIONS, digamma
from infomotiv.estimators.base import _surrogate_orders

from .reference import bin_columns, plugin_entropy, plugin_mi
from .test_binned import markov_chain

CORRECTED = [c for c in CORRECTIONS if c != "none"]
IM_NAMES = {
    "none": "discrete",
    "miller-madow": "miller_madow",
    "grassberger": "grassberger",
    "chao-shen": "chao_shen",
    "james-stein": "shrink",
}


def codes_est(k, **kw):
    """A binned estimator whose bins are the integers 0..k-1."""
    return estimators.get("binned", bins=k, range=(-0.5, k - 0.5), base="e", **kw)


def plugin_cmi(cx, cy, cz):
    def h(*cols):
        return plugin_entropy(np.column_stack(cols))

    return h(cx, cz) + h(cy, cz) - h(cx, cy, cz) - h(cz)


# -- bias corrections ---------------------------------------------------------------------------
codes = hnp.arrays(np.int64, st.integers(2, 80), elements=st.integers(0, 5))


@settings(max_examples=40)
@given(codes, st.sampled_from(CORRECTIONS))
def test_corrections_equal_infomeasure_on_same_counts(c, correction):
    im = pytest.importorskip("infomeasure")
    # infomeasure's James-Stein target is uniform over the *observed* values;
    # ours over all bins: they agree when every bin is observed.
    k = 6 if correction != "james-stein" else int(c.max()) + 1
    if correction == "james-stein":
        c = np.concatenate([c, np.arange(k)])
    ours = codes_est(k, correction=correction).entropy(c)
    ref = im.entropy(c, approach=IM_NAMES[correction], base="e")
    assert ours == pytest.approx(ref, abs=1e-10)


@settings(max_examples=100)  # cheap: a few ms an example
@given(codes, st.sampled_from(["none", "miller-madow", "grassberger"]))
def test_corrected_mi_and_pi_equal_infomeasure(c, correction):
    im = pytest.importorskip("infomeasure")
    est = codes_est(6, correction=correction)
    assume(len(c) >= 3)
    ref = im.mutual_information(c[:-1], c[1:], approach=IM_NAMES[correction], base="e")
    assert est.predictive_information(c) == pytest.approx(ref, abs=1e-10)
    assert est.mutual_information(c[:-1], c[1:]) == pytest.approx(ref, abs=1e-10)


def test_miller_madow_and_chao_shen_by_hand():
    c = np.array([0, 0, 0, 1, 1, 2])  # counts 3, 2, 1; n = 6
    p = np.array([3, 2, 1]) / 6
    h = -(p * np.log(p)).sum()
    assert codes_est(3, correction="miller-madow").entropy(c) == pytest.approx(
        h + 2 / 12, abs=1e-14
    )
    cov = 1 - 1 / 6
    pa = cov * p
    cs = -(pa * np.log(pa) / (1 - (1 - pa) ** 6)).sum()
    assert codes_est(3, correction="chao-shen").entropy(c) == pytest.approx(cs, abs=1e-14)


def test_digamma_matches_scipy():
    from scipy.special import digamma as sp_digamma

    for x in (0.1, 0.5, 1.0, 2.0, 3.5, 7.0, 10.0, 123.4, 1e6):
        assert digamma(x) == pytest.approx(sp_digamma(x), rel=1e-13, abs=1e-13)


@pytest.mark.parametrize("correction", CORRECTED)
def test_corrections_reduce_small_sample_bias(correction):
    """Uniform on 20 symbols, n = 30: the plug-in is badly biased low."""
    rng = np.random.default_rng(0)
    k, n, reps = 20, 30, 300
    samples = rng.integers(0, k, size=(reps, n))
    truth = math.log(k)
    plug = codes_est(k)
    corr = codes_est(k, correction=correction)
    bias_plug = np.mean([plug.entropy(s) for s in samples]) - truth
    bias_corr = np.mean([corr.entropy(s) for s in samples]) - truth
    assert bias_plug < -0.3
    assert abs(bias_corr) < 0.6 * abs(bias_plug), (bias_plug, bias_corr)


def test_james_stein_rejects_astronomical_alphabets():
    X = np.random.default_rng(0).uniform(size=(50, 300))
    with pytest.raises(ValueError, match="james-stein"):
        estimators.get("binned", bins=30, correction="james-stein").entropy(X)


def test_unknown_correction():
    with pytest.raises(ValueError, match="correction must be one of"):
        estimators.get("binned", correction="jackknife")


# -- local values -------------------------------------------------------------------------------
@settings(max_examples=30)
@given(
    hnp.arrays(
        np.int64, st.tuples(st.integers(8, 60), st.integers(1, 3)), elements=st.integers(0, 3)
    )
)
def test_local_values_average_to_the_estimates(X):
    est = codes_est(4)
    x, y, z = X[:, 0], X[:, -1], X[::-1, 0].copy()
    assert est.local_entropy(X).mean() == pytest.approx(est.entropy(X), abs=1e-12)
    assert est.local_mutual_information(x, y).mean() == pytest.approx(
        est.mutual_information(x, y), abs=1e-12
    )
    assert est.local_conditional_mutual_information(x, y, z).mean() == pytest.approx(
        est.conditional_mutual_information(x, y, z), abs=1e-12
    )
    for kw in ({}, {"lag": 2}, {"past": 2, "future": 1}, {"past": 1, "future": 2}):
        local = est.local_predictive_information(X, **kw)
        assert local.mean() == pytest.approx(est.predictive_information(X, **kw), abs=1e-12)
    for kw in ({}, {"k": 2}, {"l": 2, "lag": 2}):
        local = est.local_transfer_entropy(x, y, **kw)
        assert local.mean() == pytest.approx(est.transfer_entropy(x, y, **kw), abs=1e-12)


def test_local_entropy_is_minus_log_p_by_hand():
    x = np.array([0, 0, 1, 2, 2, 2])
    local = codes_est(3).local_entropy(x)
    p = np.array([2, 2, 1, 3, 3, 3]) / 6
    np.testing.assert_allclose(local, -np.log(p), atol=1e-14)
    assert len(codes_est(3).local_predictive_information(np.arange(10) % 3, past=2)) == 8


def test_local_values_convert_units():
    x = np.random.default_rng(2).integers(0, 4, 200)
    nats = codes_est(4).local_entropy(x)
    bits = estimators.get("binned", bins=4, range=(-0.5, 3.5)).local_entropy(x)
    np.testing.assert_allclose(bits * math.log(2), nats, atol=1e-12)


# -- CMI, TE, block PI against references and closed forms ---------------------------------
@settings(max_examples=100)  # cheap: a few ms an example
@given(
    hnp.arrays(
        np.float64,
        st.tuples(st.integers(3, 80), st.just(3)),
        elements=st.floats(-10, 10, allow_subnormal=False),
    ),
    st.integers(1, 6),
)
def test_cmi_equals_numpy_reference(X, bins):
    est = estimators.get("binned", bins=bins, base="e")
    c = bin_columns(X, bins)
    ref = plugin_cmi(c[:, 0], c[:, 1], c[:, 2])
    assert est.conditional_mutual_information(X[:, 0], X[:, 1], X[:, 2]) == pytest.approx(
        ref, abs=1e-12
    )


@settings(max_examples=100)  # cheap: a few ms an example
@given(
    hnp.arrays(
        np.float64,
        st.tuples(st.integers(8, 80), st.just(2)),
        elements=st.floats(-10, 10, allow_subnormal=False),
    ),
    st.integers(1, 5),
    st.integers(1, 3),
    st.integers(1, 3),
    st.integers(1, 3),
)
def test_te_equals_numpy_reference(X, bins, k, l, lag):
    src, tgt = X[:, 0], X[:, 1]
    T = len(src)
    t0 = max(k - 1, lag + l - 2)
    assume(T - 1 - t0 >= 2)
    est = estimators.get("binned", bins=bins, base="e")
    cs, ct = bin_columns(src, bins)[:, 0], bin_columns(tgt, bins)[:, 0]
    ts = np.arange(t0, T - 1)
    fut = ct[ts + 1]
    past = np.column_stack([ct[ts - j] for j in range(k)])
    source = np.column_stack([cs[ts + 1 - lag - j] for j in range(l)])
    ref = plugin_cmi(fut, source, past)
    assert est.transfer_entropy(src, tgt, k=k, l=l, lag=lag) == pytest.approx(ref, abs=1e-12)


@settings(max_examples=100)  # cheap: a few ms an example
@given(
    hnp.arrays(
        np.float64,
        st.tuples(st.integers(8, 60), st.integers(1, 2)),
        elements=st.floats(-10, 10, allow_subnormal=False),
    ),
    st.integers(1, 4),
    st.integers(1, 3),
    st.integers(1, 3),
    st.integers(1, 2),
)
def test_block_pi_equals_numpy_reference(S, bins, past, future, lag):
    T = len(S)
    n = T - lag - past - future + 2
    assume(n >= 2)
    est = estimators.get("binned", bins=bins, base="e")
    c = bin_columns(S, bins)
    P = np.hstack([c[r : r + n] for r in range(past)])
    F = np.hstack([c[past - 1 + lag + r : past - 1 + lag + r + n] for r in range(future)])
    got = est.predictive_information(S, lag=lag, past=past, future=future)
    assert got == pytest.approx(plugin_mi(P, F), abs=1e-12)


def test_block_pi_of_markov_chain_equals_one_step_pi():
    """For a first-order chain I(S_{t-1},S_t ; S_{t+1},S_{t+2}) = I(S_t ; S_{t+1})."""
    P = np.array([[0.7, 0.2, 0.1], [0.1, 0.8, 0.1], [0.25, 0.25, 0.5]])
    w, v = np.linalg.eig(P.T)
    pi = np.real(v[:, np.argmin(abs(w - 1))])
    pi /= pi.sum()
    joint = pi[:, None] * P
    exact = float((joint * np.log(joint / np.outer(pi, pi))).sum())
    s = markov_chain(P, 300_000, np.random.default_rng(1))
    est = codes_est(3)
    assert est.predictive_information(s, past=2, future=2) == pytest.approx(exact, abs=3e-3)
    assert est.predictive_information(s, past=3, future=1) == pytest.approx(exact, abs=3e-3)


def test_te_of_coupled_binary_process_matches_closed_form():
    """Y iid fair bits; X_{t+1} = Y_t with prob. 1 - e, else a fresh fair bit.

    Then TE_{Y->X} = log 2 - H_b(1 - e/2) (nats) and TE_{X->Y} = 0.
    """
    rng = np.random.default_rng(3)
    T, e = 200_000, 0.3
    y = rng.integers(0, 2, T)
    keep = rng.random(T) > e
    x = np.empty(T, np.int64)
    x[0] = 0
    x[1:] = np.where(keep[1:], y[:-1], rng.integers(0, 2, T - 1))
    q = 1 - e / 2
    exact = math.log(2) + q * math.log(q) + (1 - q) * math.log(1 - q)
    est = codes_est(2)
    assert est.transfer_entropy(y, x) == pytest.approx(exact, abs=3e-3)
    assert est.transfer_entropy(x, y) == pytest.approx(0.0, abs=1e-3)
    assert est.transfer_entropy(y, x, lag=2) == pytest.approx(0.0, abs=1e-3)


def test_cmi_of_xor_is_one_bit():
    """X, Z fair bits, Y = X xor Z: I(X;Y) = 0 but I(X;Y|Z) = 1 bit."""
    rng = np.random.default_rng(4)
    x, z = rng.integers(0, 2, 100_000), rng.integers(0, 2, 100_000)
    y = x ^ z
    est = estimators.get("binned", bins=2, range=(0, 1))
    assert est.mutual_information(x, y) == pytest.approx(0.0, abs=1e-3)
    assert est.conditional_mutual_information(x, y, z) == pytest.approx(1.0, abs=1e-3)
    norm = estimators.get("binned", bins=2, range=(0, 1), normalise=True)
    assert norm.conditional_mutual_information(x, y, z) == pytest.approx(1.0, abs=1e-3)


# -- significance -------------------------------------------------------------------------------
def test_null_equals_brute_force_loop_with_same_surrogates():
    rng = np.random.default_rng(5)
    s = np.cumsum(rng.normal(size=300))
    est = estimators.get("binned", bins=8)
    res = est.significance("pi", s, n=50, seed=11)
    c = bin_columns(s, 8)[:, 0]
    perms = _surrogate_orders(len(s) - 1, 50, "permutation", None, 11)
    brute = [plugin_mi(c[:-1], c[1:][p]) / math.log(2) for p in perms]
    np.testing.assert_allclose(res.null, brute, atol=1e-12)
    assert res.estimate == est.predictive_information(s)
    assert res.p_value == (1 + np.sum(res.null >= res.estimate - 1e-12)) / 51


@pytest.mark.parametrize("correction", ["none", "miller-madow"])
def test_significance_detects_dependence_and_not_independence(correction):
    rng = np.random.default_rng(6)
    est = estimators.get("binned", bins=6, correction=correction)
    x = rng.normal(size=800)
    dep = est.significance("mi", x, x + rng.normal(size=800), n=200)
    assert dep.p_value == pytest.approx(1 / 201)
    ps = [
        est.significance("mi", rng.normal(size=300), rng.normal(size=300), n=99, seed=i).p_value
        for i in range(30)
    ]
    assert 0.25 < np.mean(ps) < 0.75  # p is ~uniform under the null
    src = rng.normal(size=600)
    tgt = np.r_[0.0, src[:-1]] + 0.3 * rng.normal(size=600)
    assert est.significance("te", src, tgt, n=100).p_value < 0.02
    assert (
        est.significance("cmi", x, x + rng.normal(size=800), rng.normal(size=800), n=100).p_value
        < 0.02
    )


def test_block_surrogates_keep_blocks_and_are_reproducible():
    orders = _surrogate_orders(10, 5, "block", 3, seed=1)
    for row in orders:
        assert sorted(row) == list(range(10))
        # consecutive runs inside blocks [0,1,2], [3,4,5], [6,7,8], [9]
        starts = [i for i in range(10) if row[i] % 3 == 0 or row[i] == 9]
        for s in starts:
            b = row[s]
            run = row[s : s + min(3, 10 - b)]
            assert list(run) == list(range(b, b + len(run)))
    np.testing.assert_array_equal(orders, _surrogate_orders(10, 5, "block", 3, seed=1))
    assert not np.array_equal(orders, _surrogate_orders(10, 5, "block", 3, seed=2))
    s = np.sin(np.arange(400) * 0.05)
    est = estimators.get("binned", bins=8)
    r = est.significance("pi", s, n=50, method="block", block_size=20)
    assert r.method == "block" and r.null.shape == (50,)


def test_null_does_not_depend_on_thread_count():
    if numba.config.NUMBA_NUM_THREADS < 2:  # NUMBA_NUM_THREADS=1 (mutation runs)
        pytest.skip("numba has one thread at most here")
    s = np.cumsum(np.random.default_rng(7).normal(size=500))
    est = estimators.get("binned", bins=10)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = est.significance("pi", s, n=64).null
        numba.set_num_threads(max(2, before))
        many = est.significance("pi", s, n=64).null
    finally:
        numba.set_num_threads(before)
    np.testing.assert_array_equal(one, many)


def test_generic_null_path_matches_fast_path():
    """The base class's Python loop and the binned jitted surrogates agree."""
    from infomotiv.estimators.base import Estimator

    s = np.cumsum(np.random.default_rng(8).normal(size=300))
    est = estimators.get("binned", bins=6, range=(-30, 30))
    fast = est.significance("pi", s, n=20, seed=3).null
    A, B = s[:-1, None].copy(), s[1:, None].copy()
    perms = _surrogate_orders(len(A), 20, "permutation", None, 3)
    slow = Estimator._null_distribution(est, A, B, None, perms) / math.log(2)
    np.testing.assert_allclose(fast, slow, atol=1e-12)


@pytest.mark.parametrize(
    "call, exc, match",
    [
        (lambda e, s: e.significance("entropy", s), ValueError, "measure must be one of"),
        (lambda e, s: e.significance("pi", s, n=0), ValueError, "n must be >= 1"),
        (lambda e, s: e.significance("pi", s, method="bootstrap"), ValueError, "method"),
        (lambda e, s: e.significance("mi", s), TypeError, "takes 2 data"),
        (lambda e, s: e.significance("pi", s, k=2), TypeError, "unexpected"),
        (
            lambda e, s: e.significance("pi", s, method="block", block_size=10**6),
            ValueError,
            "block_size",
        ),
        (lambda e, s: e.predictive_information(s, past=0), ValueError, "past must be >= 1"),
        (lambda e, s: e.predictive_information(s, future=1.5), TypeError, "future"),
        (lambda e, s: e.predictive_information(s[:4], past=2, future=2), ValueError, "at least 5"),
        (lambda e, s: e.transfer_entropy(s, s, k=0), ValueError, "k must be >= 1"),
        (lambda e, s: e.transfer_entropy(s, s[:-1]), ValueError, "same number"),
        (lambda e, s: e.transfer_entropy(s[:3], s[:3], k=3), ValueError, "at least"),
        (lambda e, s: e.conditional_mutual_information(s, s, s[:-2]), ValueError, "z"),
        (
            lambda e, s: e.conditional_mutual_information(s, s, np.r_[s[:-1], np.nan]),
            ValueError,
            "z contains 1 NaN",
        ),
        (lambda e, s: e.local_entropy(np.r_[s, np.inf]), ValueError, "x contains 1"),
        (lambda e, s: e.transfer_entropy(np.r_[s[:-1], np.nan], s), ValueError, "source"),
    ],
)
def test_bad_input(call, exc, match):
    est = estimators.get("binned", bins=5)
    s = np.random.default_rng(9).normal(size=100)
    with pytest.raises(exc, match=match):
        call(est, s)
