"""Gaussian and KSG tests that kill the mutants the other estimator tests let survive.

From mutmut runs over infomotiv/estimators/gaussian.py and ksg.py (scripts/mutation.py
est-gaussian, est-ksg, 2026-12-23): the argument a singular-covariance error names, the
jitter streams of local values, block PI, AIS and trials (``noise > 0``), the noise-free
estimator of embedded arrays, the too-few-samples error of a local TE, and the measures
over sets of variables (TC, DTC, O-information), which no KSG test reached. Each expected
value is stated here: the docstring's jitter (``A + noise * std(A) * N(0, 1)`` from
``default_rng([seed, stream])``, x, y, z streams 0, 1, 2, a series stream 0), an embedding
built by hand, or neighbour counts by brute force written in the test, never the code
under test's own output.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.special import digamma

from infomotiv.estimators.gaussian import GaussianEstimator
from infomotiv.estimators.ksg import KSGEstimator

# -- gaussian.py --

A10 = np.arange(10.0)
Z10 = np.random.default_rng(0).normal(size=10)
SINGULAR = np.column_stack([A10, np.ones(10)])


@pytest.mark.parametrize(
    ("measure", "args", "name"),
    [("entropy", (SINGULAR,), "x"), ("local_entropy", (SINGULAR,), "x"),
     ("local_mutual_information", (A10, 2 * A10), "(x, y)"),
     ("local_conditional_mutual_information", (A10, 2 * A10, Z10), "(x, y, z)")],
)  # fmt: skip
def test_singular_covariance_error_names_the_argument(measure, args, name):
    """The error starts with the argument whose covariance is singular (the joint one
    where a marginal is fine: a copy of x in y)."""
    with pytest.raises(ValueError, match="^" + re.escape(name) + " has a constant column"):
        getattr(GaussianEstimator(), measure)(*args)


# -- ksg.py --


def jitter(A: np.ndarray, noise: float, seed: int, stream: int) -> np.ndarray:
    """The documented jitter: Gaussian noise of std ``noise * std(column)``."""
    A = np.asarray(A, dtype=float)
    A = A.reshape(A.shape[0], -1)
    rng = np.random.default_rng([seed, stream])
    return A + noise * A.std(axis=0) * rng.standard_normal(A.shape)


def _tied(n: int, seed: int) -> np.ndarray:
    """Coarse data (many ties), where the jitter changes the neighbours."""
    return np.round(np.random.default_rng(seed).normal(size=(n, 1)), 1)


def test_local_mutual_information_jitters_x_and_y_with_streams_0_and_1():
    x = _tied(300, 1)
    y = np.round(x + np.random.default_rng(2).normal(size=(300, 1)), 1)
    got = KSGEstimator(noise=0.5, seed=3).local_mutual_information(x, y)
    ref = KSGEstimator().local_mutual_information(jitter(x, 0.5, 3, 0), jitter(y, 0.5, 3, 1))
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)


def test_local_conditional_mutual_information_jitters_x_y_z_with_streams_0_1_2():
    z = _tied(300, 4)
    x = np.round(z + np.random.default_rng(5).normal(size=(300, 1)), 1)
    y = np.round(x + z + np.random.default_rng(6).normal(size=(300, 1)), 1)
    got = KSGEstimator(noise=0.5, seed=7).local_conditional_mutual_information(x, y, z)
    ref = KSGEstimator().local_conditional_mutual_information(
        jitter(x, 0.5, 7, 0), jitter(y, 0.5, 7, 1), jitter(z, 0.5, 7, 2)
    )
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)


def _series(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    s = np.zeros(n)
    for t in range(1, n):
        s[t] = 0.7 * s[t - 1] + rng.normal()
    return np.round(s, 1)


def test_block_predictive_information_jitters_the_series_with_stream_0():
    s = _series(300, 8)
    got = KSGEstimator(noise=0.5, seed=9).predictive_information(s, past=2, future=2)
    ref = KSGEstimator().predictive_information(jitter(s, 0.5, 9, 0), past=2, future=2)
    assert got == pytest.approx(ref, rel=0, abs=1e-12)


def _ais_reference(s: np.ndarray, k: int) -> float:
    """AIS with tau = 1 as the KSG MI of the embedding built by hand: (x_{t-k+1}, ..., x_t)
    against x_{t+1}."""
    s = np.asarray(s, dtype=float).ravel()
    n = s.shape[0] - k
    past = np.column_stack([s[j : j + n] for j in range(k)])
    return KSGEstimator().mutual_information(past, s[k : k + n])


def test_ais_of_one_series_is_the_mi_of_its_embedding():
    s = _series(300, 10)
    assert KSGEstimator().active_information_storage(s, k=2) == pytest.approx(
        _ais_reference(s, 2), rel=0, abs=1e-12
    )


@pytest.mark.parametrize("noise", [0.5, 1.0])
def test_ais_jitters_the_series_once_before_the_embedding(noise):
    """noise = 1.0 too: the embedded arrays are measured without a second jitter."""
    s = _series(300, 11)
    got = KSGEstimator(noise=noise, seed=12).active_information_storage(s, k=2)
    assert got == pytest.approx(_ais_reference(jitter(s, noise, 12, 0), 2), rel=0, abs=1e-12)


@pytest.mark.parametrize("lengths", [(120, 90), (120, 90, 150)])
def test_ais_of_trials_jitters_their_concatenation_once(lengths):
    """Two and three trials of different lengths: one jitter over all their rows (stream
    0), cut back into the trials; AIS pools the embedded pairs of every trial."""
    trials = [_series(n, 13 + n) for n in lengths]
    noise, seed = 1.0, 14
    cat = jitter(np.concatenate(trials), noise, seed, 0).ravel()
    jittered = np.split(cat, np.cumsum(lengths)[:-1])
    k = 2
    past = np.vstack([np.column_stack([t[j : j + t.size - k] for j in range(k)]) for t in jittered])
    nxt = np.concatenate([t[k:] for t in jittered])
    ref = KSGEstimator().mutual_information(past, nxt)
    got = KSGEstimator(noise=noise, seed=seed).active_information_storage(trials, k=k)
    assert got == pytest.approx(ref, rel=0, abs=1e-12)


def test_local_transfer_entropy_too_few_rows_names_the_embedding():
    x = np.random.default_rng(15).normal(size=5)
    with pytest.raises(ValueError, match="needs at least 5 samples in the transfer-entropy emb"):
        KSGEstimator(k=4).local_transfer_entropy(x, x[::-1].copy())


# -- measures over sets of variables, against brute-force neighbour counts --------------


def _brute_set_terms(X: np.ndarray, groups: list[list[int]], k: int, standardise: bool):
    """Per-point TC and DTC terms in nats (the _set_measures docstring's formulas) with
    eps_i the k-th max-norm distance in the joint space and strict counts, by brute force."""
    X = np.asarray(X, dtype=float)
    if standardise:
        X = (X - X.mean(axis=0)) / X.std(axis=0)
    n, m = X.shape[0], len(groups)

    def dist(cols):
        D = np.abs(X[:, None, cols] - X[None, :, cols]).max(axis=2)
        np.fill_diagonal(D, np.inf)
        return D

    eps = np.sort(dist(list(range(X.shape[1]))), axis=1)[:, k - 1]
    every = [c for g in groups for c in g]

    def counts(cols):
        return (dist(cols) < eps[:, None]).sum(axis=1)

    tc = (m - 1) * digamma(n) + digamma(k) - sum(digamma(counts(g) + 1.0) for g in groups)
    rest = [[c for c in every if c not in g] for g in groups]
    dtc = digamma(n) + (m - 1) * digamma(k) - sum(digamma(counts(r) + 1.0) for r in rest)
    return tc, dtc


def _set_data(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=n)
    b = a + rng.normal(size=n)
    c = rng.normal(size=n)
    d = 3.0 * (b - c) + rng.normal(size=n)
    return np.column_stack([a, 10.0 * b, c, d])


@pytest.mark.parametrize("groups", [None, [[0], [1, 2], [3]]])
@pytest.mark.parametrize("k", [1, 3])
def test_set_measures_equal_brute_force_counts(groups, k):
    X = _set_data(80, 16)
    G = [[j] for j in range(4)] if groups is None else groups
    tc, dtc = _brute_set_terms(X, G, k, standardise=True)
    est = KSGEstimator(k=k, base="e")
    assert est.total_correlation(X, groups) == pytest.approx(tc.mean(), abs=1e-10)
    assert est.dual_total_correlation(X, groups) == pytest.approx(dtc.mean(), abs=1e-10)
    assert est.o_information(X, groups) == pytest.approx((tc - dtc).mean(), abs=1e-10)
    local_tc = est.local_total_correlation(X, groups)
    assert isinstance(local_tc, np.ndarray) and local_tc.shape == (80,)  # one series: one array
    np.testing.assert_allclose(local_tc, tc, atol=1e-10)
    np.testing.assert_allclose(est.local_dual_total_correlation(X, groups), dtc, atol=1e-10)
    np.testing.assert_allclose(est.local_o_information(X, groups), tc - dtc, atol=1e-10)


def test_set_measures_in_bits_and_in_the_raw_metric():
    X = _set_data(60, 17)
    G = [[j] for j in range(4)]
    tc, dtc = _brute_set_terms(X, G, 4, standardise=False)
    est = KSGEstimator(standardise=False)  # k = 4, bits
    assert est.total_correlation(X) == pytest.approx(tc.mean() / math.log(2), abs=1e-10)
    assert est.o_information(X) == pytest.approx((tc - dtc).mean() / math.log(2), abs=1e-10)


def test_local_set_measures_of_trials_are_split_per_trial():
    X = _set_data(100, 18)
    tc, _ = _brute_set_terms(X, [[j] for j in range(4)], 4, standardise=True)
    got = KSGEstimator(base="e").local_total_correlation([X[:30], X[30:55], X[55:]])
    assert [g.shape for g in got] == [(30,), (25,), (45,)]
    np.testing.assert_allclose(np.concatenate(got), tc, atol=1e-10)


def test_set_measures_too_few_samples_name_x():
    X = _set_data(4, 22)
    with pytest.raises(ValueError, match="^k=4 needs at least 5 samples in x, got 4$"):
        KSGEstimator().total_correlation(X)


def test_set_measures_with_copies_fall_back_to_the_chain_rule():
    """Exact copies (eps = 0): TC by the chain rule of KSG MI, I(X1; X2) + I((X1, X2); X3)."""
    rng = np.random.default_rng(19)
    X = np.round(rng.normal(size=(200, 3)), 0)
    X[:, 2] = np.round(X[:, 0] + X[:, 1] + rng.normal(size=200), 0)
    est = KSGEstimator(base="e")
    with pytest.warns(UserWarning, match="atoms"):
        ref = est.mutual_information(X[:, 0], X[:, 1]) + est.mutual_information(X[:, :2], X[:, 2])
    with pytest.warns(UserWarning, match="atoms"):
        got = est.total_correlation(X)
    assert got == pytest.approx(ref, abs=1e-12)


def test_set_measures_with_copies_fall_back_to_the_chain_rule_of_groups_and_locals():
    """The fallback keeps the groups, and local values stay per point."""
    rng = np.random.default_rng(23)
    X = np.round(rng.normal(size=(200, 3)), 0)
    X[:, 2] = np.round(X[:, 0] + X[:, 1] + rng.normal(size=200), 0)
    est = KSGEstimator(base="e")
    with pytest.warns(UserWarning, match="atoms"):
        ref = est.local_mutual_information(X[:, :2], X[:, 2])
    with pytest.warns(UserWarning, match="atoms"):
        got = est.local_total_correlation(X, [[0, 1], [2]])
    assert isinstance(got, np.ndarray) and got.shape == (200,)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)


def test_set_measures_with_noise_jitter_x_once_with_stream_0():
    X = np.round(_set_data(120, 20), 0)
    G = [[j] for j in range(4)]
    tc, dtc = _brute_set_terms(jitter(X, 1.0, 21, 0), G, 4, standardise=True)
    est = KSGEstimator(noise=1.0, seed=21, base="e")
    assert est.total_correlation(X) == pytest.approx(tc.mean(), abs=1e-10)
    assert est.dual_total_correlation(X) == pytest.approx(dtc.mean(), abs=1e-10)


def test_set_measures_apply_the_theiler_window():
    """TC of two variables is their MI (I(X;Y) = H(X) + H(Y) - H(X,Y)), with the same
    Theiler window: the window must reach TC, DTC and O-information (TC once ignored it)."""
    walk = np.cumsum(np.random.default_rng(3).normal(size=(300, 2)), axis=0)
    est = KSGEstimator(k=4, theiler=10)
    mi = est.mutual_information(walk[:, 0], walk[:, 1])
    assert mi != pytest.approx(KSGEstimator(k=4).mutual_information(walk[:, 0], walk[:, 1]))
    assert est.total_correlation(walk) == pytest.approx(mi, rel=1e-12, abs=1e-12)
    # two variables: DTC = TC, so O-information is 0
    assert est.dual_total_correlation(walk) == pytest.approx(mi, rel=1e-12, abs=1e-12)
    assert est.o_information(walk) == pytest.approx(0.0, abs=1e-12)
    # two trials: the window counts inside each, for TC as for MI
    trials = [walk[:150], walk[150:]]
    mi_t = est.mutual_information([t[:, 0] for t in trials], [t[:, 1] for t in trials])
    assert est.total_correlation(trials) == pytest.approx(mi_t, rel=1e-12, abs=1e-12)
