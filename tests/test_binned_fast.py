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
    assert rec[0].filename == __file__  # points at the caller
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
