"""The Gaussian estimator: infomotiv's conformance suite and closed-form values."""

import math

import numpy as np
import pytest
from infomotiv import estimators
from infomotiv.testing import check_estimator, estimator_checks

from infomotiv_example_plugin.gaussian import GaussianEstimator


@pytest.mark.parametrize("check", estimator_checks(), ids=lambda c: c.__name__)
@pytest.mark.parametrize("base", [2, "e"])
def test_conformance(check, base):
    check(lambda: GaussianEstimator(base=base))


def test_check_estimator_runs_the_whole_suite():
    check_estimator(GaussianEstimator)


def test_registered_through_its_entry_point():
    assert "example-gaussian" in estimators.available()
    spec = estimators.registry.spec("example-gaussian")
    assert spec.distribution == "infomotiv-example-plugin"
    assert isinstance(estimators.get("example-gaussian", base="e"), GaussianEstimator)


def _correlated(rho, n=200_000, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n)
    y = rho * x + math.sqrt(1 - rho * rho) * rng.standard_normal(n)
    return x, y


@pytest.mark.parametrize("rho", [0.0, 0.5, -0.9])
def test_mi_of_a_bivariate_normal(rho):
    # I = -1/2 log(1 - rho^2) (Cover & Thomas, Example 8.5.1)
    x, y = _correlated(rho)
    got = GaussianEstimator(base="e").mutual_information(x, y)
    assert got == pytest.approx(-0.5 * math.log(1 - rho * rho), abs=3e-3)


def test_entropy_equals_the_closed_form_of_the_sample_covariance():
    rng = np.random.default_rng(1)
    A = np.array([[2.0, 0.0, 0.0], [0.5, 1.0, 0.0], [-1.0, 0.3, 0.2]])
    X = rng.standard_normal((500, 3)) @ A.T
    C = np.cov(X, rowvar=False, ddof=0)
    ref = 0.5 * math.log((2 * math.pi * math.e) ** 3 * np.linalg.det(C))
    assert GaussianEstimator(base="e").entropy(X) == pytest.approx(ref, rel=1e-12)
    # population value: 1/2 log((2 pi e)^3 det(A A^T)), within sampling error
    pop = 0.5 * math.log((2 * math.pi * math.e) ** 3 * np.linalg.det(A @ A.T))
    assert GaussianEstimator(base="e").entropy(X) == pytest.approx(pop, abs=0.1)


def test_pi_of_an_ar1_process():
    # s_t = a s_{t-1} + e_t: corr(s_t, s_{t+1}) = a, so PI = -1/2 log2(1 - a^2) bits
    a, n = 0.8, 100_000
    rng = np.random.default_rng(2)
    e = rng.standard_normal(n)
    s = np.empty(n)
    s[0] = e[0] / math.sqrt(1 - a * a)
    for t in range(1, n):
        s[t] = a * s[t - 1] + e[t]
    got = GaussianEstimator().predictive_information(s)
    assert got == pytest.approx(-0.5 * math.log2(1 - a * a), abs=0.01)


def test_local_values_average_to_the_estimate():
    x, y = _correlated(0.6, n=2000, seed=3)
    est = GaussianEstimator()
    assert est.local_entropy(x).mean() == pytest.approx(est.entropy(x), abs=1e-12)
    assert est.local_mutual_information(x, y).mean() == pytest.approx(
        est.mutual_information(x, y), abs=1e-12
    )


def test_transfer_entropy_finds_the_driving_direction():
    rng = np.random.default_rng(4)
    n = 5000
    src = rng.standard_normal(n)
    tgt = np.zeros(n)
    for t in range(1, n):
        tgt[t] = 0.3 * tgt[t - 1] + 0.8 * src[t - 1] + 0.5 * rng.standard_normal()
    est = GaussianEstimator()
    assert est.transfer_entropy(src, tgt) > 0.5 > est.transfer_entropy(tgt, src)


def test_constant_column_is_a_clear_error():
    X = np.column_stack([np.arange(10.0), np.ones(10)])
    with pytest.raises(ValueError, match="constant column"):
        GaussianEstimator().entropy(X)


def test_bad_base():
    with pytest.raises(ValueError):
        GaussianEstimator(base=1)
