"""The streaming binned estimator against the batch estimator on the same window,
and against a brute-force weighted plug-in for decaying counts."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from infomotiv.estimators import BinnedEstimator, OnlineBinned
from infomotiv.estimators.base import UndersamplingWarning

TOL = 1e-12


def _stream(n, seed=0, d=1):
    rng = np.random.default_rng(seed)
    x = np.sin(np.cumsum(rng.normal(scale=0.3, size=(n, d)), axis=0))
    return x[:, 0] if d == 1 else x


def _batch_value(batch, measure, w, wy=None):
    if measure == "entropy":
        return batch.entropy(w), batch.local_entropy(w)[-1]
    if measure == "pi":
        return batch.predictive_information(w), batch.local_predictive_information(w)[-1]
    return batch.mutual_information(w, wy), batch.local_mutual_information(w, wy)[-1]


@pytest.mark.parametrize("measure", ["entropy", "pi", "mi"])
@pytest.mark.parametrize("correction", ["none", "miller-madow"])
@pytest.mark.parametrize("circular", [False, True])
def test_value_and_local_equal_the_batch_estimator_after_every_update(
    measure, correction, circular
):
    W, n = 40, 400
    x = _stream(n)
    y = np.roll(x, 3) + 0.2 * np.random.default_rng(1).normal(size=n)
    kw = dict(bins=6, range=(-1, 1), circular=circular)
    online = OnlineBinned(measure, window=W, correction=correction, **kw)
    batch = BinnedEstimator(correction=correction, **kw)
    plug = BinnedEstimator(**kw)  # local values are plug-in ones
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndersamplingWarning)
        for t in range(n):
            local = online.update((x[t], y[t]) if measure == "mi" else x[t])
            lo = max(0, t - W + 1)
            w, wy = x[lo : t + 1], y[lo : t + 1]
            if len(w) < 3:
                continue
            ref, _ = _batch_value(batch, measure, w, wy)
            _, ref_local = _batch_value(plug, measure, w, wy)
            assert abs(online.value - ref) <= TOL, (t, online.value, ref)
            assert abs(local - ref_local) <= TOL, (t, local, ref_local)


def test_pi_of_two_sensors_with_per_column_bins_lag_and_base():
    W = 60
    x = _stream(300, d=2)
    kw = dict(bins=(5, 4), range=((-1, 1), (-1.2, 1.2)), base="e")
    online = OnlineBinned("pi", window=W, lag=2, **kw)
    batch = BinnedEstimator(**kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndersamplingWarning)
        for t in range(len(x)):
            local = online.update(x[t])
            if t >= 4:
                w = x[max(0, t - W + 1) : t + 1]
                assert abs(online.value - batch.predictive_information(w, lag=2)) <= TOL
                assert abs(local - batch.local_predictive_information(w, lag=2)[-1]) <= TOL


def test_mi_of_vectors_normalised():
    rng = np.random.default_rng(3)
    xs = rng.uniform(-1, 1, size=(200, 2))
    ys = np.clip(xs[:, :1] + 0.3 * rng.normal(size=(200, 1)), -1, 1)
    kw = dict(bins=4, range=(-1, 1), normalise=True)
    online = OnlineBinned("mi", window=50, **kw)
    online.update_many((xs, ys))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndersamplingWarning)
        ref = BinnedEstimator(**kw).mutual_information(xs[-50:], ys[-50:])
    assert abs(online.value - ref) <= TOL
    assert 0.0 < online.value <= 1.0


def test_no_drift_over_a_long_stream():
    x = _stream(200_000, seed=5)
    online = OnlineBinned("pi", window=1000, bins=30, range=(-1, 1))
    online.update_many(x)
    ref = BinnedEstimator(bins=30, range=(-1, 1)).predictive_information(x[-1000:])
    assert abs(online.value - ref) <= TOL


def test_update_many_equals_repeated_update_and_running_values():
    x = _stream(500, seed=2)
    a = OnlineBinned("pi", window=100, bins=8, range=(-1, 1))
    b = OnlineBinned("pi", window=100, bins=8, range=(-1, 1))
    c = OnlineBinned("pi", window=100, bins=8, range=(-1, 1))
    locals_a = a.update_many(x)
    locals_b, values_b = [], []
    for v in x:
        locals_b.append(b.update(float(v)))
        values_b.append(b.value)
    running = c.update_many(x, running=True)
    np.testing.assert_array_equal(locals_a, locals_b)  # NaN at the first sample on both
    assert math.isnan(locals_a[0])
    np.testing.assert_array_equal(running, values_b)
    assert a.value == b.value == c.value


def test_block_updates_compose():
    x = _stream(300, seed=4)
    whole = OnlineBinned("entropy", window=64, bins=10, range=(-1, 1))
    parts = OnlineBinned("entropy", window=64, bins=10, range=(-1, 1))
    np.testing.assert_array_equal(
        whole.update_many(x), np.concatenate([parts.update_many(x[:77]), parts.update_many(x[77:])])
    )
    assert whole.value == parts.value


def _weighted_plugin(codes_a, codes_b, weights, measure):
    """Brute force: plug-in entropy / MI of weighted samples, in nats."""

    def h(keys):
        tot = weights.sum()
        acc = {}
        for k, w in zip(keys, weights, strict=True):
            acc[k] = acc.get(k, 0.0) + w
        p = np.array(list(acc.values())) / tot
        return -np.sum(p * np.log(p))

    if measure == "entropy":
        return h(list(codes_a))
    return h(list(codes_a)) + h(list(codes_b)) - h(list(zip(codes_a, codes_b, strict=True)))


@pytest.mark.parametrize("measure", ["entropy", "pi"])
def test_half_life_equals_brute_force_weighted_plugin(measure):
    # half_life = 3 makes the increment pass 1e100 after ~1000 samples: the
    # rescaling path runs several times in 4000 samples
    half = 3.0
    x = _stream(4000, seed=7)
    online = OnlineBinned(measure, half_life=half, bins=7, range=(-1, 1), base="e")
    online.update_many(x)
    codes = np.minimum(np.floor((x + 1) * 3.5), 6).astype(int)
    if measure == "entropy":
        a, b = codes, None
    else:
        a, b = codes[:-1], codes[1:]
    ages = np.arange(len(a))[::-1]
    weights = 2.0 ** (-ages / half)
    ref = _weighted_plugin(a, b, weights, measure)
    assert abs(online.value - ref) <= 1e-10


def test_reset_empties_the_window():
    x = _stream(200)
    a = OnlineBinned("pi", window=50, bins=8, range=(-1, 1))
    a.update_many(x)
    a.reset()
    assert math.isnan(a.value)
    b = OnlineBinned("pi", window=50, bins=8, range=(-1, 1))
    np.testing.assert_array_equal(a.update_many(x[:120]), b.update_many(x[:120]))
    assert a.value == b.value


@settings(max_examples=40)
@given(
    st.lists(st.floats(-2, 2), min_size=3, max_size=60),
    st.integers(2, 20),
    st.integers(1, 6),
    st.sampled_from(["entropy", "pi"]),
)
def test_property_any_stream_any_window(values, window, bins, measure):
    x = np.array(values)
    online = OnlineBinned(measure, window=window, bins=bins, range=(-1.5, 1.5))
    online.update_many(x)
    w = x[-window:]
    batch = BinnedEstimator(bins=bins, range=(-1.5, 1.5))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndersamplingWarning)
        if measure == "entropy":
            ref = batch.entropy(w) if len(w) >= 2 else 0.0
        elif len(w) >= 3:
            ref = batch.predictive_information(w)
        else:
            return  # one pair: the batch estimator needs two
    assert abs(online.value - ref) <= TOL


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(measure="te"), "measure must be one of"),
        (dict(range=None), "range is required"),
        (dict(window=1), "window must be >= 2"),
        (dict(window=10, half_life=5), "window or half_life, not both"),
        (dict(half_life=0), "half_life must be >"),
        (dict(half_life=5, correction="miller-madow"), "needs whole counts"),
        (dict(correction="grassberger"), "correction must be one of"),
        (dict(window=3, lag=3), "lag must be < window"),
    ],
)
def test_bad_parameters_are_named(kwargs, match):
    kw = dict(measure="pi", bins=5, range=(-1, 1))
    kw.update(kwargs)
    with pytest.raises(ValueError, match=match):
        OnlineBinned(**kw)


def test_bad_samples_are_named_and_change_nothing():
    a = OnlineBinned("pi", window=20, bins=5, range=(-1, 1))
    a.update_many(_stream(30))
    before = a.value
    with pytest.raises(ValueError, match="NaN or infinity"):
        a.update(float("nan"))
    assert a.value == before
    with pytest.raises(ValueError, match=r"a sample is 1 number\(s\)"):
        a.update([0.1, 0.2])
    with pytest.raises(ValueError, match=r"sample 2 of the block holds NaN"):
        a.update_many([0.1, 0.2, np.inf, 0.3])
    with pytest.raises(ValueError, match="2 column"):
        a.update_many(np.zeros((3, 2)))
    m = OnlineBinned("mi", window=20, bins=5, range=(-1, 1))
    with pytest.raises(ValueError, match=r"pair \(x, y\)"):
        m.update(0.3)
    with pytest.raises(ValueError, match="differ in length"):
        m.update_many((np.zeros(3), np.zeros(4)))
    with pytest.raises(ValueError, match="count cells"):
        OnlineBinned("pi", window=20, bins=100, range=(-1, 1)).update(np.zeros(3))
