"""Every statistic of experiments/results.py against a value computed independently of
it: exact enumeration of permutation distributions, closed forms of bootstrap
distributions, statsmodels' Holm, scipy's U statistic and hand tables stated here."""

import gc
import importlib
import itertools
import json
import math
from unittest import mock

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats
from statsmodels.stats.multitest import multipletests

from infomotiv import experiments

from .test_results import write_record

R = importlib.import_module("infomotiv.experiments.results")

BATCHES = 60
INF = math.inf


def u_statistic(x, y):
    """Mann-Whitney U of x: pairs with x > y, ties counted half (Mann & Whitney 1947)."""
    return sum((a > b) + 0.5 * (a == b) for a in x for b in y)


def exact_mwu_p(x, y):
    """Two-sided permutation p-value of U by enumerating every split of the pooled values
    into groups of len(x) and len(y): P(|U - nm/2| >= |U_obs - nm/2|)."""
    pooled = np.concatenate([x, y])
    n, m = len(x), len(y)
    obs = abs(u_statistic(x, y) - n * m / 2)
    hits = total = 0
    for idx in itertools.combinations(range(n + m), n):
        rest = np.delete(pooled, idx)
        hits += abs(u_statistic(pooled[list(idx)], rest) - n * m / 2) >= obs - 1e-12
        total += 1
    return hits / total


def asymptotic_mwu_p(x, y):
    """The normal approximation with tie correction and continuity correction:
    sigma^2 = nm/12 ((N + 1) - sum(t^3 - t) / (N (N - 1))) over tie groups of size t
    (Lehmann 1975, eq. 1.48), p = 2 (1 - Phi((|U - nm/2| - 1/2) / sigma))."""
    n, m = len(x), len(y)
    big_n = n + m
    _, t = np.unique(np.concatenate([x, y]), return_counts=True)
    var = n * m / 12 * ((big_n + 1) - (t**3 - t).sum() / (big_n * (big_n - 1)))
    z = (abs(u_statistic(x, y) - n * m / 2) - 0.5) / math.sqrt(var)
    return min(1.0, 2 * stats.norm.sf(z))


# -- Mann-Whitney ------------------------------------------------------------------


@pytest.mark.parametrize("n, m", [(1, 1), (3, 4), (6, 6), (10, 10)])
def test_all_tied_mann_whitney_is_one(n, m):
    x, y = np.full(n, -7.5), np.full(m, -7.5)
    if n + m <= 12:  # every split gives U = nm/2: the permutation p is 1
        assert exact_mwu_p(x, y) == 1.0
    assert R._mwu(x, y) == 1.0


def test_cells_where_no_run_swings_up_get_p_one(tmp_path):
    """Every run of both cells has the same constant R_ex (the cart-pole hanging down):
    all final R_ex tied, so p = 1 (hand), Holm's p = 1, Cliff's delta 0, the log-rank
    p = 1 (nobody reaches 1000)."""
    for seed in range(6):
        for gamma in (0.0, 0.05, 0.1):
            write_record(tmp_path, "pi", gamma, seed, np.full(BATCHES, -40.0))
    df = experiments.cells(tmp_path, thresholds=[1000], n_boot=50)
    tested = df[df.gamma > 0]
    assert len(tested) == 2
    assert list(tested.p_value) == [1.0, 1.0] and list(tested.p_holm) == [1.0, 1.0]
    assert list(tested.effect_size) == [0.0, 0.0]
    assert [r[1000.0] for r in tested.p_logrank] == [1.0, 1.0]


def test_mann_whitney_without_ties_is_the_exact_permutation_p():
    rng = np.random.default_rng(11)
    for n, m in [(3, 4), (5, 5), (2, 7), (6, 4)]:
        x, y = rng.normal(size=n), rng.normal(1.0, size=m)
        assert R._mwu(x, y) == pytest.approx(exact_mwu_p(x, y), rel=1e-12)


