"""The linear-Gaussian estimator against closed forms.

References: the Gaussian entropy and MI (Cover & Thomas 2006, Thm. 8.4.1, Eq.
8.56); AIS and TE of linear autoregressive processes from their stationary
covariance (solved with scipy's discrete Lyapunov solver, independent of the
estimator); the chi-square law of 2 N I under independence (Geweke 1982).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import linalg, stats

from infomotiv import estimators
from infomotiv.estimators.gaussian import GaussianEstimator

LN2 = math.log(2.0)


def _sample_logdet(X):
    return np.linalg.slogdet(np.atleast_2d(np.cov(X, rowvar=False, ddof=0)))[1]


def test_registered_in_the_package():
    spec = estimators.registry.spec("gaussian")
    assert spec.distribution == "infomotiv"
    assert isinstance(estimators.get("gaussian", base="e"), GaussianEstimator)


def test_mi_of_a_multivariate_normal_is_minus_half_log_det_of_its_correlation():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(4, 4))
    cov = A @ A.T + 0.5 * np.eye(4)
    X = rng.multivariate_normal(np.zeros(4), cov, size=200_000)
    est = GaussianEstimator(base="e")
    # population: I(X_{0,1}; X_{2,3}) = 1/2 log(det S_a det S_b / det S)
    pop = 0.5 * (
        np.linalg.slogdet(cov[:2, :2])[1] + np.linalg.slogdet(cov[2:, 2:])[1]
        - np.linalg.slogdet(cov)[1]
    )  # fmt: skip
    got = est.mutual_information(X[:, :2], X[:, 2:])
    assert got == pytest.approx(pop, abs=0.01)
    # the sample value exactly: numpy's covariance and slogdet
    ref = 0.5 * (_sample_logdet(X[:, :2]) + _sample_logdet(X[:, 2:]) - _sample_logdet(X))
    assert got == pytest.approx(ref, rel=1e-10)
    # and for unit variances: -1/2 log det R of the correlation matrix
    d = np.sqrt(np.diag(cov))
    R = cov / np.outer(d, d)
    tc = est.total_correlation(X)
    assert tc == pytest.approx(-0.5 * np.linalg.slogdet(R)[1], abs=0.01)


def test_entropy_and_cmi_equal_the_sample_closed_forms():
    rng = np.random.default_rng(1)
    W = rng.normal(size=(3000, 5)) @ rng.normal(size=(5, 5))
    X, Y, Z = W[:, :2], W[:, 2:3], W[:, 3:]
    est = GaussianEstimator(base="e")
    h = 0.5 * (5 * math.log(2 * math.pi * math.e) + _sample_logdet(W))
    assert est.entropy(W) == pytest.approx(h, rel=1e-12)
    xz, yz = np.hstack([X, Z]), np.hstack([Y, Z])
    cmi = 0.5 * (_sample_logdet(xz) + _sample_logdet(yz) - _sample_logdet(W) - _sample_logdet(Z))
    assert est.conditional_mutual_information(X, Y, Z) == pytest.approx(cmi, rel=1e-10)
    assert est.conditional_mutual_information(X, Y, Z) == pytest.approx(
        GaussianEstimator().conditional_mutual_information(X, Y, Z) * LN2, rel=1e-12
    )


def _ar(coefs, n, seed, noise=1.0):
    rng = np.random.default_rng(seed)
    p = len(coefs)
    x = np.zeros(n + 500)
    e = noise * rng.standard_normal(n + 500)
    for t in range(p, n + 500):
        x[t] = sum(c * x[t - 1 - j] for j, c in enumerate(coefs)) + e[t]
    return x[500:]


def test_ais_of_ar1_and_ar2():
    est = GaussianEstimator(base="e")
    a = 0.8
    x = _ar([a], 200_000, 0)
    # AIS(k=1) = I(X_t; X_{t+1}) = -1/2 log(1 - a^2)
    assert est.active_information_storage(x) == pytest.approx(-0.5 * math.log(1 - a * a), abs=0.01)
    # AR(2): AIS(k=2) = 1/2 log(var X / var e), var X from the companion form's Lyapunov equation
    a1, a2 = 0.5, 0.3
    x = _ar([a1, a2], 200_000, 1)
    F = np.array([[a1, a2], [1.0, 0.0]])
    P = linalg.solve_discrete_lyapunov(F, np.diag([1.0, 0.0]))
    exact = 0.5 * math.log(P[0, 0] / 1.0)
    assert est.active_information_storage(x, k=2) == pytest.approx(exact, abs=0.01)
    # k = 3 adds nothing to an AR(2) in population; k = 1 misses some
    assert est.active_information_storage(x, k=3) == pytest.approx(exact, abs=0.01)
    assert est.active_information_storage(x, k=1) < exact - 0.02
    # tau: the AR(1) with tau = 2 and k = 2 sees X_t and X_{t-2}: X_t alone is Markov
    y = _ar([a], 100_000, 2)
    assert est.active_information_storage(y, k=2, tau=2) == pytest.approx(
        est.active_information_storage(y), abs=0.005
    )


def _coupled(n, seed, c=0.6, b=0.4, a=0.7):
    """x_t = a x_{t-1} + e, y_t = b y_{t-1} + c x_{t-1} + e'."""
    rng = np.random.default_rng(seed)
    e = rng.standard_normal((n + 200, 2))
    x = np.zeros(n + 200)
    y = np.zeros(n + 200)
    for t in range(1, n + 200):
        x[t] = a * x[t - 1] + e[t, 0]
        y[t] = b * y[t - 1] + c * x[t - 1] + e[t, 1]
    return x[200:], y[200:], np.array([[a, 0.0], [c, b]])


