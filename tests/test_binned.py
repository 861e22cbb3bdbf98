"""Binned plug-in estimator: equality with a numpy reference, properties, exact cases."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from infomotiv import estimators
from infomotiv.estimators.binned import BinnedEstimator
from infomotiv.testing import strategies as sst

from .reference import bin_columns, plugin_entropy, plugin_mi

LN2 = math.log(2)

finite = sst.FINITE


def arrays(min_rows=2, max_rows=60, max_cols=3):
    """Continuous, discrete and tied streams, some with constant columns."""
    return sst.sensor_streams(min_rows=min_rows, max_rows=max_rows, max_cols=max_cols)


# -- equality with the numpy reference, for any data ------------------------------------------
@given(arrays(), st.integers(1, 12))
def test_entropy_equals_numpy_reference(X, bins):
    est = BinnedEstimator(bins=bins, base="e")
    ref = plugin_entropy(bin_columns(X, bins))
    assert est.entropy(X) == pytest.approx(ref, abs=1e-12)


@given(arrays(max_cols=2), st.integers(1, 9), st.tuples(finite, finite))
def test_fixed_range_entropy_equals_reference(X, bins, pair):
    lo, hi = min(pair), max(pair)
    if not lo < hi:
        hi = lo + 1.0
    est = BinnedEstimator(bins=bins, range=(lo, hi), base="e")
    assert est.entropy(X) == pytest.approx(plugin_entropy(bin_columns(X, bins, lo, hi)), abs=1e-12)


@given(arrays(max_cols=2), arrays(max_cols=2), st.integers(1, 8))
def test_mi_equals_reference(X, Y, bins):
    n = min(len(X), len(Y))
    X, Y = X[:n], Y[:n]
    est = BinnedEstimator(bins=bins, base="e")
    ref = plugin_mi(bin_columns(X, bins), bin_columns(Y, bins))
    assert est.mutual_information(X, Y) == pytest.approx(ref, abs=1e-12)


@given(arrays(min_rows=5, max_cols=3), st.integers(1, 10), st.integers(1, 3))
def test_pi_equals_reference(S, bins, lag):
    est = BinnedEstimator(bins=bins, base="e")
    c = bin_columns(S, bins)  # edges from the whole series
    ref = plugin_mi(c[:-lag], c[lag:])
    assert est.predictive_information(S, lag=lag) == pytest.approx(ref, abs=1e-12)


@given(sst.short_series(min_rows=3), st.integers(1, 10))
def test_pi_of_short_series_equals_reference(S, bins):
    """The shortest series PI accepts (T = lag + 2 .. 5): one to three pairs."""
    est = BinnedEstimator(bins=bins, base="e")
    c = bin_columns(S, bins)
    assert est.predictive_information(S) == pytest.approx(plugin_mi(c[:-1], c[1:]), abs=1e-12)


@pytest.mark.parametrize("T, bins, lag", [(2000, 30, 1), (5000, 30, 4), (300, 40, 2), (50, 70, 1)])
def test_pi_fast_path_equals_reference(T, bins, lag):
    """The dense 1-D path (and its sparse fallback for large bins) against np.unique."""
    s = np.cumsum(np.random.default_rng(T).normal(size=T))
    est = BinnedEstimator(bins=bins, range=(-20, 20), base="e")
    c = bin_columns(s, bins, -20, 20)
    assert est.predictive_information(s, lag=lag) == pytest.approx(
        plugin_mi(c[:-lag], c[lag:]), abs=1e-12
    )


def test_huge_alphabet_is_exact_without_allocating_it():
    """20 columns x 30 bins: 30**20 overflows int64; codes are re-ranked, not allocated."""
    X = np.random.default_rng(0).uniform(size=(3000, 20))
    X[1500:] = X[:1500]  # repeated rows so the joint counts are not all 1
    est = BinnedEstimator(bins=30, range=(0, 1), base="e")
    ref = plugin_entropy(bin_columns(X, 30, 0, 1))
    assert est.entropy(X) == pytest.approx(ref, abs=1e-12)
    Y = X[:, ::-1]
    assert est.mutual_information(X, Y) == pytest.approx(
        plugin_mi(bin_columns(X, 30, 0, 1), bin_columns(Y, 30, 0, 1)), abs=1e-12
    )
    assert est.predictive_information(X) == pytest.approx(
        plugin_mi(bin_columns(X, 30, 0, 1)[:-1], bin_columns(X, 30, 0, 1)[1:]), abs=1e-12
    )


# -- properties ---------------------------------------------------------------------------------
@given(arrays(), st.integers(1, 10))
def test_entropy_bounds(X, bins):
    est = BinnedEstimator(bins=bins)
    h = est.entropy(X)
    assert -1e-12 <= h <= X.shape[1] * math.log2(bins) + 1e-12


@given(arrays(max_cols=2), arrays(max_cols=2), st.integers(1, 8))
def test_mi_symmetric_nonnegative_bounded(X, Y, bins):
    n = min(len(X), len(Y))
    X, Y = X[:n], Y[:n]
    est = BinnedEstimator(bins=bins)
    i = est.mutual_information(X, Y)
    assert i == pytest.approx(est.mutual_information(Y, X), abs=1e-12)
    assert i >= -1e-12
    assert i <= min(est.entropy(X), est.entropy(Y)) + 1e-12


@given(arrays(), st.integers(1, 10))
def test_self_information_is_entropy(X, bins):
    est = BinnedEstimator(bins=bins)
    assert est.mutual_information(X, X) == pytest.approx(est.entropy(X), abs=1e-12)


@given(arrays(), st.integers(1, 10), st.randoms(use_true_random=False))
def test_entropy_invariant_under_permutation(X, bins, rnd):
    perm = list(range(len(X)))
    rnd.shuffle(perm)
    est = BinnedEstimator(bins=bins)
    assert est.entropy(X[perm]) == pytest.approx(est.entropy(X), abs=1e-12)


@given(finite, st.integers(3, 200), st.integers(1, 30))
def test_pi_of_constant_series_is_zero(c, T, bins):
    est = BinnedEstimator(bins=bins)
    assert est.predictive_information(np.full(T, c)) == pytest.approx(0.0, abs=1e-12)
    fixed = BinnedEstimator(bins=bins, range=(-1.0, 1.0))
    assert fixed.predictive_information(np.full(T, c)) == pytest.approx(0.0, abs=1e-12)
    assert est.entropy(np.full(T, c)) == pytest.approx(0.0, abs=1e-12)


def test_independent_uniform_codes_give_log_bins():
    rng = np.random.default_rng(1)
    bins = 16
    x = (rng.integers(0, bins, size=400_000) + 0.5) / bins
    est = BinnedEstimator(bins=bins, range=(0, 1))
    assert est.entropy(x) == pytest.approx(math.log2(bins), abs=2e-4)
    y = (rng.integers(0, bins, size=x.size) + 0.5) / bins
    assert est.mutual_information(x, y) == pytest.approx(0.0, abs=2e-3)
    assert est.entropy(np.column_stack([x, y])) == pytest.approx(2 * math.log2(bins), abs=2e-3)


def markov_chain(P, T, rng):
    cum = np.cumsum(P, axis=1)
    s = np.empty(T, dtype=np.int64)
    s[0] = 0
    u = rng.random(T)
    for t in range(1, T):
        s[t] = np.searchsorted(cum[s[t - 1]], u[t], side="right")
    return s


def test_markov_chain_pi_converges_to_analytic_value():
    P = np.array([[0.8, 0.15, 0.05], [0.1, 0.7, 0.2], [0.3, 0.3, 0.4]])
    w, v = np.linalg.eig(P.T)
    pi = np.real(v[:, np.argmin(abs(w - 1))])
    pi /= pi.sum()
    joint = pi[:, None] * P
    exact = float((joint * np.log2(joint / (pi[:, None] * pi[None, :]))).sum())
    est = BinnedEstimator(bins=3, range=(-0.5, 2.5))
    rng = np.random.default_rng(0)
    errors = []
    for T in (1_000, 10_000, 200_000):
        errors.append(abs(est.predictive_information(markov_chain(P, T, rng)) - exact))
    assert errors[-1] < 3e-3
    assert errors[-1] < errors[0]


# -- binning rules -----------------------------------------------------------------------------
def test_hi_falls_in_last_bin_and_outside_values_are_clipped():
    est = BinnedEstimator(bins=4, range=(0.0, 1.0), base="e")
    # 1.0 == hi joins the last bin with 0.9; -5 joins the first bin with 0.1; 7 the last.
    x = np.array([0.1, -5.0, 0.9, 1.0, 7.0, 0.6])
    # bins: {0: 0.1, -5}, {3: 0.9, 1.0, 7.0}, {2: 0.6}
    p = np.array([2, 3, 1]) / 6
    assert est.entropy(x) == pytest.approx(-(p * np.log(p)).sum(), abs=1e-15)


def test_fixed_range_ignores_data_extremes():
    """A tiny oscillation stays in one bin under a fixed range (the paper's IRF)."""
    t = np.arange(2000)
    tiny = 0.1 + 1e-3 * np.sin(0.3 * t)  # well inside one bin of width 2 pi / 30
    assert BinnedEstimator(bins=30, range=(-np.pi, np.pi)).predictive_information(tiny) == 0.0
    # whereas a data-adaptive range blows it up to many bins:
    assert BinnedEstimator(bins=30).predictive_information(tiny) > 2.0


def test_per_column_bins_and_ranges():
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.uniform(0, 1, 500), rng.uniform(-10, 10, 500)])
    est = BinnedEstimator(bins=[3, 7], range=[(0, 1), (-10, 10)], base="e")
    ref = plugin_entropy(bin_columns(X, [3, 7], [0, -10], [1, 10]))
    assert est.entropy(X) == pytest.approx(ref, abs=1e-12)
    # for MI the list runs over x's columns then y's
    mi = est.mutual_information(X[:, :1], X[:, 1:])
    cx = bin_columns(X[:, :1], 3, 0, 1)
    cy = bin_columns(X[:, 1:], 7, -10, 10)
    assert mi == pytest.approx(plugin_mi(cx, cy), abs=1e-12)
    with pytest.raises(ValueError, match="bins has 2 entries"):
        est.entropy(rng.uniform(size=(10, 3)))
    with pytest.raises(ValueError, match="range has 2 pairs"):
        BinnedEstimator(bins=3, range=[(0, 1), (0, 1)]).entropy(rng.uniform(size=(10, 3)))


