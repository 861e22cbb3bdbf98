"""Trials, AIS, conditional TE, measures over sets of variables, shift and trial
surrogates and embedding selection, for binned, ksg and gaussian.

References: the measures built by hand from their definitions (embedded
arrays cut with numpy slicing, then the estimator's own CMI/MI, which is tested
against independent references in test_binned*/test_ksg*/test_gaussian);
exact plug-in values of XOR and copy triplets; the issue's exact trial test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from infomotiv import estimators
from infomotiv.estimators.base import _surrogate_orders

ESTIMATORS = {
    "binned": {"bins": 5},
    "ksg": {"k": 4},
    "gaussian": {},
}


def _est(name, **kw):
    return estimators.get(name, **{**ESTIMATORS[name], **kw})


def _ar_pair(n, seed):
    rng = np.random.default_rng(seed)
    x = np.zeros(n)
    y = np.zeros(n)
    for t in range(1, n):
        x[t] = 0.7 * x[t - 1] + rng.standard_normal()
        y[t] = 0.4 * y[t - 1] + 0.6 * x[t - 1] + rng.standard_normal()
    return x, y


# -- trials --------------------------------------------------------------------
def test_binned_pi_of_trials_is_mi_of_the_concatenated_pairs_exactly():
    rng = np.random.default_rng(0)
    a, b = np.cumsum(rng.normal(size=300)), np.cumsum(rng.normal(size=170))
    est = estimators.get("binned", bins=7, range=(-12.0, 12.0))
    pi = est.predictive_information([a, b])
    mi = est.mutual_information(np.concatenate([a[:-1], b[:-1]]), np.concatenate([a[1:], b[1:]]))
    assert pi == mi
    # pairs across the boundary (a[-1], b[0]) would change it
    assert pi != est.predictive_information(np.concatenate([a, b]))


def test_binned_trials_share_edges_over_all_trials():
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=200), 3.0 + rng.normal(size=150)
    lo = min(a.min(), b.min())
    hi = max(a.max(), b.max())
    adaptive = estimators.get("binned", bins=6)
    fixed = estimators.get("binned", bins=6, range=(lo, hi))
    for m in ("predictive_information", "active_information_storage", "entropy"):
        assert getattr(adaptive, m)([a, b]) == pytest.approx(getattr(fixed, m)([a, b]), abs=1e-12)


@pytest.mark.parametrize("name", list(ESTIMATORS))
def test_lagged_measures_of_trials_pool_pairs_inside_each_trial(name):
    x, y = _ar_pair(900, 2)
    est = _est(name, range=(-5.0, 5.0)) if name == "binned" else _est(name)
    cut = [(0, 400), (400, 900)]
    xs = [x[a:b] for a, b in cut]
    ys = [y[a:b] for a, b in cut]
    # PI, lag 2: pairs (s_t, s_{t+2}) per trial
    P = np.concatenate([s[:-2] for s in xs])
    F = np.concatenate([s[2:] for s in xs])
    assert est.predictive_information(xs, lag=2) == pytest.approx(
        est.mutual_information(P, F), abs=1e-10
    )
    # TE k = 2, l = 1: (y_{t+1}; x_t | y_t, y_{t-1}) per trial
    fut = np.concatenate([s[2:] for s in ys])
    src = np.concatenate([s[1:-1] for s in xs])
    past = np.concatenate([np.c_[s[:-2], s[1:-1]] for s in ys])
    assert est.transfer_entropy(xs, ys, k=2) == pytest.approx(
        est.conditional_mutual_information(fut, src, past), abs=1e-10
    )
    # local values: one array per trial, rows inside the trial
    loc = est.local_transfer_entropy(xs, ys, k=2)
    assert [v.shape[0] for v in loc] == [398, 498]
    assert np.concatenate(loc).mean() == pytest.approx(est.transfer_entropy(xs, ys, k=2), abs=1e-10)
    # a 3-D array (trials, T, d) is the same as a list
    X3 = np.stack([x[:400], x[400:800]])[:, :, None]
    assert est.active_information_storage(X3, k=2) == est.active_information_storage(
        [x[:400], x[400:800]], k=2
    )


def test_a_list_of_numbers_stays_one_series():
    est = estimators.get("binned", bins=3)
    s = [0.0, 1, 2, 1, 0, 1, 2, 1, 0, 2]
    assert est.predictive_information(s) == est.predictive_information(np.array(s))
    assert est.entropy([[0.0, 1.0], [1.0, 0.0], [0.0, 0.0]]) == est.entropy(
        np.array([[0.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
    )


def test_trial_errors_name_the_problem():
    est = estimators.get("gaussian")
    a = np.random.default_rng(0).normal(size=50)
    with pytest.raises(ValueError, match="both be trials"):
        est.mutual_information([a, a], a)
    with pytest.raises(ValueError, match="trial 1"):
        est.mutual_information([a, a], [a, a[:-1]])
    with pytest.raises(ValueError, match="x trial 1 contains 1 NaN"):
        est.entropy([a, np.r_[a[:-1], np.nan]])
    with pytest.raises(ValueError, match="trial 1 has 2 column"):
        est.entropy([a, np.c_[a, a]])


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.integers(3, 30), min_size=2, max_size=4),
    st.integers(0, 2**31 - 1),
)
def test_trial_order_does_not_matter_and_mi_pools_like_concatenation(lengths, seed):
    rng = np.random.default_rng(seed)
    xs = [rng.integers(0, 3, size=n).astype(float) for n in lengths]
    ys = [x + rng.integers(0, 2, size=x.shape[0]) for x in xs]
    est = estimators.get("binned", bins=4)
    order = rng.permutation(len(xs))
    rx, ry = [xs[i] for i in order], [ys[i] for i in order]
    for m, args, rargs in (
        ("mutual_information", (xs, ys), (rx, ry)),
        ("predictive_information", (xs,), (rx,)),
        ("transfer_entropy", (xs, ys), (rx, ry)),
        ("active_information_storage", (ys,), (ry,)),
    ):
        assert getattr(est, m)(*args) == pytest.approx(getattr(est, m)(*rargs), abs=1e-12)
    assert est.mutual_information(xs, ys) == pytest.approx(
        est.mutual_information(np.concatenate(xs), np.concatenate(ys)), abs=1e-12
    )


# -- AIS -----------------------------------------------------------------------
@pytest.mark.parametrize("name", list(ESTIMATORS))
def test_ais_is_the_mi_of_the_embedded_past_and_the_next_value(name):
    x, _ = _ar_pair(800, 3)
    est = _est(name)
    # tau = 1: the block PI with past = k
    assert est.active_information_storage(x, k=3) == pytest.approx(
        est.predictive_information(x, past=3), abs=1e-10
    )
    # tau = 2, k = 3: (x_{t-4}, x_{t-2}, x_t) ; x_{t+1}, for t = 4 .. T-2
    T = x.shape[0]
    past = np.c_[x[0 : T - 5], x[2 : T - 3], x[4 : T - 1]]
    if name == "binned":  # bins from the whole series, as the measure does
        est = _est(name, range=(x.min(), x.max()))
    assert est.active_information_storage(x, k=3, tau=2) == pytest.approx(
        est.mutual_information(past, x[5:]), abs=1e-10
    )
    assert est.local_active_information_storage(x, k=3, tau=2).shape == (T - 5,)


# -- conditional TE ----------------------------------------------------------------
@pytest.mark.parametrize("name", list(ESTIMATORS))
def test_conditional_te_is_the_cmi_of_its_embedding(name):
    x, y = _ar_pair(700, 4)
    z = np.random.default_rng(5).normal(size=(700, 2)) + x[:, None]
    est = _est(name)
    if name == "binned":
        est = _est(name, range=[(-6.0, 6.0)])
    T = 700
    # k = 1, l = 2, lag = 1, condition_lag = 2, condition_history = 2: t0 = 2
    # I(y_{t+1} ; x_{t-1}, x_t | y_t, z_{t-2}, z_{t-1}) for t = 2 .. T-2
    t = np.arange(2, T - 1)
    fut = y[t + 1]
    src = np.c_[x[t - 1], x[t]]
    cond = np.c_[y[t], z[t - 2], z[t - 1]]
    got = est.transfer_entropy(x, y, l=2, condition=z, condition_lag=2, condition_history=2)
    assert got == pytest.approx(est.conditional_mutual_information(fut, src, cond), abs=1e-10)
    # a list of condition processes is the same as their columns
    listed = est.transfer_entropy(
        x, y, l=2, condition=[z[:, 0], z[:, 1]], condition_lag=2, condition_history=2
    )
    assert listed == pytest.approx(got, abs=1e-12)


def test_ksg_conditional_te_removes_a_common_driver():
    rng = np.random.default_rng(6)
    n = 3000
    z = rng.standard_normal(n)
    x = np.r_[0.0, z[:-1]] + 0.4 * rng.standard_normal(n)
    y = np.r_[0.0, 0.0, z[:-2]] + 0.4 * rng.standard_normal(n)
    est = estimators.get("ksg", k=4)
    assert est.transfer_entropy(x, y) > 0.4
    assert abs(est.transfer_entropy(x, y, condition=z, condition_lag=2)) < 0.05


# -- sets of variables ------------------------------------------------------------
def test_xor_is_synergy_and_copies_are_redundancy_exactly():
    est = estimators.get("binned", bins=2)
    bits = np.array([[a, b, a ^ b] for a in (0, 1) for b in (0, 1)] * 25, dtype=float)
    # TC = 3 - 2 = 1 bit, DTC = H - sum H(X_i | X_-i) = 2 - 0 = 2 bits, O = -1
    assert est.total_correlation(bits) == pytest.approx(1.0, abs=1e-12)
    assert est.dual_total_correlation(bits) == pytest.approx(2.0, abs=1e-12)
    assert est.o_information(bits) == pytest.approx(-1.0, abs=1e-12)
    copies = np.repeat(bits[:, :1], 3, axis=1)
    # three copies of one fair bit: TC = 2, DTC = 1, O = +1
    assert est.total_correlation(copies) == pytest.approx(2.0, abs=1e-12)
    assert est.dual_total_correlation(copies) == pytest.approx(1.0, abs=1e-12)
    assert est.o_information(copies) == pytest.approx(1.0, abs=1e-12)
    # per-sample values average to the estimate
    assert est.local_o_information(bits).mean() == pytest.approx(-1.0, abs=1e-12)


@pytest.mark.parametrize("name", ["ksg", "gaussian"])
def test_continuous_synergy_and_redundancy_signs(name):
    rng = np.random.default_rng(7)
    a, b = rng.standard_normal((2, 2000))
    est = _est(name)
    summed = np.c_[a, b, a + b + 0.1 * rng.standard_normal(2000)]
    copies = np.c_[a, a + 0.1 * rng.standard_normal(2000), a + 0.1 * rng.standard_normal(2000)]
    assert est.o_information(summed) < -0.5
    assert est.o_information(copies) > 0.5


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(3, 4), st.integers(10, 60))
def test_tc_and_dtc_are_non_negative(seed, d, n):
    rng = np.random.default_rng(seed)
    X = rng.integers(0, 3, size=(n, d)).astype(float)
    X[:, -1] = (X[:, 0] + X[:, 1]) % 3 if seed % 2 else X[:, -1]
    est = estimators.get("binned", bins=3)
    assert est.total_correlation(X) >= -1e-12
    assert est.dual_total_correlation(X) >= -1e-12
    # and the chain rule equals the entropy sums
    h = sum(est.entropy(X[:, j]) for j in range(d)) - est.entropy(X)
    assert est.total_correlation(X) == pytest.approx(h, abs=1e-10)


def test_groups_are_validated():
    est = estimators.get("gaussian")
    X = np.random.default_rng(0).normal(size=(50, 3))
    with pytest.raises(ValueError, match="more than one group"):
        est.total_correlation(X, groups=[[0, 1], [1, 2]])
    with pytest.raises(ValueError, match="column 5"):
        est.total_correlation(X, groups=[[0], [5]])
    with pytest.raises(ValueError, match="at least 2"):
        est.o_information(X, groups=[[0, 1, 2]])


# -- surrogates --------------------------------------------------------------------
def test_surrogate_orders_respect_trials():
    perms = _surrogate_orders(30, 50, "permutation", None, 0, [10, 20])
    assert np.all(np.sort(perms[:, :10], axis=1) == np.arange(10))
    assert np.all(np.sort(perms[:, 10:], axis=1) == np.arange(10, 30))
    shifts = _surrogate_orders(40, 200, "shift", None, 1, [40], min_shift=5)
    off = (shifts[:, 0] - 0) % 40
    assert off.min() >= 5 and off.max() <= 35
    assert np.all((shifts - off[:, None]) % 40 == np.arange(40))
    swap = _surrogate_orders(30, 20, "permutation", None, 2, [10, 10, 10], surrogates="trials")
    for row in swap:
        blocks = row.reshape(3, 10)
        assert np.all(np.diff(blocks, axis=1) == 1) and set(blocks[:, 0]) == {0, 10, 20}
        assert not np.array_equal(row, np.arange(30))


@pytest.mark.parametrize("name", list(ESTIMATORS))
def test_shift_and_trial_surrogates_find_dependence_and_its_absence(name):
    x, y = _ar_pair(1200, 8)
    est = _est(name, bins=4) if name == "binned" else _est(name)
    xs, ys = (
        [x[i : i + 300] for i in range(0, 1200, 300)],
        [y[i : i + 300] for i in range(0, 1200, 300)],
    )
    assert est.significance("te", x, y, n=30, method="shift").p_value <= 1 / 31 + 1e-12
    res = est.significance("te", xs, ys, n=30, surrogates="trials")
    assert res.p_value <= 1 / 31 + 1e-12 and res.method == "trials"
    other = np.random.default_rng(9).normal(size=1200)
    os_ = [other[i : i + 300] for i in range(0, 1200, 300)]
    assert est.significance("te", os_, ys, n=30, seed=3).p_value > 0.05
    assert est.significance("ais", ys, n=20, method="block").p_value <= 1 / 21 + 1e-12


def test_shift_needs_room():
    est = estimators.get("gaussian")
    x, y = np.random.default_rng(0).normal(size=(2, 20))
    with pytest.raises(ValueError, match="min_shift"):
        est.significance("mi", x, y, method="shift", min_shift=15)
    with pytest.raises(ValueError, match="at least 2 trials"):
        est.significance("mi", x, y, surrogates="trials")
    with pytest.raises(ValueError, match="same number of rows"):
        est.significance("mi", [x, x[:15]], [y, y[:15]], surrogates="trials")


# -- embedding selection ----------------------------------------------------------
def test_ragwitz_finds_the_order_of_a_noisy_ar2_and_max_ais_agrees():
    rng = np.random.default_rng(10)
    n = 3000
    x = np.zeros(n)
    for t in range(2, n):
        x[t] = 1.2 * x[t - 1] - 0.6 * x[t - 2] + 0.2 * rng.standard_normal()
    choice = estimators.embedding(x, ks=(1, 2, 3, 4))
    assert (choice.k, choice.tau) == (2, 1)
    assert choice.table.shape == (4, 1) and choice.table[1, 0] == choice.table.min()
    ais = estimators.embedding(x, ks=(1, 2), criterion="max-ais", estimator="gaussian")
    assert ais.k == 2 and ais.table[1, 0] == pytest.approx(
        estimators.get("gaussian").active_information_storage(x, k=2)
    )
    with pytest.raises(ValueError, match="criterion"):
        estimators.embedding(x, criterion="cao")


# -- CLI --------------------------------------------------------------------------
def test_cli_trials_conditional_te_and_ais(tmp_path):
    import json

    from click.testing import CliRunner

    from infomotiv.cli import main

    x, y = _ar_pair(900, 11)
    z = np.random.default_rng(12).normal(size=900)
    eps = {f"ep{i}": np.c_[x, y, z][a:b] for i, (a, b) in enumerate([(0, 300), (300, 900)])}
    path = tmp_path / "episodes.npz"
    np.savez(path, **eps)
    args = ["estimate", str(path), "--trials", "--method", "gaussian", "--json",
            "--measure", "te", "--x-cols", "0", "--y-cols", "1", "--z-cols", "2",
            "--measure", "ais", "--history", "2", "--local", str(tmp_path / "loc.npz")]  # fmt: skip
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    est = estimators.get("gaussian")
    xs = [e[:, 0] for e in eps.values()]
    ys = [e[:, 1] for e in eps.values()]
    zs = [e[:, 2:] for e in eps.values()]
    assert out["n_trials"] == 2 and out["n_samples"] == 900
    assert out["transfer_entropy"] == pytest.approx(
        est.transfer_entropy(xs, ys, k=2, condition=zs), rel=1e-12
    )
    assert out["active_information_storage"] == pytest.approx(
        est.active_information_storage([e for e in eps.values()], k=2), rel=1e-12
    )
    loc = np.load(tmp_path / "loc.npz")
    assert loc["transfer_entropy_trial1"].shape == (598,)
    # without --trials an .npz of several arrays needs --key, as before
    res = CliRunner().invoke(main, ["estimate", str(path), "--measure", "ais"])
    assert res.exit_code == 1 and "--key" in res.output


def test_pairwise_forwards_ais_and_trials_to_its_inner_estimator():
    import warnings

    rng = np.random.default_rng(13)
    S = np.cumsum(rng.normal(size=(500, 4)), axis=0)
    trials = [S[:200], S[200:]]
    pw = estimators.get("pairwise", pairs="all", bins=4)
    inner = estimators.get("binned", bins=4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = sum(inner.active_information_storage([t[:, [k, l]] for t in trials], k=2)
                  for k, l in pw.draw_pairs(4))  # fmt: skip
        assert pw.active_information_storage(trials, k=2) == pytest.approx(ref, abs=1e-10)
        assert pw.predictive_information(trials) == pytest.approx(
            pw.active_information_storage(trials), abs=1e-10
        )
        loc = pw.local_active_information_storage(trials, k=2)
        assert [v.shape[0] for v in loc] == [198, 298]
    with pytest.raises(NotImplementedError, match="sets of variables"):
        pw.o_information(S)


def test_ksg_jitters_a_series_once_before_embedding_also_for_trials_and_ais():
    rng = np.random.default_rng(14)
    s = np.round(np.cumsum(rng.normal(size=500)), 1)  # repeated values: noise matters
    est = estimators.get("ksg", noise=1e-3)
    pi = est.predictive_information(s)
    assert est.active_information_storage(s) == pi
    assert est.predictive_information([s]) == pi


def test_a_condition_given_as_a_list_of_numbers_is_one_process():
    rng = np.random.default_rng(15)
    x, y, z = rng.normal(size=(3, 300))
    est = estimators.get("gaussian")
    assert est.transfer_entropy(x, y, condition=list(z)) == est.transfer_entropy(x, y, condition=z)


def test_binned_analytic_null_is_the_g_test():
    from scipy import stats

    rng = np.random.default_rng(16)
    est = estimators.get("binned", bins=3, range=(-0.5, 2.5))
    ps = []
    for _ in range(200):
        x, y = rng.integers(0, 3, size=(2, 600))
        ps.append(est.significance("mi", x, y, method="analytic").p_value)
    assert stats.kstest(ps, "uniform").pvalue > 0.01
    # by hand: 2 N I (nats) against chi2((3 - 1)(3 - 1) 3^k) for TE with target history k
    x = rng.integers(0, 3, 500)
    y = (np.r_[0, x[:-1]] + (rng.random(500) < 0.8) * rng.integers(0, 3, 500)) % 3
    for k in (1, 2):
        i = est.transfer_entropy(x, y, k=k) * math.log(2)
        rows = 500 - k
        p = est.significance("te", x, y, k=k, method="analytic").p_value
        assert p == pytest.approx(stats.chi2.sf(2 * rows * i, 2 * 2 * 3**k), rel=1e-9)
    with pytest.raises(ValueError, match="correction='none'"):
        estimators.get("binned", bins=3, correction="miller-madow").significance(
            "mi", x, y, method="analytic"
        )


def test_ksg_total_correlation_of_two_variables_is_ksg_mi():
    # m = 2: TC = psi(N) + psi(k) - <psi(n_x + 1) + psi(n_y + 1)>, KSG algorithm 1 (eq. 8);
    # DTC has the same counts, so O = 0
    rng = np.random.default_rng(17)
    x = rng.standard_normal((800, 2))
    y = x[:, :1] + rng.standard_normal((800, 1))
    est = estimators.get("ksg", k=4)
    W = np.c_[x, y]
    mi = est.mutual_information(x, y)
    assert est.total_correlation(W, groups=[[0, 1], [2]]) == pytest.approx(mi, abs=1e-12)
    assert est.dual_total_correlation(W, groups=[[0, 1], [2]]) == pytest.approx(mi, abs=1e-12)
    assert est.o_information(W, groups=[[0, 1], [2]]) == pytest.approx(0.0, abs=1e-12)


@settings(max_examples=20, deadline=None)
@given(st.lists(st.integers(8, 40), min_size=2, max_size=4), st.integers(0, 2**31 - 1))
def test_gaussian_measures_do_not_depend_on_trial_order(lengths, seed):
    rng = np.random.default_rng(seed)
    xs = [rng.standard_normal((n, 3)) for n in lengths]
    xs = [np.c_[x[:, :2], x[:, 2] + 0.5 * x[:, 0]] for x in xs]
    order = rng.permutation(len(xs))
    rx = [xs[i] for i in order]
    est = estimators.get("gaussian")
    for m in ("entropy", "total_correlation", "o_information", "active_information_storage"):
        assert getattr(est, m)(xs) == pytest.approx(getattr(est, m)(rx), rel=1e-9, abs=1e-12)
    te = est.transfer_entropy(
        [x[:, 0] for x in xs], [x[:, 2] for x in xs], condition=[x[:, 1] for x in xs]
    )
    te_r = est.transfer_entropy(
        [x[:, 0] for x in rx], [x[:, 2] for x in rx], condition=[x[:, 1] for x in rx]
    )
    assert te == pytest.approx(te_r, rel=1e-9, abs=1e-12)
