"""The "pairwise" estimator: pair draws, the jitted binned fast path, conformance on d >= 2."""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from infomotiv import estimators, testing
from infomotiv.estimators.binned import BinnedEstimator
from infomotiv.estimators.pairwise import PairwiseEstimator
from infomotiv.testing import _estimator as estimator_suite

from .reference import bin_columns, plugin_entropy


def _stream(T: int, d: int, seed: int) -> np.ndarray:
    """A coupled AR(1) stream of d sensors: clear one-step dependence."""
    rng = np.random.default_rng(seed)
    S = np.zeros((T, d))
    for t in range(1, T):
        S[t] = 0.8 * S[t - 1] + 0.2 * np.roll(S[t - 1], 1) + rng.normal(size=d)
    return S


# -- the shared conformance checks, on multi-column data ------------------------------
MULTI_D_CHECKS = [
    c
    for c in testing.estimator_checks()
    if c.__name__ not in ("check_one_d_equals_column", "check_integer_input")
]


@pytest.fixture
def multi_column_data(monkeypatch):
    def data(n=400, d=1, seed=0):
        return np.random.default_rng(seed).normal(size=(n, 3))

    def series(n=600, seed=1, d=1):
        return _stream(n, 3, seed)

    monkeypatch.setattr(estimator_suite, "_data", data)
    monkeypatch.setattr(estimator_suite, "_series", series)


@pytest.mark.parametrize(
    "params", [{"pairs": "all", "bins": 6}, {"estimator": "ksg", "pairs": 2, "k": 3}]
)
@pytest.mark.parametrize("check", MULTI_D_CHECKS, ids=lambda c: c.__name__)
def test_conformance_on_multi_column_data(multi_column_data, check, params):
    check(lambda: estimators.get("pairwise", **params))


def test_integer_input():
    S = (np.arange(300).reshape(100, 3) * 7) % 5
    est = estimators.get("pairwise", pairs="all", bins=5)
    assert est.entropy(S) == est.entropy(S.astype(float))


# -- independent reference: plug-in counts with numpy -------------------------------
def _codes(A: np.ndarray, lo: float, hi: float, bins: int) -> np.ndarray:
    idx = np.clip(np.floor((A - lo) * (bins / (hi - lo))), 0, bins - 1).astype(int)
    return idx[:, 0] * bins + idx[:, 1]


def _plugin_h(c: np.ndarray) -> float:
    p = np.unique(c, return_counts=True)[1] / len(c)
    return float(-(p * np.log(p)).sum())


def test_binned_pairs_match_hand_counted_plugin():
    S = _stream(500, 5, 3)
    est = PairwiseEstimator(pairs=6, bins=7, range=(-4.0, 4.0), base="e")
    pi = est.predictive_information(S)
    h = est.entropy(S)
    want_pi = want_h = 0.0
    for k, l in est.pairs_:
        c = _codes(S[:, [k, l]], -4.0, 4.0, 7)
        a, b = c[:-1], c[1:]
        want_pi += _plugin_h(a) + _plugin_h(b) - _plugin_h(a * 49 + b)
        want_h += _plugin_h(c)
    assert pi == pytest.approx(want_pi, abs=1e-10)
    assert h == pytest.approx(want_h, abs=1e-10)


