"""Estimator tests that kill the mutants the other estimator tests let survive.

From mutmut runs over infomotiv/estimators/ (scripts/mutation.py est-*, 2026-12-23):
survivors and what became of each in docs/testing.md. Each expected value is stated
here: a hand table, a docstring's definition recomputed by plain loops, or a closed
form, never the code under test's own output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from infomotiv import estimators

# -- selection.py ------------------------------------------------------------------


def _embedded(trials, k, tau):
    """Pairs (X_t^(k, tau), x_{t+1}) of every trial by plain loops: the past
    (x_{t-(k-1)tau}, ..., x_t) for t = (k-1)tau .. T-2 (pairs never cross trials)."""
    pasts, futures = [], []
    for x in trials:
        x = np.asarray(x, dtype=float).reshape(len(x), -1)
        for t in range((k - 1) * tau, len(x) - 1):
            pasts.append(np.concatenate([x[t - (k - 1 - j) * tau] for j in range(k)]))
            futures.append(x[t + 1])
    return pasts, futures


def _ragwitz_reference(trials, k, tau, nn):
    """The docstring's criterion by brute force: predict each x_{t+1} as the mean
    next value of the nn nearest other embedded pasts (max-norm), then average the
    squared prediction error (its squared Euclidean norm for vector values)."""
    pasts, futures = _embedded(trials, k, tau)
    errors = []
    for i, p in enumerate(pasts):
        dist = [(max(abs(a - b) for a, b in zip(p, q, strict=True)), j)
                for j, q in enumerate(pasts) if j != i]  # fmt: skip
        dist.sort()
        assert dist[nn - 1][0] < dist[nn][0], "a tie at the nn-th neighbour: ambiguous"
        nearest = [j for _, j in dist[:nn]]
        pred = sum(futures[j] for j in nearest) / nn
        errors.append(sum((pred - futures[i]) ** 2))
    return sum(errors) / len(errors)


def _series(n, seed, d=1):
    """A period-7 pattern plus noise. The nearest pasts are then those of the same
    phase, at least 7 steps away: no two pasts that share an entry of x (at most
    (k-1) tau <= 6 steps apart) tie as neighbours, and the neighbours are unambiguous."""
    rng = np.random.default_rng(seed)
    pattern = np.array([0.0, 3.0, 1.0, 5.0, 2.0, 6.0, 4.0])
    x = pattern[np.arange(n) % 7][:, None] * np.arange(1, d + 1) + 0.1 * rng.standard_normal((n, d))
    return x[:, 0] if d == 1 else x


def test_ragwitz_table_is_the_brute_force_prediction_error_with_the_documented_defaults():
    """ks (1, ..., 5), taus (1,), n_neighbours 4, criterion "ragwitz"; the table is
    the mean squared error of the 4 nearest (max-norm, the point excluded) futures."""
    x = _series(50, 1)
    choice = estimators.embedding(x)
    assert choice.criterion == "ragwitz"
    assert choice.ks == (1, 2, 3, 4, 5) and choice.taus == (1,)
    want = np.array([[_ragwitz_reference([x], k, 1, 4)] for k in (1, 2, 3, 4, 5)])
    np.testing.assert_allclose(choice.table, want, rtol=1e-12)
    i = int(np.argmin(want[:, 0]))
    assert (choice.k, choice.tau) == ((1, 2, 3, 4, 5)[i], 1)


@pytest.mark.parametrize("nn", [1, 2, 6])
def test_ragwitz_table_over_delays_and_neighbour_counts(nn):
    """n_neighbours >= 1 (1 allowed); tau spaces the embedded past."""
    x = _series(70, 2)
    choice = estimators.embedding(x, ks=(1, 2, 3), taus=(1, 2, 3), n_neighbours=nn)
    assert choice.ks == (1, 2, 3) and choice.taus == (1, 2, 3)
    want = np.array([[_ragwitz_reference([x], k, tau, nn) for tau in (1, 2, 3)]
                     for k in (1, 2, 3)])  # fmt: skip
    np.testing.assert_allclose(choice.table, want, rtol=1e-12)
    i, j = np.unravel_index(int(np.argmin(want)), want.shape)
    assert (choice.k, choice.tau) == ((1, 2, 3)[i], (1, 2, 3)[j])


def test_ragwitz_of_a_two_column_series_sums_the_squared_errors_of_the_columns():
    x = _series(30, 3, d=2)
    choice = estimators.embedding(x, ks=(1, 2), taus=(1, 2), n_neighbours=3)
    want = [[_ragwitz_reference([x], k, tau, 3) for tau in (1, 2)] for k in (1, 2)]
    np.testing.assert_allclose(choice.table, want, rtol=1e-12)


def test_ragwitz_pools_the_trials_and_skips_the_too_short_ones():
    """A trial with no embedded pair (T = (k-1)tau + 1) is skipped, also when it comes
    first; one with exactly one pair (T = (k-1)tau + 2) still contributes it."""
    a, b = _series(25, 4), _series(19, 5)
    k, tau = 3, 2  # span 4
    too_short, one_pair = _series(5, 6), _series(6, 7)
    trials = [too_short, a, one_pair, b]
    choice = estimators.embedding(trials, ks=(k,), taus=(tau,), n_neighbours=3)
    want = _ragwitz_reference([a, one_pair, b], k, tau, 3)
    assert len(_embedded([too_short], k, tau)[0]) == 0
    assert len(_embedded([one_pair], k, tau)[0]) == 1
    assert choice.table[0, 0] == pytest.approx(want, rel=1e-12)
    # a 3-D array of equal-length trials: the same pooling
    c = np.stack([a[:19, None], b[:, None]])
    choice = estimators.embedding(c, ks=(1, 2), n_neighbours=4)
    want = [[_ragwitz_reference([a[:19], b], kk, 1, 4)] for kk in (1, 2)]
    np.testing.assert_allclose(choice.table, want, rtol=1e-12)


def test_ragwitz_with_repeated_pasts_excludes_one_copy_of_the_point_itself():
    """A period-3 series repeats every embedded past many times, each copy with the
    same future: every prediction is exact, whichever duplicates the search returns
    first (the point itself may not be among them); the tie goes to the first
    candidate."""
    x = np.tile([0.0, 1.0, 2.0], 12)
    choice = estimators.embedding(x, ks=(1, 2, 3))
    np.testing.assert_array_equal(choice.table, np.zeros((3, 1)))
    assert (choice.k, choice.tau) == (1, 1)
    flat = estimators.embedding(np.zeros(20), ks=(2, 1), taus=(3, 1), n_neighbours=4)
    np.testing.assert_array_equal(flat.table, np.zeros((2, 2)))
    assert (flat.k, flat.tau) == (2, 3)


def test_ragwitz_with_just_one_more_point_than_neighbours_is_the_leave_one_out_mean():
    """n_neighbours + 1 embedded points: each prediction is the mean of the others."""
    x = np.array([0.0, 1.0, 3.0, 2.0, 5.0, 4.0])  # k=1: 5 pairs, futures 1, 3, 2, 5, 4
    f = np.array([1.0, 3.0, 2.0, 5.0, 4.0])
    loo = (f.sum() - f) / 4
    choice = estimators.embedding(x, ks=(1,), n_neighbours=4)
    assert choice.table[0, 0] == pytest.approx(np.mean((loo - f) ** 2), rel=1e-12)
    assert np.mean((loo - f) ** 2) == pytest.approx(2 * 25 / 16)  # (5/4)^2 * mean (f - 3)^2


def test_ragwitz_too_few_points_errors():
    # k=2: T=6 gives 4 embedded points of 2 columns, not more than 4 neighbours
    with pytest.raises(
        ValueError,
        match=r"^k=2, tau=1 leaves 4 embedded points, need more than n_neighbours=4$",
    ):
        estimators.embedding(np.arange(6.0), ks=(2,))
    with pytest.raises(ValueError, match=r"^no trial is long enough for k=3, tau=2$"):
        estimators.embedding([np.arange(5.0), np.arange(4.0)], ks=(3,), taus=(2,))


@pytest.mark.parametrize(
    ("kw", "error", "message"),
    [
        ({"criterion": "cao"}, ValueError,
         "criterion must be one of 'ragwitz', 'max-ais'; got 'cao'"),
        ({"ks": ()}, ValueError, "ks must hold at least one candidate"),
        ({"taus": []}, ValueError, "taus must hold at least one candidate"),
        ({"ks": (1, 0)}, ValueError, "ks entry must be >= 1, got 0"),
        ({"taus": (2, -1)}, ValueError, "taus entry must be >= 1, got -1"),
        ({"ks": (1.5,)}, TypeError, "ks entry must be an integer, got 1.5"),
        ({"taus": ("1",)}, TypeError, "taus entry must be an integer, got '1'"),
        ({"n_neighbours": 0}, ValueError, "n_neighbours must be >= 1, got 0"),
        ({"n_neighbours": 2.0}, TypeError, "n_neighbours must be an integer, got 2.0"),
    ],
)  # fmt: skip
def test_embedding_errors_name_the_parameter(kw, error, message):
    with pytest.raises(error) as info:
        estimators.embedding(_series(30, 8), **kw)
    assert str(info.value) == message


def test_a_single_candidate_may_be_a_bare_integer():
    x = _series(30, 9)
    choice = estimators.embedding(x, ks=2, taus=np.int64(3))
    assert choice.ks == (2,) and choice.taus == (3,) and (choice.k, choice.tau) == (2, 3)
    assert choice.table[0, 0] == pytest.approx(_ragwitz_reference([x], 2, 3, 4), rel=1e-12)


def test_embedding_input_errors_name_x_and_the_trial():
    bad = _series(20, 10)
    bad[4] = np.nan
    with pytest.raises(ValueError, match=r"^x contains 1 NaN or infinite value\(s\)$"):
        estimators.embedding(bad)
    with pytest.raises(ValueError, match=r"^x trial 1 contains 1 NaN or infinite value\(s\)$"):
        estimators.embedding([_series(20, 11), bad])


def test_an_embedding_choice_unpacks_to_k_tau_table():
    x = _series(30, 12)
    k, tau, table = estimators.embedding(x, ks=(1, 2), taus=(2,))
    want = [[_ragwitz_reference([x], kk, 2, 4)] for kk in (1, 2)]
    np.testing.assert_allclose(table, want, rtol=1e-12)
    assert (k, tau) == ((1, 2)[int(np.argmin(want))], 2)


def _gaussian_ais_bits(x, k, tau):
    """Closed-form AIS of a Gaussian fit: 0.5 log2(det C_P var F / det C_PF)."""
    pasts, futures = _embedded([x], k, tau)
    PF = np.column_stack([np.array(pasts), np.array(futures)])
    C = np.cov(PF, rowvar=False)
    return 0.5 * math.log2(np.linalg.det(C[:-1, :-1]) * C[-1, -1] / np.linalg.det(C))


def test_max_ais_table_measures_each_k_and_tau():
    """x_{t+1} depends on x_{t-1} only: (x_{t-1}, x_t) (tau 1) beats (x_{t-2}, x_t)."""
    rng = np.random.default_rng(13)
    x = np.zeros(400)
    for t in range(2, 400):
        x[t] = 0.8 * x[t - 2] + rng.standard_normal()
    choice = estimators.embedding(x, ks=(1, 2), taus=(1, 2), criterion="max-ais",
                                  estimator="gaussian")  # fmt: skip
    want = np.array([[_gaussian_ais_bits(x, k, tau) for tau in (1, 2)] for k in (1, 2)])
    np.testing.assert_allclose(choice.table, want, rtol=1e-9)
    assert want[1, 0] > want[1, 1] + 0.5 and want[1, 0] == want.max()
    assert (choice.k, choice.tau, choice.criterion) == (2, 1, "max-ais")
    assert choice.ks == (1, 2) and choice.taus == (1, 2)


def test_max_ais_default_estimator_is_ksg():
    x = _series(120, 14)
    choice = estimators.embedding(x, ks=(1, 2), taus=(1, 2), criterion="max-ais")
    ksg = estimators.get("ksg")
    want = [[ksg.active_information_storage(x, k=k, tau=tau) for tau in (1, 2)] for k in (1, 2)]
    np.testing.assert_array_equal(choice.table, want)
