"""Binned and pairwise estimators at the edges (issue 12): circular columns,
integers beyond 2**53, ranges wider than the largest float, undersampling."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from infomotiv import estimators
from infomotiv.estimators import UndersamplingWarning
from infomotiv.estimators.binned import BinnedEstimator
from infomotiv.estimators.pairwise import PairwiseEstimator

from .caller import points_at_caller
from .reference import plugin_entropy, plugin_mi


def nearest_centre(v, lo, hi, bins):
    """Brute force: the circular bin of v is the bin centre lo + k P / bins
    nearest to v on the circle of period P = hi - lo."""
    period = hi - lo
    centres = lo + np.arange(bins) * (period / bins)
    diff = np.asarray(v, float)[:, None] - centres[None, :]
    d = np.abs((diff + period / 2) % period - period / 2)
    return d.argmin(axis=1)


@settings(max_examples=100, deadline=None)  # cheap: ~20 ms an example
@given(st.integers(0, 2**31), st.integers(2, 40), st.floats(-5, 5), st.floats(0.5, 10))
def test_circular_bins_are_the_nearest_centre_on_the_circle(seed, bins, lo, width):
    hi = lo + width
    rng = np.random.default_rng(seed)
    # several turns around the circle, both signs
    x = rng.uniform(lo - 3 * width, hi + 3 * width, size=(300, 2))
    est = BinnedEstimator(bins=bins, range=(lo, hi), circular=True, base="e")
    codes = np.column_stack([nearest_centre(x[:, j], lo, hi, bins) for j in range(2)])
    assert est.entropy(x) == pytest.approx(plugin_entropy(codes), abs=1e-12)
    assert est.mutual_information(x[:, 0], x[:, 1]) == pytest.approx(
        plugin_mi(codes[:, 0], codes[:, 1]), abs=1e-12
    )
    # local values are the same codes' -log p
    local = est.local_entropy(x[:, 0])
    _, inv, counts = np.unique(codes[:, 0], return_inverse=True, return_counts=True)
    assert local == pytest.approx(np.log(300 / counts[inv]), abs=1e-12)


def test_hanging_wobble_is_one_symbol_when_circular():
    t = np.arange(2000)
    theta = math.pi + 0.05 * np.sin(0.3 * t)  # wobble about the wrap point
    wrapped = (theta + math.pi) % (2 * math.pi) - math.pi
    plain = BinnedEstimator(bins=30, range=(-math.pi, math.pi))
    circ = BinnedEstimator(bins=30, range=(-math.pi, math.pi), circular=True)
    assert plain.entropy(wrapped) == pytest.approx(1.0, abs=0.01)  # first and last bin
    assert plain.predictive_information(wrapped) > 0.4  # 0.55 bits of "swing"
    assert circ.entropy(wrapped) == 0.0
    assert circ.predictive_information(wrapped) == 0.0
    # a real swing still spreads over the bins
    swing = (np.linspace(0, 20 * math.pi, 2000) + math.pi) % (2 * math.pi) - math.pi
    assert circ.entropy(swing) == pytest.approx(math.log2(30), abs=0.01)


def test_circular_per_column_pi_te_and_pairwise_equal_reference():
    rng = np.random.default_rng(3)
    S = np.cumsum(rng.normal(0, 0.4, size=(400, 3)), axis=0)  # drifts over many turns
    rngs = [(-math.pi, math.pi), (-4.0, 4.0), (0.0, 1.0)]
    circ = [True, False, True]
    est = BinnedEstimator(bins=[6, 5, 4], range=rngs, circular=circ, base="e")
    codes = np.column_stack(
        [
            nearest_centre(S[:, 0], -math.pi, math.pi, 6),
            np.clip(np.floor((S[:, 1] + 4.0) * (5 / 8.0)), 0, 4).astype(int),
            nearest_centre(S[:, 2], 0.0, 1.0, 4),
        ]
    )
    assert est.predictive_information(S) == pytest.approx(
        plugin_mi(codes[:-1], codes[1:]), abs=1e-12
    )
    # TE of column 0 -> column 2 (k = l = 1): I(x_{t+1}; y_t | x_t) from brute-force codes
    te = BinnedEstimator(bins=6, range=rngs[0], circular=True, base="e")
    cs, ct = (nearest_centre(S[:, j], -math.pi, math.pi, 6) for j in (0, 2))
    f, y, x = ct[1:], cs[:-1], ct[:-1]
    want = (
        plugin_entropy(np.column_stack([f, x]))
        + plugin_entropy(np.column_stack([y, x]))
        - plugin_entropy(np.column_stack([f, y, x]))
        - plugin_entropy(x)
    )
    assert te.transfer_entropy(S[:, 0], S[:, 2]) == pytest.approx(want, abs=1e-12)
    # pairwise: circular per sensor, each pair binned like the reference codes
    pw = PairwiseEstimator(pairs="all", bins=[6, 5, 4], range=rngs, circular=circ, base="e")
    h = sum(plugin_entropy(codes[:, [k, l]]) for k, l in [(0, 1), (0, 2), (1, 2)])
    assert pw.entropy(S) == pytest.approx(h, abs=1e-12)
    pi = sum(plugin_mi(codes[:-1, [k, l]], codes[1:, [k, l]]) for k, l in [(0, 1), (0, 2), (1, 2)])
    assert pw.predictive_information(S) == pytest.approx(pi, abs=1e-12)
    # one circular flag and one range for every sensor: same as the loop over pairs
    pw1 = PairwiseEstimator(pairs="all", bins=5, range=(-1.0, 1.0), circular=True, base="e")
    ref = BinnedEstimator(bins=5, range=(-1.0, 1.0), circular=True, base="e")
    want = sum(ref.predictive_information(S[:, [k, l]]) for k, l in [(0, 1), (0, 2), (1, 2)])
    assert pw1.predictive_information(S) == pytest.approx(want, abs=1e-12)


def test_circular_default_is_off_and_changes_nothing():
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, size=(500, 1))
    a = BinnedEstimator(bins=30, range=(-1, 1), normalise=True)
    b = BinnedEstimator(bins=30, range=(-1, 1), normalise=True, circular=False)
    assert a.predictive_information(x) == b.predictive_information(x)
    assert a.get_params()["circular"] is False


@pytest.mark.parametrize(
    "params, match",
    [
        ({"circular": True}, "circular columns need range"),
        ({"circular": "yes", "range": (0, 1)}, "circular must be True or False"),
        ({"circular": [], "range": (0, 1)}, "non-empty sequence"),
        ({"circular": True, "range": (-1e308, 1e308)}, "overflows"),
    ],
)
def test_circular_bad_parameters(params, match):
    with pytest.raises((ValueError, TypeError), match=match):
        BinnedEstimator(**params)


def test_circular_per_column_length_is_checked():
    est = BinnedEstimator(bins=4, range=(0, 1), circular=[True, False])
    with pytest.raises(ValueError, match="circular has 2 entries but x has 3 column"):
        est.entropy(np.zeros((10, 3)))


# -- integers beyond 2**53 ---------------------------------------------------------------------
def test_integers_beyond_2_53_are_binned_exactly():
    x = np.array([2**53, 2**53 + 1, 2**53 + 2, 2**53 + 3] * 25)
    assert float(x[1]) == float(x[0])  # float64 merges them
    est = BinnedEstimator()
    assert est.entropy(x) == pytest.approx(2.0, abs=1e-12)
    assert estimators.get("pairwise", pairs=1).entropy(np.column_stack([x, x[::-1]])) == (
        pytest.approx(2.0, abs=1e-12)
    )
    # uint64 and int64 extremes, against the exact codes
    u = np.array([2**64 - 1, 2**64 - 2, 2**64 - 3, 2**64 - 4], dtype=np.uint64).repeat(3)
    assert BinnedEstimator(bins=4).entropy(u) == pytest.approx(2.0, abs=1e-12)
    i = np.array([-(2**63), 2**63 - 1, -(2**63) + 1, 0], dtype=np.int64)
    codes = [0, 3, 0, 1]  # floor((v - min) * 4 / (max - min)), exactly
    assert BinnedEstimator(bins=4, base="e").entropy(i) == pytest.approx(
        plugin_entropy(np.array(codes)), abs=1e-12
    )
    # PI and MI of big integers: the same as of the shifted small ones
    rng = np.random.default_rng(1)
    small = rng.integers(0, 7, size=(300, 2))
    big = small + 2**60
    est = BinnedEstimator(bins=7)
    assert est.predictive_information(big) == est.predictive_information(small)
    assert est.mutual_information(big[:, 0], big[:, 1]) == est.mutual_information(
        small[:, 0], small[:, 1]
    )


def test_big_integers_with_a_fixed_range_are_refused():
    with pytest.raises(ValueError, match="x holds integers beyond 2\\*\\*53.*fixed range"):
        BinnedEstimator(range=(0, 1)).entropy(np.array([2**60, 1, 2]))


# -- ranges wider than the largest float ------------------------------------------------------
def test_range_wider_than_the_largest_float():
    x = np.array([-1e308, 0, 1e308, 5e307])
    # data-adaptive: floor((v + 1e308) * 30 / 2e308) = 0, 15, 29 (clipped), 22
    assert BinnedEstimator().entropy(x) == pytest.approx(2.0, abs=1e-12)
    # fixed range, 4 bins: 0, 2, 3, 3
    fixed = BinnedEstimator(bins=4, range=(-1e308, 1e308))
    assert fixed.entropy(x) == pytest.approx(1.5, abs=1e-12)
    pw = PairwiseEstimator(pairs=1, bins=4, range=(-1e308, 1e308))
    assert pw.entropy(np.column_stack([x, x])) == pytest.approx(1.5, abs=1e-12)
    pw = PairwiseEstimator(pairs=1)
    assert pw.entropy(np.column_stack([x, x])) == pytest.approx(2.0, abs=1e-12)
    # the same bins as for the data scaled into a normal range
    rng = np.random.default_rng(2)
    y = rng.uniform(-1, 1, size=(500, 2)) * 1.7e308
    est = BinnedEstimator(bins=9, base="e")
    assert est.mutual_information(y[:, 0], y[:, 1]) == pytest.approx(
        est.mutual_information(y[:, 0] / 1e300, y[:, 1] / 1e300), abs=1e-12
    )


# -- undersampling --------------------------------------------------------------------------
def _ar_pair(T, seed=0):
    rng = np.random.default_rng(seed)
    x = np.zeros(T)
    y = np.zeros(T)
    for t in range(1, T):
        x[t] = 0.6 * x[t - 1] + rng.normal()
        y[t] = 0.8 * x[t - 1] + 0.3 * y[t - 1] + 0.5 * rng.normal()
    return x, y


def test_undersampling_warns_once_with_measure_samples_and_cells():
    x, y = _ar_pair(2000)
    est = BinnedEstimator()
    with pytest.warns(UndersamplingWarning) as rec:
        est.transfer_entropy(x, y)
    assert len(rec) == 1
    msg = str(rec[0].message)
    assert "\n" not in msg
    assert "transfer_entropy" in msg and "1999 samples" in msg and "27,000" in msg
    assert "fewer bins" in msg
    assert issubclass(UndersamplingWarning, Warning)
    # the warning points at the caller, not into the library
    assert points_at_caller(rec[0], __file__)


@pytest.mark.parametrize(
    "call, cells",
    [
        (lambda e, a: e.entropy(a[:, :2]), 30**2),
        (lambda e, a: e.mutual_information(a[:, 0], a[:, 1]), 30**2),
        (lambda e, a: e.predictive_information(a[:, :2]), 30**4),
        (lambda e, a: e.predictive_information(a[:, 0], past=2, future=2), 30**4),
        (lambda e, a: e.conditional_mutual_information(a[:, 0], a[:, 1], a[:, 2]), 30**3),
        (lambda e, a: e.local_mutual_information(a[:, 0], a[:, 1]), 30**2),
    ],
)
def test_undersampling_warning_counts_the_joint_cells(call, cells):
    a = np.random.default_rng(0).normal(size=(500, 3))
    with pytest.warns(UndersamplingWarning, match=f" {cells:,} possible joint cells"):
        call(BinnedEstimator(), a)


def test_no_warning_when_the_table_is_small():
    x, y = _ar_pair(2000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        BinnedEstimator(bins=4).transfer_entropy(x, y)
        BinnedEstimator(bins=30).predictive_information(x)  # 900 cells, 1999 samples
        PairwiseEstimator(pairs=1, bins=6).predictive_information(np.column_stack([x, y]))


def test_pairwise_warns_per_pair():
    x, y = _ar_pair(500)
    with pytest.warns(UndersamplingWarning, match="pairwise predictive_information .per pair.: "
                      "499 samples for 10,000"):  # fmt: skip
        PairwiseEstimator(pairs=1, bins=10).predictive_information(np.column_stack([x, y]))