def test_mann_whitney_partly_tied_is_the_tie_corrected_normal_approximation():
    # hand: x = 1, 2, 2, 3, 5; y = 2, 3, 3, 4, 4, 6; U (pairs x > y, ties half):
    # x = 1: 0; x = 2: 0.5 (tie with 2), twice; x = 3: 1 (> 2) + 2 x 0.5; x = 5: 5 -> U = 8
    x = np.array([1.0, 2.0, 2.0, 3.0, 5.0])
    y = np.array([2.0, 3.0, 3.0, 4.0, 4.0, 6.0])
    assert u_statistic(x, y) == 8.0
    assert R._mwu(x, y) == pytest.approx(asymptotic_mwu_p(x, y), rel=1e-12)
    rng = np.random.default_rng(12)
    for _ in range(30):
        x = rng.integers(0, 4, rng.integers(2, 12)).astype(float)
        y = rng.integers(1, 5, rng.integers(2, 12)).astype(float)
        if np.unique(np.concatenate([x, y])).size == 1:
            continue
        assert R._mwu(x, y) == pytest.approx(asymptotic_mwu_p(x, y), rel=1e-9)


def test_mann_whitney_of_an_empty_sample_is_nan():
    assert math.isnan(R._mwu(np.array([]), np.array([1.0])))


def test_cells_p_value_on_partly_tied_final_r_ex(tmp_path):
    """Constant runs: final R_ex = the constant; three of the gamma > 0 runs tie with
    gamma = 0 runs."""
    ref = [0.0, 0.0, 100.0, 200.0, 300.0]
    cell = [0.0, 100.0, 200.0, 900.0, 1000.0, 1100.0]
    for seed, v in enumerate(ref):
        write_record(tmp_path, "pi", 0.0, seed, np.full(BATCHES, v))
    for seed, v in enumerate(cell):
        write_record(tmp_path, "pi", 0.05, seed, np.full(BATCHES, v))
    row = experiments.cells(tmp_path, thresholds=[], n_boot=50).query("gamma > 0").iloc[0]
    assert row.p_value == pytest.approx(asymptotic_mwu_p(cell, ref), rel=1e-12)
    # Cliff's delta by hand: pairs x > y: x = 0: none, 100: the two zeros, 200: 0, 0, 100,
    # 900 and up: all five -> 0 + 2 + 3 + 15 = 20; x < y: 0: 100, 200, 300; 100: 200, 300;
    # 200: 300 -> 6; ties (0 = 0 twice, 100, 200) count neither: delta = (20 - 6) / 30
    assert row.effect_size == pytest.approx((20 - 6) / 30, abs=1e-15)


# -- Holm --------------------------------------------------------------------------


def sm_holm(p):
    """statsmodels' Holm-adjusted p-values. Its Holm branch ends in gc.collect() (0.2 s a
    call on a loaded machine), which changes no number: skipped here."""
    with mock.patch.object(gc, "collect", lambda *args: 0):
        return multipletests(p, method="holm")[1]


p_vectors = st.lists(
    st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 0.01, 0.05, 0.2, 1.0])),
    min_size=1,
    max_size=30,
)


@given(p_vectors)
def test_holm_equals_statsmodels_and_is_monotone(p):
    p = np.array(p)
    adj = R.holm(p)
    np.testing.assert_allclose(adj, sm_holm(p), rtol=1e-12, atol=0)
    assert (adj >= p).all() and (adj <= 1.0).all()
    order = np.argsort(p, kind="stable")
    assert (np.diff(adj[order]) >= 0).all()  # a larger p never gets a smaller adjusted p


def test_holm_on_random_vectors_against_statsmodels():
    rng = np.random.default_rng(13)
    for _ in range(200):
        m = int(rng.integers(1, 40))
        p = rng.uniform(0, 1, m) ** rng.uniform(1, 6)  # many small ones
        if rng.uniform() < 0.3:
            p = np.round(p, 2)  # ties
        np.testing.assert_allclose(R.holm(p), sm_holm(p), rtol=1e-12)