# -- fast path equals the loop over pairs ------------------------------------------------
@settings(max_examples=30)
@given(
    seed=st.integers(0, 2**32 - 1),
    d=st.integers(2, 7),
    T=st.integers(10, 400),
    bins=st.sampled_from([2, 5, 10, 16, 40]),
    ranged=st.booleans(),
    lag=st.integers(1, 3),
)
def test_fast_path_equals_loop_over_pairs(seed, d, T, bins, ranged, lag):
    S = _stream(T, d, seed)
    kw = {"bins": bins, "range": (-3.0, 3.0) if ranged else None, "base": "e"}
    est = PairwiseEstimator(pairs="all", **kw)
    ref = BinnedEstimator(**kw)
    pi, h = est.predictive_information(S, lag=lag), est.entropy(S)
    mi = est.mutual_information(S[:-lag], S[lag:] ** 2)
    pairs = [list(p) for p in est.pairs_]
    assert len(pairs) == d * (d - 1) // 2
    want_pi = sum(ref.predictive_information(S[:, p], lag=lag) for p in pairs)
    assert pi == pytest.approx(want_pi, rel=1e-12, abs=1e-12)
    assert h == pytest.approx(sum(ref.entropy(S[:, p]) for p in pairs), rel=1e-12, abs=1e-12)
    want = sum(ref.mutual_information(S[:-lag, p], S[lag:, p] ** 2) for p in pairs)
    assert mi == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_fast_path_makes_no_python_call_per_pair(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("inner hook called: not the one-call fast path")

    for hook in ("_entropy", "_mutual_information", "_predictive_information"):
        monkeypatch.setattr(BinnedEstimator, hook, boom)
    S = _stream(200, 6, 0)
    est = PairwiseEstimator(pairs=10, bins=8)
    est.entropy(S)
    est.predictive_information(S)
    est.mutual_information(S, S)


def test_per_sensor_bins_and_ranges_take_the_generic_loop():
    S = _stream(300, 4, 1)
    bins, rng = [3, 5, 4, 2], [(-3.0, 3.0), (-2.0, 4.0), (-1.0, 1.0), (0.0, 5.0)]
    est = PairwiseEstimator(pairs="all", bins=bins, range=rng, base="e")
    got = est.predictive_information(S)
    want = 0.0
    for k, l in est.pairs_:  # pair (k, l) uses sensor k's and sensor l's bins and range
        ref = BinnedEstimator(bins=[bins[k], bins[l]], range=[rng[k], rng[l]], base="e")
        want += ref.predictive_information(S[:, [k, l]])
    assert got == pytest.approx(want, abs=1e-12)
    # entropy from the plain-numpy reference, bin by bin
    h = 0.0
    for k, l in est.pairs_:
        ck = bin_columns(S[:, k], bins[k], *rng[k])
        cl = bin_columns(S[:, l], bins[l], *rng[l])
        h += plugin_entropy(np.hstack([ck, cl]))
    assert est.entropy(S) == pytest.approx(h, abs=1e-12)


def test_per_sensor_spec_of_the_wrong_length_says_what_is_expected():
    est = PairwiseEstimator(pairs="all", bins=[3, 5])
    with pytest.raises(ValueError, match=r"bins has 2 entries but s has 4 sensors.*one per sensor"):
        est.predictive_information(_stream(100, 4, 1))
    est = PairwiseEstimator(pairs="all", range=[(-1, 1), (-2, 2), (0, 1)])
    with pytest.raises(ValueError, match=r"range has 3 entries but x has 4 sensors"):
        est.entropy(_stream(100, 4, 1))


def test_ksg_inner_is_sum_of_pair_values():
    S = _stream(400, 4, 2)
    est = PairwiseEstimator(estimator="ksg", pairs=3, k=3, base="e")
    ref = estimators.get("ksg", k=3, base="e")
    got = est.predictive_information(S)
    want = sum(ref.predictive_information(S[:, list(p)]) for p in est.pairs_)
    assert got == pytest.approx(want, abs=1e-12)
    assert est.discrete is False


# -- pair draws ------------------------------------------------------------------------
@settings(max_examples=30)
@given(d=st.integers(2, 12), seed=st.integers(0, 1000), data=st.data())
def test_draw_is_distinct_reproducible_and_data_free(d, seed, data):
    n = data.draw(st.integers(1, d * (d - 1) // 2))
    a = PairwiseEstimator(pairs=n, seed=seed, bins=4)
    a.entropy(_stream(50, d, 0))
    first = a.pairs_
    assert len(first) == n
    assert len({frozenset(p) for p in first}) == n
    assert all(0 <= k < l < d for k, l in first)
    a.entropy(_stream(60, d, 99) * 3)  # other data: same pairs
    assert a.pairs_ == first
    b = PairwiseEstimator(pairs=n, seed=seed, bins=4)
    b.predictive_information(np.random.default_rng(seed).normal(size=(30, d)))
    assert b.pairs_ == first


def test_seed_changes_draw():
    draws = set()
    for seed in range(8):
        est = PairwiseEstimator(pairs=20, seed=seed, bins=4)
        est.entropy(_stream(40, 12, 0))
        draws.add(tuple(est.pairs_))
    assert len(draws) == 8


def test_redraw_gives_new_pairs_per_call_reproducibly():
    S = _stream(100, 12, 0)
    a = PairwiseEstimator(pairs=20, redraw=True, bins=4)
    b = PairwiseEstimator(pairs=20, redraw=True, bins=4)
    seq_a, seq_b = [], []
    for _ in range(3):
        a.predictive_information(S)
        seq_a.append(a.pairs_)
        b.predictive_information(S)
        seq_b.append(b.pairs_)
    assert seq_a == seq_b
    assert seq_a[0] != seq_a[1] != seq_a[2]
    fixed = PairwiseEstimator(pairs=20, bins=4)
    fixed.entropy(S)
    p0 = fixed.pairs_
    fixed.entropy(S)
    assert fixed.pairs_ == p0


def test_all_and_explicit_pairs():
    S = _stream(80, 5, 0)
    est = PairwiseEstimator(pairs="all", bins=4)
    est.entropy(S)
    assert est.pairs_ == list(combinations(range(5), 2))
    est = PairwiseEstimator(pairs=[(3, 1), (0, 4)], bins=4, base="e")
    h = est.entropy(S)
    assert est.pairs_ == [(3, 1), (0, 4)]
    ref = BinnedEstimator(bins=4, base="e")
    assert h == pytest.approx(ref.entropy(S[:, [3, 1]]) + ref.entropy(S[:, [0, 4]]), abs=1e-12)


def test_paper_setting_twenty_of_sixty_six_pairs():
    S = _stream(500, 12, 0)
    est = estimators.get("pairwise", estimator="binned", pairs=20, seed=0, bins=10, range=(-1, 1))
    pi = est.predictive_information(S)
    assert len(est.pairs_) == 20 and math.isfinite(pi) and pi > 0


# -- errors ------------------------------------------------------------------------------
def test_too_many_pairs_names_the_maximum():
    est = PairwiseEstimator(pairs=11, bins=4)
    with pytest.raises(ValueError, match="maximum is 10"):
        est.entropy(_stream(50, 5, 0))


@pytest.mark.parametrize(
    "pairs, exc, word",
    [
        (0, ValueError, "pairs"),
        (2.5, TypeError, "pairs"),
        ("some", ValueError, "pairs"),
        ([], ValueError, "pairs"),
        ([(0, 0)], ValueError, "itself"),
        ([(0, 1), (1, 0)], ValueError, "repeats"),
        ([(0, 1, 2)], ValueError, r"pairs\[0\]"),
        ([(0, -1)], ValueError, r"pairs\[0\]\[1\]"),
    ],
)
def test_bad_pairs(pairs, exc, word):
    with pytest.raises(exc, match=word):
        PairwiseEstimator(pairs=pairs)


def test_bad_data_and_params():
    est = PairwiseEstimator(pairs=1, bins=4)
    with pytest.raises(ValueError, match="at least 2 columns"):
        est.entropy(np.arange(10.0))
    with pytest.raises(ValueError, match="same number of columns"):
        est.mutual_information(np.zeros((10, 2)), np.zeros((10, 3)))
    with pytest.raises(ValueError, match="column 5"):
        PairwiseEstimator(pairs=[(0, 5)]).entropy(np.zeros((10, 3)))
    with pytest.raises(ValueError, match="pass normalise=True to pairwise"):
        PairwiseEstimator(estimator=estimators.get("binned", bins=4, normalise=True))
    with pytest.raises(ValueError, match="finite alphabet"):
        PairwiseEstimator(estimator="ksg", normalise=True)
    with pytest.raises(TypeError, match="normalise"):
        PairwiseEstimator(normalise="yes")
    with pytest.raises(TypeError, match="redraw"):
        PairwiseEstimator(redraw="yes")
    with pytest.raises(ValueError, match="seed"):
        PairwiseEstimator(seed=-1)
    with pytest.raises(estimators.UnknownNameError):
        PairwiseEstimator(estimator="nope")


def test_params_round_trip():
    est = estimators.get("pairwise", pairs=[(0, 1)], bins=10, range=(-1, 1))
    params = est.get_params()
    assert params == {
        "estimator": "binned",
        "pairs": [(0, 1)],
        "seed": 0,
        "redraw": False,
        "base": 2,
        "normalise": False,
        "bins": 10,
        "range": (-1, 1),
    }
    assert PairwiseEstimator(**params).get_params() == params


# -- block PI, local values, significance --------------------------------------------------
def test_block_pi_is_embedded_per_pair():
    S = _stream(300, 4, 5)
    est = PairwiseEstimator(pairs=3, bins=5, range=(-4.0, 4.0), base="e")
    ref = BinnedEstimator(bins=5, range=(-4.0, 4.0), base="e")
    got = est.predictive_information(S, past=2, future=2)
    want = sum(ref.predictive_information(S[:, list(p)], past=2, future=2) for p in est.pairs_)
    assert got == pytest.approx(want, abs=1e-12)


def test_local_values_sum_over_pairs():
    S = _stream(300, 5, 6)
    est = PairwiseEstimator(pairs=4, bins=6, base="e")
    ref = BinnedEstimator(bins=6, base="e")
    lpi = est.local_predictive_information(S)
    want = sum(ref.local_predictive_information(S[:, list(p)]) for p in est.pairs_)
    np.testing.assert_allclose(lpi, want, atol=1e-12)
    assert lpi.mean() == pytest.approx(est.predictive_information(S), abs=1e-10)
    lh = est.local_entropy(S)
    assert lh.mean() == pytest.approx(est.entropy(S), abs=1e-10)
    lmi = est.local_mutual_information(S[:-1], S[1:])
    np.testing.assert_allclose(lmi, lpi, atol=1e-12)


def test_significance_keeps_the_tested_pairs():
    S = _stream(200, 8, 7)
    redraw = PairwiseEstimator(pairs=5, redraw=True, bins=4)
    res = redraw.significance("pi", S, n=30)
    tested = list(redraw.pairs_)
    fixed = PairwiseEstimator(pairs=tested, bins=4)
    ref = fixed.significance("pi", S, n=30)
    assert res.estimate == ref.estimate
    np.testing.assert_array_equal(res.null, ref.null)
    assert res.p_value < 0.1  # AR(1) coupling: clearly dependent
    with pytest.raises(NotImplementedError, match="one-step"):
        fixed.significance("pi", S, n=5, past=2)


def test_normalise_divides_the_sum_by_the_pairs_bounds():
    rng = np.random.default_rng(11)
    S = np.cumsum(rng.normal(size=(800, 5)), axis=0)
    S = np.clip(S / np.abs(S).max(), -1, 1)
    raw = PairwiseEstimator(pairs=6, bins=8, range=(-1, 1), base="e")
    nrm = PairwiseEstimator(pairs=6, bins=8, range=(-1, 1), normalise=True)
    bound = 6 * np.log(8 * 8)
    assert nrm.predictive_information(S) == pytest.approx(
        raw.predictive_information(S) / bound, rel=1e-12
    )
    assert nrm.entropy(S) == pytest.approx(raw.entropy(S) / bound, rel=1e-12)
    assert 0 < nrm.predictive_information(S) <= nrm.entropy(S) <= 1
    assert nrm.get_params()["normalise"] is True