def test_normalise_divides_by_log_alphabet():
    rng = np.random.default_rng(4)
    s = np.cumsum(rng.normal(size=3000)) / 10
    raw = BinnedEstimator(bins=30, range=(-5, 5), base="e")
    nrm = BinnedEstimator(bins=30, range=(-5, 5), normalise=True)
    assert nrm.entropy(s) == pytest.approx(raw.entropy(s) / math.log(30), rel=1e-12)
    assert nrm.predictive_information(s) == pytest.approx(
        raw.predictive_information(s) / math.log(30), rel=1e-12
    )
    X = np.column_stack([s, s**2])
    y = s[::-1].copy()
    nrm2 = BinnedEstimator(bins=[4, 5, 6], normalise=True)
    raw2 = BinnedEstimator(bins=[4, 5, 6], base="e")
    assert nrm2.mutual_information(X, y) == pytest.approx(
        raw2.mutual_information(X, y) / math.log(min(20, 6)), rel=1e-12
    )
    # unit-free: the base does not change it
    assert BinnedEstimator(bins=30, range=(-5, 5), normalise=True, base=10).entropy(s) == (
        pytest.approx(nrm.entropy(s), rel=1e-12)
    )
    assert 0.0 <= nrm.entropy(s) <= 1.0
    assert BinnedEstimator(bins=1, normalise=True).entropy(s) == 0.0