def test_te_of_a_bivariate_ar_process():
    x, y, F = _coupled(200_000, 3)
    # stationary covariance P = F P F^T + I; TE x -> y (k = l = 1) =
    # 1/2 log(var(y_t | y_{t-1}) / var(e')) with var(y_t | y_{t-1}) from P and F
    P = linalg.solve_discrete_lyapunov(F, np.eye(2))
    # joint covariance of (y_t, y_{t-1}): cov(y_t, y_{t-1}) = (F P)_{yy}
    cyy = P[1, 1]
    c1 = (F @ P)[1, 1]
    cond_var = cyy - c1 * c1 / cyy
    exact = 0.5 * math.log(cond_var / 1.0)
    est = GaussianEstimator(base="e")
    assert est.transfer_entropy(x, y) == pytest.approx(exact, abs=0.01)
    assert est.transfer_entropy(y, x) == pytest.approx(0.0, abs=0.002)
    # the same through the conditional path with a condition that carries nothing
    noise = np.random.default_rng(9).standard_normal(x.shape[0])
    assert est.transfer_entropy(x, y, condition=noise) == pytest.approx(exact, abs=0.01)


def test_conditional_te_removes_a_common_driver():
    # z drives x at lag 1 and y at lag 2: x_t carries z_{t-1}, which makes y_{t+1}
    rng = np.random.default_rng(4)
    n = 100_000
    z = rng.standard_normal(n)
    x = np.r_[0.0, z[:-1]] + 0.5 * rng.standard_normal(n)
    y = np.r_[0.0, 0.0, z[:-2]] + 0.5 * rng.standard_normal(n)
    est = GaussianEstimator()
    assert est.transfer_entropy(x, y) > 0.5
    # conditioning on Z_{t-1} (condition_lag = 2) leaves nothing: exactly 0 in population
    cte = est.transfer_entropy(x, y, condition=z, condition_lag=2)
    assert cte == pytest.approx(0.0, abs=1e-3)
    p = est.significance("te", x, y, condition=z, condition_lag=2, method="analytic").p_value
    assert p > 0.01
    assert est.significance("te", x, y, method="analytic").p_value < 1e-12


def test_local_values_average_to_every_estimate():
    x, y, _ = _coupled(3000, 5)
    z = np.random.default_rng(6).standard_normal(3000)
    est = GaussianEstimator()
    pairs = [
        (est.local_entropy(np.c_[x, y]), est.entropy(np.c_[x, y])),
        (est.local_mutual_information(x, y), est.mutual_information(x, y)),
        (est.local_conditional_mutual_information(x, y, z),
         est.conditional_mutual_information(x, y, z)),
        (est.local_predictive_information(x, past=2), est.predictive_information(x, past=2)),
        (est.local_transfer_entropy(x, y, k=2), est.transfer_entropy(x, y, k=2)),
        (est.local_transfer_entropy(x, y, condition=z), est.transfer_entropy(x, y, condition=z)),
        (est.local_active_information_storage(y, k=2), est.active_information_storage(y, k=2)),
        (est.local_o_information(np.c_[x, y, z]), est.o_information(np.c_[x, y, z])),
    ]  # fmt: skip
    for local, value in pairs:
        assert local.mean() == pytest.approx(value, abs=1e-10)


