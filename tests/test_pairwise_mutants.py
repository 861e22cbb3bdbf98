"""Pairwise tests that kill the mutants tests/test_pairwise.py lets survive.

From a mutmut run over infomotiv/estimators/pairwise.py (scripts/mutation.py est-pairwise,
2026-12-23): the trial paths of PI, local PI and AIS (pooled trials, the unit, normalise),
the drawn pairs and their seeds, per-sensor specs of one entry, the fast path's conditions
(bias correction, circular columns, overflowing spans), error messages naming the parameter,
documented defaults and the undersampling warnings' text, numbers and place. Survivors and
what became of each in docs/testing.md. Each expected value is stated here: a hand value, the
class docstring's rule, or plug-in entropies/MIs counted with numpy (tests/reference.py),
never the code under test.
"""

from __future__ import annotations

import math
import warnings
from itertools import combinations

import numpy as np
import pytest

from infomotiv.estimators.base import UndersamplingWarning
from infomotiv.estimators.binned import BinnedEstimator
from infomotiv.estimators.pairwise import PairwiseEstimator

from .caller import points_at_caller
from .reference import bin_columns, plugin_entropy, plugin_mi

LN2 = math.log(2)


def _stream(T: int, d: int, seed: int) -> np.ndarray:
    """A coupled AR(1) stream of d sensors, clipped to (-3, 3)."""
    rng = np.random.default_rng(seed)
    S = np.zeros((T, d))
    for t in range(1, T):
        S[t] = 0.7 * S[t - 1] + 0.3 * np.roll(S[t - 1], 1) + rng.normal(size=d)
    return np.clip(S, -2.99, 2.99)


def _pair_codes(A: np.ndarray, k: int, l: int, bins, lo=-3.0, hi=3.0) -> np.ndarray:
    """One integer per row for the pair (k, l): the two columns' bins, mixed radix."""
    b = np.broadcast_to(np.asarray(bins), (A.shape[1],))
    c = bin_columns(A[:, [k, l]], [b[k], b[l]], lo, hi)
    return c[:, 0] * b[l] + c[:, 1]


