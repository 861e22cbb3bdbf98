"""k-NN estimators' ``standardise`` (issue 12): results do not depend on units."""

import math

import numpy as np
import pytest

from infomotiv import estimators
from infomotiv.estimators.ksg import KSGEstimator
from infomotiv.estimators.pairwise import PairwiseEstimator


def _gauss(n, rho, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n)
    y = rho * x + math.sqrt(1 - rho**2) * rng.standard_normal(n)
    return x, y


def test_mi_of_a_rescaled_gaussian_pair_does_not_depend_on_the_unit():
    x, y = _gauss(2000, 0.77)
    truth = -0.5 * math.log(1 - 0.77**2)  # 0.45 nats
    est = KSGEstimator(base="e")  # standardise=True is the default
    values = [est.mutual_information(c * x, y) for c in (1.0, 10.0, 1000.0, 1e-3)]
    assert max(values) - min(values) < 1e-9
    assert values[0] == pytest.approx(truth, abs=0.05)
    raw = KSGEstimator(base="e", standardise=False)
    assert raw.mutual_information(1000 * x, y) < 0.1  # the raw metric collapses (issue 12)


def test_columns_of_very_different_scales():
    rng = np.random.default_rng(1)
    X = rng.standard_normal((2000, 2))
    Y = X + 0.7 * rng.standard_normal((2000, 2))
    est = KSGEstimator(base="e")
    same = est.mutual_information(X, Y)
    scaled = est.mutual_information(X * [1e3, 1e-3], Y * [1.0, 50.0])
    assert scaled == pytest.approx(same, abs=1e-9)
    # truth: two independent channels of SNR 1 / 0.49
    truth = 2 * 0.5 * math.log(1 + 1 / 0.49)
    assert same == pytest.approx(truth, abs=0.1)
    raw = KSGEstimator(base="e", standardise=False).mutual_information(
        X * [1e3, 1e-3], Y * [1.0, 50.0]
    )
    assert abs(raw - truth) > 0.5


def test_cmi_te_pi_are_invariant_under_affine_maps_of_columns():
    rng = np.random.default_rng(2)
    T = 600
    s = np.zeros((T, 2))
    for t in range(1, T):
        s[t, 0] = 0.7 * s[t - 1, 0] + rng.normal()
        s[t, 1] = 0.6 * s[t - 1, 0] + 0.2 * s[t - 1, 1] + 0.5 * rng.normal()
    a, b = np.array([300.0, 0.02]), np.array([-5.0, 1e3])
    S2 = s * a + b
    est = KSGEstimator(k=3, base="e")
    assert est.predictive_information(S2) == pytest.approx(est.predictive_information(s), abs=1e-9)
    assert est.transfer_entropy(S2[:, 0], S2[:, 1]) == pytest.approx(
        est.transfer_entropy(s[:, 0], s[:, 1]), abs=1e-9
    )
    z = rng.standard_normal(T)
    assert est.conditional_mutual_information(S2[:, 0], S2[:, 1], 1e4 * z) == pytest.approx(
        est.conditional_mutual_information(s[:, 0], s[:, 1], z), abs=1e-9
    )


def test_standardised_equals_raw_on_standardised_data():
    rng = np.random.default_rng(3)
    X = rng.standard_normal((500, 2)) * [7.0, 0.1] + [3.0, -1.0]
    Y = X[:, :1] ** 2 + rng.standard_normal((500, 1))
    Xs = (X - X.mean(axis=0)) / X.std(axis=0)  # population std, by hand
    Ys = (Y - Y.mean(axis=0)) / Y.std(axis=0)
    for algorithm in (1, 2):
        got = KSGEstimator(algorithm=algorithm).mutual_information(X, Y)
        raw = KSGEstimator(algorithm=algorithm, standardise=False).mutual_information(Xs, Ys)
        assert got == pytest.approx(raw, abs=1e-12)


def test_entropy_is_reported_in_the_data_units():
    rng = np.random.default_rng(4)
    X = rng.standard_normal((3000, 2))
    est = KSGEstimator(base="e")
    h = est.entropy(X)
    # H(cX) = H(X) + d log c, exactly what the change of variables says
    assert est.entropy(X * [10.0, 0.5]) == pytest.approx(h + math.log(10) + math.log(0.5), abs=1e-9)
    # and close to the Gaussian closed form (2 pi e)^d
    assert h == pytest.approx(math.log(2 * math.pi * math.e), abs=0.1)
    local = est.local_entropy(X * 3.0)
    assert local.mean() == pytest.approx(est.entropy(X * 3.0), abs=1e-12)


def test_constant_column_is_left_alone():
    rng = np.random.default_rng(5)
    x = rng.standard_normal(300)
    X = np.column_stack([x, np.full(300, 4.0)])
    est = KSGEstimator(base="e", noise=1e-8)
    assert math.isfinite(est.mutual_information(X, x + rng.standard_normal(300)))


def test_pairwise_with_ksg_inherits_standardise():
    rng = np.random.default_rng(6)
    S = np.cumsum(rng.standard_normal((400, 3)), axis=0)
    pw = PairwiseEstimator(estimator="ksg", pairs="all", k=3, base="e")
    scaled = S * [1e3, 1.0, 1e-3]
    assert pw.predictive_information(scaled) == pytest.approx(
        pw.predictive_information(S), abs=1e-9
    )
    raw = PairwiseEstimator(estimator="ksg", pairs="all", k=3, base="e", standardise=False)
    ref = KSGEstimator(k=3, base="e", standardise=False)
    want = sum(ref.predictive_information(scaled[:, list(p)]) for p in raw._draw(3, "s"))
    assert raw.predictive_information(scaled) == pytest.approx(want, abs=1e-12)
    assert pw.get_params()["estimator"] == "ksg"


def test_standardise_is_a_documented_bool_parameter():
    assert KSGEstimator().get_params()["standardise"] is True
    assert "standardise : bool, default True" in KSGEstimator.__doc__
    with pytest.raises(TypeError, match="standardise must be True or False"):
        estimators.get("ksg", standardise="yes")
