"""The binned estimator's one-column fast path (issue 24) gives the general path's numbers.

``BinnedEstimator.entropy`` / ``predictive_information`` send one plain
float64 column with fixed edges straight to the 1-D kernels; the general path
(``Estimator.entropy(est, x)``, the base class's method: validation,
``_prepare``, ``entropy_kernel`` / ``pi_kernel``) is the reference, bit for bit.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from infomotiv import estimators
from infomotiv.estimators.base import Estimator, UndersamplingWarning

from .caller import points_at_caller


def _walk(T, seed=0):
    return np.cumsum(np.random.default_rng(seed).normal(0, 0.3, T))


@pytest.mark.parametrize("bins", [2, 30, 100, 200])
@pytest.mark.parametrize("kw", [{}, {"normalise": True}, {"base": "e"}, {"base": 10.0}])
@pytest.mark.parametrize("shape", ["1d", "column"])
def test_fast_path_equals_general_path(bins, kw, shape):
    est = estimators.get("binned", bins=bins, range=(-4.0, 4.0), **kw)
    for T in (3, 50, 2000):
        x = _walk(T, seed=T)
        if shape == "column":
            x = x.reshape(-1, 1)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UndersamplingWarning)
            assert est.entropy(x) == Estimator.entropy(est, x)
            assert est.predictive_information(x) == Estimator.predictive_information(est, x)
            for lag, past, future in ((2, 1, 1), (1, 2, 1)):
                if T > 5:
                    assert est.predictive_information(x, lag, past, future) == (
                        Estimator.predictive_information(est, x, lag, past, future)
                    )


def test_fast_path_keeps_warnings_and_errors():
    est = estimators.get("binned", bins=30, range=(-1.0, 1.0))
    with pytest.warns(UndersamplingWarning, match="100 samples for 900 possible") as rec:
        est.predictive_information(np.linspace(-1, 1, 101))
    assert points_at_caller(rec[0], __file__)
    with pytest.warns(UndersamplingWarning, match="10 samples for 30"):
        est.entropy(np.linspace(-1, 1, 10))
    bad = np.linspace(-1, 1, 500)
    bad[7] = np.nan
    for f in (est.entropy, est.predictive_information):
        with pytest.raises(ValueError, match=r"contains 1 NaN"):
            f(bad)
    with pytest.raises(ValueError, match="at least 3 samples"):
        est.predictive_information(np.zeros(2))
    with pytest.raises(TypeError, match="real numbers"):
        est.entropy(np.array(["a", "b"]))


def test_settings_without_fast_path_still_right():
    x = _walk(1000)
    for kw in ({"circular": True}, {"correction": "miller-madow"}, {}):
        rng = (-math.pi, math.pi) if kw else None
        est = estimators.get("binned", bins=12, range=rng, **kw)
        assert est.entropy(x) == Estimator.entropy(est, x)
        assert est.predictive_information(x) == Estimator.predictive_information(est, x)
    # a per-column spec for two columns: the fast path stays out of the way
    two = estimators.get("binned", bins=[4, 6], range=(-3.0, 3.0))
    xy = np.column_stack([x, -x])
    assert two.entropy(xy) == Estimator.entropy(two, xy)
    # integers and non-contiguous columns take the general path
    est = estimators.get("binned", bins=8, range=(0.0, 8.0))
    ints = np.arange(800) % 8  # 100 of each of 8 values: 3 bits
    assert est.entropy(ints) == pytest.approx(3.0)
    wide = np.column_stack([x, x])[:, :1]
    assert est.entropy(wide) == Estimator.entropy(est, wide)


# -- the lag-1 kernel's table sums (issue 24: column sums from the row sums) ---------
def _numpy_lag1_table(s, lo, hi, b):
    """The b x b table of lag-1 bin pairs by numpy: k = floor((v - lo) * w)
    clipped to [0, b - 1] (the documented binning rule)."""
    w = b / (hi - lo) if hi > lo else 0.0
    k = np.clip(np.floor(np.maximum((s - lo) * w, 0.0)), 0, b - 1).astype(np.int64)
    joint = np.zeros(b * b, np.int64)
    np.add.at(joint, k[:-1] * b + k[1:], 1)
    return joint


def test_lag1_kernel_equals_the_full_table_sum_bit_for_bit():
    # _mi_of_rect_table on a numpy-built table is the sum the kernel replaced:
    # the same terms in the same order, so the same bits (the run loop's
    # records depend on it); and the plug-in formula by numpy, to 1e-12
    from infomotiv.estimators import _binned_kernels as K

    rng = np.random.default_rng(24)
    for trial in range(300):
        T = int(rng.integers(2, 2500))
        b = int(rng.choice([1, 2, 3, 30, 64, 65, 100]))
        s = np.cumsum(rng.normal(scale=rng.uniform(0.01, 2.0), size=T))
        if trial % 4 == 0:
            s = np.round(s)  # ties and repeated cells
        if trial % 7 == 0:
            s[:] = s[0]  # a constant series
        lo, hi = float(s.min() - rng.uniform(0, 1)), float(s.max() + rng.uniform(-1, 1))
        joint = _numpy_lag1_table(s, lo, hi, b)
        got = K._pi_1d_lag1(s, lo, hi, b)
        assert got == K._mi_of_rect_table(joint, b, b, T - 1)
        p = joint.reshape(b, b) / (T - 1)
        pa, pb = p.sum(1), p.sum(0)
        nz = p > 0
        ref = float((p[nz] * np.log(p[nz] / np.outer(pa, pb)[nz])).sum())
        assert got == pytest.approx(max(ref, 0.0), abs=1e-12)


def test_fast_path_follows_attributes_assigned_after_a_call():
    x = _walk(2000)
    est = estimators.get("binned", bins=30, range=(-4.0, 4.0))
    est.entropy(x), est.predictive_information(x)  # the one-column plan is made
    for name, value in (("normalise", True), ("base", "e"), ("correction", "miller-madow")):
        setattr(est, name, value)
        fresh = estimators.get("binned", **est.get_params())
        assert est.entropy(x) == Estimator.entropy(fresh, x)
        assert est.predictive_information(x) == Estimator.predictive_information(fresh, x)


def test_fast_path_takes_only_the_int_1_for_lag_past_future():
    x = _walk(500)
    est = estimators.get("binned", bins=10, range=(-4.0, 4.0))
    for lag in (True, np.int64(1), 1):
        try:
            want = Estimator.predictive_information(est, x, lag)
        except (TypeError, ValueError) as e:
            with pytest.raises(type(e)):
                est.predictive_information(x, lag)
        else:
            assert est.predictive_information(x, lag) == want