def test_holm_rejects_bad_input():
    with pytest.raises(ValueError, match="one-dimensional"):
        R.holm([[0.1, 0.2]])
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        R.holm([0.1, 1.5])
    assert R.holm([]).shape == (0,)


# -- Cliff's delta -----------------------------------------------------------------

small = st.lists(st.integers(-3, 3).map(float), min_size=1, max_size=15)  # many ties


@given(small, small)
def test_cliffs_delta_is_antisymmetric_and_the_u_statistic_rescaled(x, y):
    d = R.cliffs_delta(x, y)
    assert R.cliffs_delta(y, x) == -d
    assert -1.0 <= d <= 1.0
    # delta = (#(x > y) - #(x < y)) / nm = 2 U / nm - 1, U = scipy's (ties counted half)
    u = stats.mannwhitneyu(x, y, method="asymptotic").statistic
    assert d == pytest.approx(2 * u / (len(x) * len(y)) - 1, abs=1e-12)
    if np.unique(np.concatenate([x, y])).size == 1:
        assert d == 0.0


def test_cliffs_delta_hand_table_with_ties():
    # x = 1, 2, 2; y = 2, 3: x > y: 0; x < y: 1 < 2, 1 < 3, 2 < 3, 2 < 3 = 4; ties: 2
    assert R.cliffs_delta([1, 2, 2], [2, 3]) == pytest.approx(-4 / 6)
    assert R.cliffs_delta([5, 5], [5]) == 0.0


# -- bootstrap_ci and median_inf -------------------------------------------------