def test_o_information_closed_form():
    rng = np.random.default_rng(7)
    A = rng.normal(size=(4, 4))
    cov = A @ A.T + np.eye(4)
    X = rng.multivariate_normal(np.zeros(4), cov, size=100_000)
    S = np.cov(X, rowvar=False, ddof=0)
    ld = lambda M: np.linalg.slogdet(M)[1]  # noqa: E731
    m = 4
    tc = 0.5 * (sum(math.log(S[i, i]) for i in range(m)) - ld(S))
    rest = [[j for j in range(m) if j != i] for i in range(m)]
    dtc = 0.5 * (sum(ld(S[np.ix_(r, r)]) for r in rest) - (m - 1) * ld(S))
    est = GaussianEstimator(base="e")
    assert est.total_correlation(X) == pytest.approx(tc, rel=1e-9)
    assert est.dual_total_correlation(X) == pytest.approx(dtc, rel=1e-9)
    assert est.o_information(X) == pytest.approx(tc - dtc, rel=1e-8, abs=1e-12)
    # groups of columns: TC of two groups is their MI
    g = est.total_correlation(X, groups=[[0, 1], [2, 3]])
    assert g == pytest.approx(est.mutual_information(X[:, :2], X[:, 2:]), rel=1e-10)


def test_fast_null_equals_the_estimate_on_reordered_data():
    rng = np.random.default_rng(8)
    A, B, C = rng.normal(size=(400, 2)), rng.normal(size=(400, 1)), rng.normal(size=(400, 2))
    B = B + 0.3 * A[:, :1]
    est = GaussianEstimator(base="e")
    perms = np.stack([rng.permutation(400) for _ in range(5)])
    mi = est._null_distribution(A, B, None, perms)
    cmi = est._null_distribution(A, B, C, perms)
    for r, p in enumerate(perms):
        assert mi[r] == pytest.approx(est._mutual_information(A, B[p]), rel=1e-10)
        assert cmi[r] == pytest.approx(est._conditional_mutual_information(A, B[p], C), rel=1e-10)


def test_analytic_null_is_chi_square():
    # independent data: 2 N I (nats) ~ chi2(dx dy), so p-values are uniform
    rng = np.random.default_rng(10)
    est = GaussianEstimator()
    ps = []
    for _ in range(300):
        x, y = rng.normal(size=(500, 2)), rng.normal(size=(500, 3))
        res = est.significance("mi", x, y, method="analytic")
        ps.append(res.p_value)
        assert res.null.size == 0 and res.method == "analytic"
    assert stats.kstest(ps, "uniform").pvalue > 0.01
    # the statistic itself, by hand
    x, y = rng.normal(size=(500, 2)), rng.normal(size=(500, 3))
    i = est.mutual_information(x, y) * LN2
    p = est.significance("mi", x, y, method="analytic").p_value
    assert p == pytest.approx(stats.chi2.sf(2 * 500 * i, 6), rel=1e-12)
    # and it agrees with a permutation test on a weak dependence
    x = rng.normal(size=800)
    y = 0.08 * x + rng.normal(size=800)
    pa = est.significance("mi", x, y, method="analytic").p_value
    pp = est.significance("mi", x, y, n=2000, seed=1).p_value
    assert abs(math.log(pa) - math.log(pp)) < 1.0


def test_singular_covariance_is_a_clear_error():
    X = np.column_stack([np.arange(10.0), np.ones(10)])
    with pytest.raises(ValueError, match="constant column"):
        GaussianEstimator().entropy(X)
    with pytest.raises(ValueError, match="constant column"):
        GaussianEstimator().mutual_information(np.arange(10.0), 2 * np.arange(10.0))


def test_analytic_is_refused_by_estimators_without_one():
    x = np.random.default_rng(0).normal(size=100)
    with pytest.raises(NotImplementedError, match="analytic"):
        estimators.get("ksg").significance("mi", x, x**3, method="analytic")