def _local_mi(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """log p(a, b) / (p(a) p(b)) per row (nats), probabilities counted with np.unique."""
    n = len(a)

    def p(x):
        _, inv, cnt = np.unique(x, axis=0, return_inverse=True, return_counts=True)
        return cnt[inv.ravel()] / n

    return np.log(p(np.column_stack([a, b])) / (p(a) * p(b)))


def _drawn(d: int, n: int, seed) -> list[tuple[int, int]]:
    """The documented draw: n of the d(d-1)/2 pairs (lexicographic order), without
    replacement, from np.random.default_rng(seed), in sorted order."""
    every = list(combinations(range(d), 2))
    pick = np.sort(np.random.default_rng(seed).choice(len(every), size=n, replace=False))
    return [every[i] for i in pick]


# -- trials: each pair's measure pools the trials; the sum is in the estimator's unit --------


def _trials(seed=0):
    return [_stream(T, 4, seed + i) for i, T in enumerate((120, 90, 150))]


def _pooled_pi(trials, pairs, lag, bins=5):
    """sum over pairs of the plug-in MI (nats) of the pooled (code(t), code(t + lag))."""
    total = 0.0
    for k, l in pairs:
        cs = [_pair_codes(t, k, l, bins) for t in trials]
        a = np.concatenate([c[:-lag] for c in cs])
        b = np.concatenate([c[lag:] for c in cs])
        total += plugin_mi(a, b)
    return total


def _pooled_local_pi(trials, pairs, lag, bins=5):
    """Per trial: the sum over pairs of the pooled local MI of (code(t), code(t + lag))."""
    out = [np.zeros(len(t) - lag) for t in trials]
    for k, l in pairs:
        cs = [_pair_codes(t, k, l, bins) for t in trials]
        loc = _local_mi(
            np.concatenate([c[:-lag] for c in cs]), np.concatenate([c[lag:] for c in cs])
        )
        cuts = np.cumsum([len(c) - lag for c in cs])[:-1]
        for o, v in zip(out, np.split(loc, cuts), strict=True):
            o += v
    return out


def test_trials_pi_pools_each_pair_and_is_in_bits():
    trials = _trials()
    est = PairwiseEstimator(pairs=3, bins=5, range=(-3.0, 3.0), seed=2)
    got = est.predictive_information(trials, lag=2)
    assert got == pytest.approx(_pooled_pi(trials, est.pairs_, 2) / LN2, rel=1e-12)


def test_trials_local_pi_pools_each_pair_per_trial():
    trials = _trials(5)
    est = PairwiseEstimator(pairs=3, bins=5, range=(-3.0, 3.0), seed=1)
    got = est.local_predictive_information(trials, lag=2, past=1, future=1)
    want = _pooled_local_pi(trials, est.pairs_, 2)
    assert isinstance(got, list) and len(got) == 3
    for g, w in zip(got, want, strict=True):
        np.testing.assert_allclose(g, w / LN2, atol=1e-10)


def test_trials_ais_and_local_ais_are_the_lag_one_pair_sums():
    """AIS with k = tau = 1 of a pair is I((S_k, S_l)(t - 1) ; (S_k, S_l)(t))."""
    trials = _trials(9)
    est = PairwiseEstimator(pairs=4, bins=5, range=(-3.0, 3.0), seed=4)
    ais = est.active_information_storage(trials)
    assert ais == pytest.approx(_pooled_pi(trials, est.pairs_, 1) / LN2, rel=1e-12)
    local = est.local_active_information_storage(trials)
    for g, w in zip(local, _pooled_local_pi(trials, est.pairs_, 1), strict=True):
        np.testing.assert_allclose(g, w / LN2, atol=1e-10)


def test_one_array_ais_and_local_ais_are_arrays_of_the_pair_sums():
    S = _stream(200, 4, 3)
    est = PairwiseEstimator(pairs=3, bins=5, range=(-3.0, 3.0))
    assert est.active_information_storage(S) == pytest.approx(
        _pooled_pi([S], est.pairs_, 1) / LN2, rel=1e-12
    )
    local = est.local_active_information_storage(S)
    assert isinstance(local, np.ndarray) and local.shape == (199,)
    np.testing.assert_allclose(local, _pooled_local_pi([S], est.pairs_, 1)[0] / LN2, atol=1e-10)


def test_trials_normalised_pi_divides_by_the_pairs_bounds():
    trials = _trials(2)
    est = PairwiseEstimator(pairs=3, bins=5, range=(-3.0, 3.0), normalise=True)
    got = est.predictive_information(trials, lag=1)
    assert got == pytest.approx(_pooled_pi(trials, est.pairs_, 1) / (3 * math.log(25)), rel=1e-12)


def test_normalised_ais_with_per_sensor_bins_divides_by_log_bk_bl():
    """Two sensors with 3 and 5 bins: the one pair's bound is log(3 * 5). (With more than
    two sensors, per-sensor bins and normalise=True are refused at construction: the inner
    estimator's alphabet check sees d entries for a pair's 2 columns; see docs/testing.md.)"""
    S = _stream(400, 2, 8)
    est = PairwiseEstimator(pairs="all", bins=[3, 5], range=(-3.0, 3.0), normalise=True)
    c = _pair_codes(S, 0, 1, [3, 5])
    want = plugin_mi(c[:-1], c[1:]) / math.log(15)
    assert est.active_information_storage(S) == pytest.approx(want, rel=1e-12)
    assert est.predictive_information([S[:200], S[200:]]) == pytest.approx(
        plugin_mi(np.r_[c[:199], c[200:-1]], np.r_[c[1:200], c[201:]]) / math.log(15), rel=1e-12
    )


def test_single_array_local_pi_with_blocks_passes_lag_past_and_future():
    S = _stream(300, 4, 6)
    est = PairwiseEstimator(pairs=2, bins=4, range=(-3.0, 3.0), base="e")
    ref = BinnedEstimator(bins=4, range=(-3.0, 3.0), base="e")
    for lag, past, future in ((2, 2, 1), (2, 1, 2)):
        got = est.local_predictive_information(S, lag=lag, past=past, future=future)
        want = sum(
            ref.local_predictive_information(S[:, list(p)], lag=lag, past=past, future=future)
            for p in est.pairs_
        )
        np.testing.assert_allclose(got, want, atol=1e-12)


# -- the drawn pairs and their seeds -----------------------------------------------------------


def test_fixed_draw_is_the_documented_draw_from_the_seed():
    for d, n, seed in ((7, 5, 3), (12, 20, 0), (5, 10, 1)):
        est = PairwiseEstimator(pairs=n, seed=seed, bins=4)
        assert est.draw_pairs(d) == _drawn(d, n, seed)
        est.entropy(_stream(50, d, 0))
        assert est.pairs_ == _drawn(d, n, seed)


def test_redraw_call_c_draws_from_seed_and_c():
    S = _stream(60, 6, 1)
    est = PairwiseEstimator(pairs=4, seed=7, redraw=True, bins=3)
    assert est.draw_pairs(6) == _drawn(6, 4, [7, 0])
    for c in range(3):
        est.entropy(S)
        assert est.pairs_ == _drawn(6, 4, [7, c])


def test_defaults_twenty_pairs_and_none_used_yet():
    est = PairwiseEstimator()
    assert est.pairs == 20 and est.get_params()["pairs"] == 20
    assert est.pairs_ == []
    assert len(est.draw_pairs(12)) == 20
    with pytest.raises(ValueError, match=r"pairs=20 is more than the 15 distinct pairs"):
        est.draw_pairs(6)


def test_pairs_after_a_significance_test_are_drawn_again():
    S = _stream(150, 5, 2)
    est = PairwiseEstimator(pairs=3, bins=4, range=(-3.0, 3.0), base="e")
    est.significance("pi", S, n=5)
    T = _stream(150, 6, 3)
    h = est.entropy(T)
    assert est.pairs_ == _drawn(6, 3, 0)
    want = sum(plugin_entropy(_pair_codes(T, k, l, 4)) for k, l in est.pairs_)
    assert h == pytest.approx(want, rel=1e-12)


# -- per-sensor specs of one entry, ndarray specs, circular columns ----------------------------


def test_one_entry_per_sensor_bins_are_for_every_sensor():
    S = _stream(300, 4, 4)
    for bins in ([5], (5,), np.array([5])):
        est = PairwiseEstimator(pairs="all", bins=bins, range=(-3.0, 3.0), base="e")
        want = sum(plugin_entropy(_pair_codes(S, k, l, 5)) for k, l in est.draw_pairs(4))
        assert est.entropy(S) == pytest.approx(want, rel=1e-12)


def test_ndarray_per_sensor_bins_are_per_sensor():
    S = _stream(300, 4, 4)
    bins = np.array([3, 5, 7, 4])
    est = PairwiseEstimator(pairs="all", bins=bins, range=(-3.0, 3.0), base="e")
    want = sum(plugin_entropy(_pair_codes(S, k, l, bins)) for k, l in est.draw_pairs(4))
    assert est.entropy(S) == pytest.approx(want, rel=1e-12)


def _circular_codes(v, b, lo, hi):
    """The binned notes' circular rule: k = floor(mod(v - lo + P / (2 b), P) * (b / P))."""
    P = hi - lo
    return np.clip(np.floor(np.mod(v - lo + P / (2 * b), P) * (b / P)), 0, b - 1).astype(int)


def test_circular_columns_are_folded_not_clipped():
    """Data in [0, 3) with range (0, 1): a circular column bins v mod 1, a plain one clips."""
    S = np.random.default_rng(5).uniform(0, 3, size=(300, 3))
    circ = [True, False, True]
    for circular in (True, circ):
        est = PairwiseEstimator(pairs="all", bins=4, range=(0.0, 1.0), circular=circular)
        flags = [circular] * 3 if circular is True else circ
        want = 0.0
        for k, l in est.draw_pairs(3):
            c = []
            for j in (k, l):
                if flags[j]:
                    c.append(_circular_codes(S[:, j], 4, 0.0, 1.0))
                else:
                    c.append(bin_columns(S[:, j], 4, 0.0, 1.0)[:, 0])
            want += plugin_entropy(np.column_stack(c))
        assert est.entropy(S) == pytest.approx(want / LN2, rel=1e-12)


def test_bias_correction_is_applied_per_pair():
    """Miller-Madow: H_ML + (m - 1) / (2n), m the occupied cells of the pair."""
    S = _stream(80, 4, 7)
    est = PairwiseEstimator(pairs="all", bins=3, range=(-3.0, 3.0), correction="miller-madow")
    want = 0.0
    for k, l in est.draw_pairs(4):
        c = _pair_codes(S, k, l, 3)
        want += plugin_entropy(c) + (len(np.unique(c)) - 1) / (2 * len(c))
    assert est.entropy(S) == pytest.approx(want / LN2, rel=1e-12)


def test_fixed_range_takes_the_one_call_fast_path(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("inner hook called: not the one-call fast path")

    for hook in ("_entropy", "_mutual_information", "_predictive_information"):
        monkeypatch.setattr(BinnedEstimator, hook, boom)
    S = _stream(200, 5, 0)
    est = PairwiseEstimator(pairs=6, bins=8, range=(-3.0, 3.0))
    est.entropy(S)
    est.predictive_information(S)
    est.mutual_information(S, S)


# -- spans beyond a float: the loop halves them, silently ------------------------------------


def _wide(seed):
    return np.random.default_rng(seed).uniform(-1, 1, size=(200, 3)) * 1e308


def test_overflowing_spans_take_the_loop_without_a_runtime_warning():
    X, Y = _wide(1), _stream(200, 3, 2)
    est = PairwiseEstimator(pairs="all", bins=4, base="e")
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        h = est.entropy(X)
        mi = est.mutual_information(X, Y)
    lo, hi = X.min(axis=0) / 2, X.max(axis=0) / 2  # the same bins on half the values
    c = bin_columns(X / 2, 4, lo, hi)
    cy = bin_columns(Y, 4, Y.min(axis=0), Y.max(axis=0))
    want_h = want_mi = 0.0
    for k, l in combinations(range(3), 2):
        want_h += plugin_entropy(c[:, [k, l]])
        want_mi += plugin_mi(c[:, [k, l]], cy[:, [k, l]])
    assert h == pytest.approx(want_h, rel=1e-12)
    assert mi == pytest.approx(want_mi, rel=1e-12)


# -- integers beyond 2**53 ---------------------------------------------------------------------


def test_huge_integers_are_shifted_exactly_or_refused_with_a_fixed_range():
    small = np.random.default_rng(3).integers(0, 4, size=(100, 3))
    X = small.astype(np.int64) + 2**60
    est = PairwiseEstimator(pairs="all", bins=4, base="e")
    want = sum(plugin_entropy(small[:, [k, l]]) for k, l in combinations(range(3), 2))
    assert est.entropy(X) == pytest.approx(want, rel=1e-12)
    fixed = PairwiseEstimator(pairs="all", bins=4, range=(0.0, 4.0))
    with pytest.raises(ValueError, match=r"^x holds integers beyond 2\*\*53"):
        fixed.entropy(X)


def test_two_samples_are_enough():
    """Two distinct rows: every pair's entropy is 1 bit."""
    X = np.array([[0.0, 1.0, 2.0], [1.0, 0.0, 3.0]])
    assert PairwiseEstimator(pairs="all", bins=4).entropy(X) == pytest.approx(3.0)


# -- error messages name the parameter and the argument ---------------------------------------


@pytest.mark.parametrize(
    ("kw", "exc", "text"),
    [
        ({"pairs": []}, ValueError, "pairs must not be an empty list"),
        ({"pairs": [("a", 1)]}, TypeError, "pairs[0][0] must be an integer, got 'a'"),
        ({"pairs": [(-1, 2)]}, ValueError, "pairs[0][0] must be >= 0, got -1"),
        ({"pairs": 0}, ValueError, "pairs must be >= 1, got 0"),
        ({"seed": -1}, ValueError, "seed must be >= 0, got -1"),
        (
            {"estimator": "ksg", "normalise": True},
            ValueError,
            "normalise=True needs an inner estimator with a finite alphabet; KSGEstimator has none",
        ),
    ],
)
def test_constructor_messages(kw, exc, text):
    with pytest.raises(exc) as info:
        PairwiseEstimator(**kw)
    assert str(info.value) == text


def test_column_out_of_range_names_the_argument():
    S = _stream(100, 3, 1)
    est = PairwiseEstimator(pairs=[(0, 3)], bins=4)
    calls = {
        "x": [
            lambda: est.entropy(S),
            lambda: est.mutual_information(S, S),
            lambda: est.local_entropy(S),
            lambda: est.local_mutual_information(S, S),
        ],
        "s": [
            lambda: est.predictive_information(S, past=2),
            lambda: est.local_predictive_information(S, past=2),
            lambda: est.active_information_storage(S),
            lambda: est.predictive_information([S, S]),
        ],
    }
    for what, fns in calls.items():
        for fn in fns:
            with pytest.raises(ValueError) as info:
                fn()
            assert str(info.value) == f"pairs use column 3 but {what} has 3 columns (0..2)"


def test_trials_of_unequal_columns_name_s():
    S = _stream(100, 3, 1)
    with pytest.raises(ValueError, match=r"^s: trial 1 has 2 column\(s\) but trial 0 has 3"):
        PairwiseEstimator(bins=4, pairs=1).active_information_storage([S, S[:, :2]])


def test_one_column_message():
    with pytest.raises(ValueError) as info:
        PairwiseEstimator(bins=4).entropy(_stream(50, 2, 0)[:, :1])
    assert str(info.value).endswith("got 1; for one column use the inner estimator directly")


def test_mi_column_mismatch_and_block_significance_messages():
    S = _stream(100, 3, 1)
    est = PairwiseEstimator(pairs=1, bins=4)
    with pytest.raises(ValueError, match=r"^pairwise mutual information pairs column k of x "):
        est.mutual_information(S, S[:, :2])
    with pytest.raises(NotImplementedError) as info:
        est.significance("pi", S, n=5, future=2)
    want = "pairwise significance supports the one-step PI only (past=1, future=1)"
    assert str(info.value) == want


# -- undersampling warnings: text, numbers and place -------------------------------------------


def _warned(fn):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        fn()
    return [x for x in w if issubclass(x.category, UndersamplingWarning)]


@pytest.mark.parametrize(
    ("measure", "bins", "under", "over", "text"),
    [
        ("entropy", 8, 50, 70, "entropy (per pair): 50 samples for 64"),
        ("mutual_information", 3, 80, 82, "mutual_information (per pair): 80 samples for 81"),
        # one pair fewer than samples (lag 1); the warning once pointed into pairwise.py
        ("predictive_information", 3, 81, 83,
         "predictive_information (per pair): 80 samples for 81"),
    ],
)  # fmt: skip
def test_undersampling_warning_per_pair_cells_and_place(measure, bins, under, over, text):
    """A pair's joint cells (bins^2, bins^4 for MI and PI) against the samples: one
    warning, at the caller, below the cells; none above."""
    est = PairwiseEstimator(pairs="all", bins=bins)

    def call(T):
        args = (_stream(T, 3, 0), _stream(T, 3, 1)) if measure == "mutual_information" else (
            _stream(T, 3, 0),)  # fmt: skip
        return lambda: getattr(est, measure)(*args)

    w = _warned(call(under))
    assert len(w) == 1
    assert str(w[0].message).startswith(f"pairwise {text} possible joint cells; ")
    assert points_at_caller(w[0], __file__)
    assert _warned(call(over)) == []


def test_ais_significance_is_refused_by_name():
    """Not a TypeError from a hook's signature: the NotImplementedError that says what
    pairwise does not support."""
    est = PairwiseEstimator(pairs="all", bins=3)
    with pytest.raises(NotImplementedError, match="^pairwise: significance of AIS"):
        est.significance("ais", _stream(200, 3, 0), n=5)


def test_ais_passes_k_and_tau_with_tau_one_by_default():
    """Against the binned estimator's AIS of each pair's two columns, summed."""
    S = _stream(300, 4, 12)
    est = PairwiseEstimator(pairs=3, bins=3, range=(-3.0, 3.0))
    ref = BinnedEstimator(bins=3, range=(-3.0, 3.0))
    for kw in ({"k": 2}, {"k": 2, "tau": 2}):
        got = est.active_information_storage(S, **kw)
        want = sum(ref.active_information_storage(S[:, list(p)], **kw) for p in est.pairs_)
        assert got == pytest.approx(want, rel=1e-12)
        local = est.local_active_information_storage(S, **kw)
        want_local = sum(
            ref.local_active_information_storage(S[:, list(p)], **kw) for p in est.pairs_
        )
        np.testing.assert_allclose(local, want_local, atol=1e-12)


@pytest.mark.parametrize(
    ("d", "exc", "text"),
    [
        (-1, ValueError, "d must be >= 0, got -1"),
        ("a", TypeError, "d must be an integer, got 'a'"),
        (
            0,
            ValueError,
            "pairwise needs the data with at least 2 columns (sensors), got 0; "
            "for one column use the inner estimator directly",
        ),
    ],
)
def test_draw_pairs_messages(d, exc, text):
    with pytest.raises(exc) as info:
        PairwiseEstimator(bins=4).draw_pairs(d)
    assert str(info.value) == text


def test_set_measures_are_refused_with_a_pointer_to_the_inner_estimator():
    S = _stream(100, 3, 1)
    est = PairwiseEstimator(pairs=2, bins=3)
    want = (
        "pairwise sums over sensor pairs; measures over sets of variables (total "
        "correlation, dual total correlation, O-information) need the inner estimator"
    )
    for fn in (est.total_correlation, est.dual_total_correlation, est.local_o_information):
        with pytest.raises(NotImplementedError) as info:
            fn(S)
        assert str(info.value) == want


def test_normalise_with_per_sensor_bins_for_four_sensors():
    """normalise=True with one bin count per sensor (d = 4): the sum over the pairs of
    plug-in PI divided by the sum of the pairs' log |S_k x S_l| (it once refused to be
    constructed: its alphabet probe had two columns against four bin counts)."""
    bins = [2, 3, 4, 5]
    S = _stream(400, 4, 5)
    est = PairwiseEstimator(pairs="all", bins=bins, range=(-3.0, 3.0), normalise=True)
    raw = PairwiseEstimator(pairs="all", bins=bins, range=(-3.0, 3.0))
    pairs = [(k, l) for k in range(4) for l in range(k + 1, 4)]
    log_alphabet = sum(math.log2(bins[k] * bins[l]) for k, l in pairs)  # raw PI in bits
    assert est.predictive_information(S) == pytest.approx(
        raw.predictive_information(S) / log_alphabet, rel=1e-12
    )