def exact_median_cdf(x):
    """P(median of a resample <= x_(k)), k = 1..n, for odd n (Efron 1982, ch. 10): the
    median is <= x_(k) iff at least (n + 1)/2 of the n draws are <= x_(k), each with
    probability k/n."""
    n = len(x)
    return np.array([stats.binom.sf((n - 1) // 2, n, k / n) for k in range(1, n + 1)])


def exact_percentile_interval(x, cdf, level=0.95):
    """The percentile interval of the exact bootstrap distribution (inverted cdf)."""
    xs = np.sort(np.asarray(x, dtype=float))
    a = (1 - level) / 2
    return xs[np.argmax(cdf >= a)], xs[np.argmax(cdf >= 1 - a)]


def test_bootstrap_ci_of_the_median_against_its_exact_distribution():
    x = np.array([41.0, 3.0, 17.0, 8.0, 29.0, 12.0, 55.0])  # n = 7
    cdf = exact_median_cdf(x)
    # hand-checked margins: cdf = 0.0102, 0.108, ..., 0.8917, 0.9898: the 2.5 % quantile
    # is x_(2), the 97.5 % one x_(6), each > 4 Monte-Carlo standard errors from the edge
    np.testing.assert_allclose(cdf[[0, 1, 4, 5]], [0.0102, 0.1083, 0.8917, 0.9898], atol=1e-4)
    expected = exact_percentile_interval(x, cdf)
    assert expected == (8.0, 41.0)
    for seed in range(5):
        got = R.bootstrap_ci(x, R.median_inf, 2000, seed, method="inverted_cdf")
        assert got == expected
    # two runs never reach the threshold: x_(6) = x_(7) = inf, so the upper end is inf
    y = np.array([12.0, 30.0, INF, 5.0, 22.0, INF, 9.0])
    assert exact_percentile_interval(y, exact_median_cdf(y)) == (9.0, INF)
    assert R.bootstrap_ci(y, R.median_inf, 2000, 3, method="inverted_cdf") == (9.0, INF)


def test_bootstrap_ci_of_the_mean_against_the_binomial():
    """For a sample of a zeros and b ones the resampled mean is Binomial(n, b/n) / n."""
    x = np.array([0.0] * 12 + [1.0] * 8)
    n = x.size
    lo, hi = R.bootstrap_ci(x, np.mean, n_boot=4000, seed=1, method="inverted_cdf")
    binom = stats.binom(n, 8 / n)
    assert binom.ppf(0.015) / n <= lo <= binom.ppf(0.035) / n
    assert binom.ppf(0.965) / n <= hi <= binom.ppf(0.985) / n
    lo50, hi50 = R.bootstrap_ci(x, np.mean, 4000, 1, level=0.5, method="inverted_cdf")
    assert binom.ppf(0.23) / n <= lo50 <= binom.ppf(0.27) / n and lo < lo50 < hi50 < hi


def test_bootstrap_ci_edge_cases():
    assert all(math.isnan(v) for v in R.bootstrap_ci([]))
    assert R.bootstrap_ci([4.0]) == (4.0, 4.0)  # one value: every resample is that value
    assert R.bootstrap_ci([1.0, 2.0, 9.0], seed=5) == R.bootstrap_ci([1.0, 2.0, 9.0], seed=5)
    assert R.bootstrap_ci(np.arange(30.0), seed=1) != R.bootstrap_ci(np.arange(30.0), seed=2)
    with pytest.raises(ValueError, match="n_boot"):
        R.bootstrap_ci([1.0], n_boot=0)


def test_median_inf_hand_table():
    table = [
        ([3.0], 3.0), ([1.0, 5.0], 3.0), ([5.0, 1.0, 3.0], 3.0),
        ([1.0, INF], INF),  # half never reach: the median is not reached
        ([1.0, 2.0, INF], 2.0), ([1.0, INF, INF], INF), ([INF, INF], INF),
        ([4.0, 1.0, 2.0, INF], 3.0), ([1.0, 2.0, INF, INF], INF),
    ]  # fmt: skip
    for v, expected in table:
        got = float(R.median_inf(np.array(v)))
        assert got == expected, (v, got)
        assert not math.isnan(got)
    rng = np.random.default_rng(14)
    a = rng.normal(size=(6, 9))
    np.testing.assert_allclose(R.median_inf(a, axis=1), np.median(a, axis=1), rtol=1e-15)
    np.testing.assert_allclose(R.median_inf(a[:, :8], axis=0), np.median(a[:, :8], axis=0))


# -- batches_to and its interval in the cells ------------------------------------


def step(at):
    y = np.zeros(BATCHES)
    if at is not None:
        y[at - 1 :] = 2000.0
    return y


def test_cells_batches_to_and_its_interval_against_the_exact_bootstrap(tmp_path):
    """Two cells of seven runs with known first batches (smooth = 1): the median and the
    percentile interval of the exact bootstrap distribution of the median."""
    reach = {0.0: [41, 3, 17, 8, 29, 12, 55], 0.05: [12, 30, None, 5, 22, None, 9]}
    for gamma, ts in reach.items():
        for seed, at in enumerate(ts):
            write_record(tmp_path, "pi", gamma, seed, step(at))
    for seed in (0, 4):
        df = experiments.cells(tmp_path, thresholds=[1000], smooth=1, n_boot=2000, seed=seed)
        for gamma, ts in reach.items():
            row = df[df.gamma == gamma].iloc[0]
            x = np.array([INF if t is None else t for t in ts], dtype=float)
            assert row.batches_to[1000.0] == np.sort(x)[3]  # the 4th of 7
            lo, hi = exact_percentile_interval(x, exact_median_cdf(x))
            assert row.batches_to_ci95[1000.0] == [lo, hi]
            assert row.n_reached[1000.0] == np.isfinite(x).sum()


def test_cells_batches_to_is_null_where_half_never_reach(tmp_path):
    # four runs, two reach (at 10 and 20): median (20 + inf)/2 = inf -> NaN (null in JSON)
    for seed, at in enumerate([10, None, 20, None]):
        write_record(tmp_path, "pi", 0.0, seed, step(at))
    row = experiments.cells(tmp_path, thresholds=[1000], smooth=1, n_boot=50).iloc[0]
    assert math.isnan(row.batches_to[1000.0]) and row.n_reached[1000.0] == 2


# -- the permutation test of means (experiments.statements, the paper report) -----


@pytest.fixture(scope="module")
def paper_statements():
    from infomotiv.experiments import statements

    return statements


def exact_mean_perm_p(x, y):
    pooled, n = np.concatenate([x, y]), len(x)
    total = pooled.sum()
    obs = abs(x.mean() - y.mean())
    diffs = []
    for idx in itertools.combinations(range(len(pooled)), n):
        s = pooled[list(idx)].sum()
        diffs.append(s / n - (total - s) / len(y))
    return float(np.mean(np.abs(diffs) >= obs - 1e-12))


def test_mean_permutation_p_against_exact_enumeration(paper_statements):
    # 8 + 8 values: C(16, 8) = 12870 splits > 9999, so scipy samples 9999 of them
    rng = np.random.default_rng(15)
    x, y = rng.normal(0.0, 1.0, 8), rng.normal(0.6, 1.0, 8)
    exact = exact_mean_perm_p(x, y)
    assert 0.01 < exact < 0.5  # a p-value where sampling error shows
    se = math.sqrt(exact * (1 - exact) / 9999)
    for seed in range(3):
        assert abs(paper_statements.mean_permutation_p(x, y, seed=seed) - exact) < 5 * se + 2e-4
    # small samples: scipy enumerates, so it is exact (3 + 3: C(6, 3) = 20 splits)
    a, b = np.array([1.0, 2.0, 4.0]), np.array([3.0, 6.0, 8.0])
    assert paper_statements.mean_permutation_p(a, b, seed=0) == pytest.approx(
        exact_mean_perm_p(a, b)
    )


def test_paper_statements_mann_whitney_against_the_same_references(paper_statements):
    """experiments.statements has its own copy of the all-tied branch."""
    mwu = paper_statements.mwu
    tied = np.full(4, 2.0), np.full(5, 2.0)
    assert mwu(*tied) == exact_mwu_p(*tied) == 1.0
    x, y = np.array([0.3, 1.2, -0.5]), np.array([2.0, 1.9, 0.1, 3.3])
    assert mwu(x, y) == pytest.approx(exact_mwu_p(x, y), rel=1e-12)
    x, y = np.array([1.0, 2.0, 2.0, 3.0, 5.0]), np.array([2.0, 3.0, 3.0, 4.0, 4.0, 6.0])
    assert mwu(x, y) == pytest.approx(asymptotic_mwu_p(x, y), rel=1e-12)


# -- issue 23: cells with too few runs -------------------------------------------


def test_small_cells_get_one_warning_line(tmp_path):
    from click.testing import CliRunner

    from infomotiv.cli import main

    rng = np.random.default_rng(16)
    for seed in range(3):
        write_record(tmp_path, "pi", 0.0, seed, rng.normal(0, 5, BATCHES))
    for seed in range(6):
        write_record(tmp_path, "pi", 0.05, seed, rng.normal(0, 5, BATCHES))
    df = experiments.cells(tmp_path, thresholds=[1000], n_boot=50)
    msg = R.small_cells(df)
    assert msg.startswith("1 of 2 cells have fewer than 5 runs") and "irf=pi gamma=0 % (3)" in msg
    assert "unreliable" in msg and "gamma=5 %" not in msg
    assert R.small_cells(df, min_runs=3) is None
    runner = CliRunner()
    res = runner.invoke(main, ["results", str(tmp_path), "--threshold", "1000"])
    assert res.exit_code == 0 and res.stderr == f"warning: {msg}\n"
    res = runner.invoke(main, ["results", str(tmp_path), "--json", "--threshold", "1000"])
    doc = json.loads(res.stdout)  # the warning goes to stderr, the JSON stays clean
    assert res.stderr == f"warning: {msg}\n"
    assert [c["n_reached"] for c in doc["cells"]] == [{"1000": 0}, {"1000": 0}]