def test_units():
    s = np.random.default_rng(5).normal(size=500)
    bits = BinnedEstimator(bins=10).entropy(s)
    assert BinnedEstimator(bins=10, base="e").entropy(s) == pytest.approx(bits * LN2, rel=1e-12)
    assert BinnedEstimator(bins=10, base=10).entropy(s) == pytest.approx(
        bits * LN2 / math.log(10), rel=1e-12
    )
    assert BinnedEstimator().unit == "bits" and BinnedEstimator(base="e").unit == "nats"


# -- bad parameters ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "params, exc, match",
    [
        ({"bins": 0}, ValueError, "bins must be >= 1"),
        ({"bins": -3}, ValueError, "bins must be >= 1"),
        ({"bins": 2.5}, TypeError, "bins must be an integer"),
        ({"bins": [3, 0]}, ValueError, r"bins\[1\] must be >= 1"),
        ({"bins": []}, ValueError, "bins"),
        ({"range": (1.0, 1.0)}, ValueError, "lo < hi"),
        ({"range": (2.0, 1.0)}, ValueError, "lo < hi"),
        ({"range": (0.0, float("nan"))}, ValueError, "range hi must be finite"),
        ({"range": [(0, 1), (3, 2)]}, ValueError, r"range\[1\]"),
        ({"range": 5}, ValueError, "range must be"),
        ({"base": 0}, ValueError, "base must be > 0"),
        ({"base": 1}, ValueError, "base must not be 1"),
        ({"base": "pi"}, ValueError, "base must be"),
        ({"normalise": "yes"}, TypeError, "normalise"),
    ],
)
def test_bad_parameters(params, exc, match):
    with pytest.raises(exc, match=match):
        estimators.get("binned", **params)


def test_unknown_parameter_is_a_clear_type_error():
    with pytest.raises(TypeError, match="bogus"):
        estimators.get("binned", bogus=3)
