"""From a mutmut run over infomotiv/estimators/online.py (scripts/mutation.py est-online,
2026-12-23): tests for the survivors that change a result or a user-visible behaviour
of OnlineBinned (documented defaults, exact error messages naming the argument, bounds,
Miller-Madow with a window, mi with different column counts, small blocks, scalars,
normalised values), each against the batch binned estimator on the same window or a
hand count."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from infomotiv import estimators
from infomotiv.estimators import online as online_mod
from infomotiv.estimators.online import OnlineBinned

R = (-1.0, 1.0)


def _stream(n, seed=0, d=1):
    rng = np.random.default_rng(seed)
    x = np.sin(np.cumsum(rng.normal(scale=0.4, size=(n, d)), axis=0))
    return x[:, 0] if d == 1 else x


def _raises(exc, message):
    return pytest.raises(exc, match="^" + re.escape(message) + "$")


# -- documented defaults -----------------------------------------------------------
def test_defaults_are_pi_30_bins_window_1000_lag_1_base_2():
    est = OnlineBinned(range=R)
    assert (est.measure, est.bins, est.window, est.lag, est.half_life) == ("pi", 30, 1000, 1, None)
    x = _stream(1100)
    est.update_many(x)
    batch = estimators.get("binned", bins=30, range=R, base=2)
    assert est.n == 999.0
    assert est.value == pytest.approx(batch.predictive_information(x[-1000:]), abs=1e-12)


# -- constructor errors ------------------------------------------------------------
@pytest.mark.parametrize("lag", [0, -1])
def test_lag_below_one_names_lag(lag):
    with _raises(ValueError, f"lag must be >= 1, got {lag}"):
        OnlineBinned("pi", window=10, lag=lag, range=R)


def test_lag_that_is_not_an_integer_names_lag():
    with _raises(TypeError, "lag must be an integer, got 1.5"):
        OnlineBinned("pi", window=10, lag=1.5, range=R)


@pytest.mark.parametrize("half_life", [0, -2.0])
def test_half_life_not_positive_names_half_life(half_life):
    with _raises(ValueError, f"half_life must be > 0.0, got {float(half_life)}"):
        OnlineBinned("entropy", half_life=half_life, range=R)


def test_half_life_below_one_is_accepted_and_decays_as_documented():
    # any positive half-life: weights 2**(-age / h), against a hand-weighted plug-in
    h = 0.5
    x = np.array([0.1, -0.7, 0.3, 0.15, -0.6, 0.8])
    est = OnlineBinned("entropy", half_life=h, bins=4, range=R)
    est.update_many(x)
    codes = np.minimum(((x + 1) / 2 * 4).astype(int), 3)
    w = 2.0 ** (-(len(x) - 1 - np.arange(len(x))) / h)
    p = np.bincount(codes, weights=w, minlength=4) / w.sum()
    p = p[p > 0]
    assert est.value == pytest.approx(-(p * np.log2(p)).sum(), abs=1e-12)


def test_window_and_half_life_together_message():
    with _raises(ValueError, "give window or half_life, not both"):
        OnlineBinned("entropy", window=10, half_life=3.0, range=R)


def test_miller_madow_with_half_life_message():
    msg = "correction='miller-madow' needs whole counts: use a window, not half_life"
    with _raises(ValueError, msg):
        OnlineBinned("entropy", half_life=3.0, correction="miller-madow", range=R)


def test_range_required_message():
    msg = (
        "range is required: a stream has no data-adaptive edges; give (lo, hi) "
        "or one (lo, hi) per column"
    )
    with _raises(ValueError, msg):
        OnlineBinned("entropy", window=10)


def test_range_whose_width_overflows_message():
    # hi + lo is 0 here; only the width hi - lo overflows
    with _raises(ValueError, "range width hi - lo overflows a float; use a narrower range"):
        OnlineBinned("entropy", window=10, range=(-1e308, 1e308))


def test_normalise_not_bool_message():
    with _raises(TypeError, "normalise must be True or False, got 'yes'"):
        OnlineBinned("entropy", window=10, range=R, normalise="yes")


def test_bins_and_circular_are_checked_at_construction():
    with _raises(ValueError, "bins must be >= 1, got 0"):
        OnlineBinned("entropy", window=10, range=R, bins=0)
    with pytest.raises(TypeError, match="must be True or False, got 'yes'"):
        OnlineBinned("entropy", window=10, range=R, circular="yes")


# -- block errors ------------------------------------------------------------------
def test_samples_that_are_not_numbers_name_samples():
    est = OnlineBinned("entropy", window=10, range=R)
    with _raises(ValueError, "samples must be numbers, (n,) or (n, d)"):
        est.update_many(["a", "b"])


def test_samples_of_three_dimensions_name_samples_and_shape():
    est = OnlineBinned("pi", window=10, range=R)
    with _raises(ValueError, "samples must be (n,) or (n, d), got shape (2, 2, 2)"):
        est.update_many(np.zeros((2, 2, 2)))


def test_mi_blocks_name_xs_and_ys():
    est = OnlineBinned("mi", window=10, range=R)
    with _raises(ValueError, "xs must be numbers, (n,) or (n, d)"):
        est.update_many((["a", "b"], [0.1, 0.2]))
    with _raises(ValueError, "ys must be numbers, (n,) or (n, d)"):
        est.update_many(([0.1, 0.2], ["a", "b"]))
    with _raises(ValueError, "ys must be (n,) or (n, d), got shape (2, 1, 1)"):
        est.update_many(([0.1, 0.2], np.zeros((2, 1, 1))))


def test_mi_block_that_is_not_a_pair_message():
    est = OnlineBinned("mi", window=10, range=R)
    with _raises(ValueError, "'mi' samples are a pair (xs, ys) of arrays"):
        est.update_many(np.zeros(5))


def test_mi_lengths_differ_message_gives_the_row_counts():
    est = OnlineBinned("mi", window=10, range=R)
    with _raises(ValueError, "xs and ys differ in length: 5 != 4"):
        est.update_many((np.zeros((5, 2)), np.zeros((4, 3))))


def test_column_count_change_message_mi():
    est = OnlineBinned("mi", window=10, bins=3, range=R)
    est.update_many((np.zeros((3, 2)), np.zeros((3, 3))))
    msg = "OnlineBinned: samples of 1 + 4 column(s), but the stream has 2 + 3"
    with _raises(ValueError, msg):
        est.update_many((np.zeros((3, 1)), np.zeros((3, 4))))


def test_column_count_change_message_pi():
    est = OnlineBinned("pi", window=10, bins=3, range=R)
    est.update_many(np.zeros((3, 2)))
    with _raises(ValueError, "OnlineBinned: samples of 3 column(s), but the stream has 2"):
        est.update_many(np.zeros((3, 3)))


# -- single-sample errors ----------------------------------------------------------
def test_sample_shape_message_pi_after_a_scalar_stream():
    est = OnlineBinned("pi", window=10, range=R)
    est.update(0.5)
    msg = "OnlineBinned 'pi': a sample is 1 number(s) (set by the first), got [0.1, 0.2]"
    with _raises(ValueError, msg):
        est.update([0.1, 0.2])


def test_a_float_for_a_one_plus_one_mi_stream_is_rejected():
    est = OnlineBinned("mi", window=10, range=R)
    est.update((0.1, 0.2))
    msg = "OnlineBinned 'mi': a sample is a pair (x, y) of 1 and 1 number(s) (set by the first)"
    with _raises(ValueError, msg + ", got 0.5"):
        est.update(0.5)


def test_sample_shape_message_mi_names_both_column_counts():
    est = OnlineBinned("mi", window=10, range=R)
    est.update(([0.1, 0.2], [0.3]))
    msg = (
        "OnlineBinned 'mi': a sample is a pair (x, y) of 2 and 1 number(s) (set by the first), "
        "got ([0.1, 0.2, 0.3], [0.3])"
    )
    with _raises(ValueError, msg):
        est.update(([0.1, 0.2, 0.3], [0.3]))


# -- results against the batch estimator ---------------------------------------------
@pytest.mark.parametrize("dx,dy", [(2, 1), (1, 2), (2, 3)])
def test_mi_with_different_column_counts_per_update_equals_batch(dx, dy):
    W, n = 12, 30
    xs, ys = _stream(n, 1, dx), _stream(n, 2, dy)
    xs2, ys2 = xs.reshape(n, dx), ys.reshape(n, dy)
    one = OnlineBinned("mi", window=W, bins=3, range=R)
    many = OnlineBinned("mi", window=W, bins=3, range=R)
    batch = estimators.get("binned", bins=3, range=R)
    local = many.update_many((xs, ys))
    for t in range(n):
        got = one.update((xs2[t], ys2[t]))
        if t >= 1:
            w = slice(max(0, t + 1 - W), t + 1)
            assert got == pytest.approx(
                batch.local_mutual_information(xs2[w], ys2[w])[-1], abs=1e-12
            )
    w = slice(n - W, n)
    ref = batch.mutual_information(xs2[w], ys2[w])
    assert one.value == pytest.approx(ref, abs=1e-12)
    assert many.value == pytest.approx(ref, abs=1e-12)
    assert local[-1] == pytest.approx(batch.local_mutual_information(xs2[w], ys2[w])[-1])


@pytest.mark.parametrize("measure", ["entropy", "pi"])
def test_miller_madow_running_values_equal_batch_on_each_window(measure):
    W, n = 10, 25
    x = _stream(n, 3)
    est = OnlineBinned(measure, window=W, bins=4, range=R, correction="miller-madow")
    run = est.update_many(x, running=True)
    batch = estimators.get("binned", bins=4, range=R, correction="miller-madow")
    f = batch.entropy if measure == "entropy" else batch.predictive_information
    for t in range(3, n):
        w = x[max(0, t + 1 - W) : t + 1]
        assert run[t] == pytest.approx(f(w), abs=1e-12)
    assert est.value == pytest.approx(f(x[-W:]), abs=1e-12)
    assert est.n == (W if measure == "entropy" else W - 1)


@pytest.mark.parametrize("bins", [1, 2])
def test_normalised_entropy_equals_batch(bins):
    x = _stream(20, 4)
    est = OnlineBinned("entropy", window=8, bins=bins, range=R, normalise=True, base="e")
    local = est.update_many(x)
    batch = estimators.get("binned", bins=bins, range=R, normalise=True, base="e")
    assert est.value == pytest.approx(batch.entropy(x[-8:]), abs=1e-12)
    if bins == 2:
        assert local[-1] == pytest.approx(batch.local_entropy(x[-8:])[-1], abs=1e-12)


def test_normalised_pi_two_columns_equals_batch():
    x = _stream(20, 5, 2)
    est = OnlineBinned("pi", window=9, bins=3, range=R, normalise=True)
    est.update_many(x)
    batch = estimators.get("binned", bins=3, range=R, normalise=True)
    assert est.value == pytest.approx(batch.predictive_information(x[-9:]), abs=1e-12)


def test_scalar_updates_equal_batch_with_base_e():
    x = _stream(15, 6)
    est = OnlineBinned("entropy", window=6, bins=5, range=R, base="e")
    for v in x:
        got = est.update(float(v))
    batch = estimators.get("binned", bins=5, range=R, base="e")
    assert got == pytest.approx(batch.local_entropy(x[-6:])[-1], abs=1e-12)
    assert est.value == pytest.approx(batch.entropy(x[-6:]), abs=1e-12)
    assert est.n == 6.0


# -- blocks of zero and one sample, NaN in the block ------------------------------------
def test_empty_block_returns_an_empty_array():
    est = OnlineBinned("entropy", window=5, range=R)
    out = est.update_many(np.empty(0))
    assert out.shape == (0,)
    assert est.n == 0.0


def test_one_sample_block_returns_its_local_value():
    est = OnlineBinned("entropy", window=5, bins=2, range=R)
    est.update_many([0.5, -0.5, 0.6])
    out = est.update_many([0.7])
    # window [0.5, -0.5, 0.6, 0.7]: the newest sample's cell holds 3 of 4
    assert out.shape == (1,)
    assert out[0] == pytest.approx(-math.log2(3 / 4), abs=1e-12)


@pytest.mark.parametrize("bad", [0, 1])
def test_nan_in_a_block_is_reported_with_its_index(bad):
    est = OnlineBinned("entropy", window=5, range=R)
    block = [0.1, 0.2]
    block[bad] = math.nan
    msg = (
        f"OnlineBinned: sample {bad} of the block holds NaN or infinity "
        f"(the {bad} samples before it were taken)"
    )
    with _raises(ValueError, msg):
        est.update_many(block)


# -- the count-table bound ----------------------------------------------------------
@pytest.mark.parametrize(
    "measure,block,cells",
    [
        ("entropy", np.zeros((2, 2)), 100),  # 10 * 10
        ("pi", np.zeros(2), 120),  # 10 + 10 + 10 * 10
    ],
)
def test_cells_at_max_cells_is_allowed_one_more_is_refused(monkeypatch, measure, block, cells):
    monkeypatch.setattr(online_mod, "MAX_CELLS", cells)
    OnlineBinned(measure, window=5, bins=10, range=R).update_many(block)
    monkeypatch.setattr(online_mod, "MAX_CELLS", cells - 1)
    cols = 1 if block.ndim == 1 else block.shape[1]
    msg = (
        f"OnlineBinned {measure!r}: {cells:,} count cells for these bins and {cols} column(s); "
        f"at most {cells - 1:,} (use fewer bins or columns)"
    )
    with _raises(ValueError, msg):
        OnlineBinned(measure, window=5, bins=10, range=R).update_many(block)


def test_mi_cells_count_x_and_y_alphabets(monkeypatch):
    # |X| = 3, |Y| = 3 * 3: 3 + 9 + 27 cells
    monkeypatch.setattr(online_mod, "MAX_CELLS", 38)
    est = OnlineBinned("mi", window=5, bins=3, range=R)
    msg = (
        "OnlineBinned 'mi': 39 count cells for these bins and 3 column(s); "
        "at most 38 (use fewer bins or columns)"
    )
    with _raises(ValueError, msg):
        est.update_many((np.zeros(2), np.zeros((2, 2))))


@pytest.mark.parametrize(
    "kw,msg",
    [
        (dict(bins=(3, 4), range=R), "bins has 2 entries but sample has 3 column(s)"),
        (dict(range=[R, R]), "range has 2 pairs but sample has 3 column(s)"),
        (
            dict(circular=(True, False), range=R),
            "circular has 2 entries but sample has 3 column(s)",
        ),
    ],
)
def test_per_column_settings_of_the_wrong_length_name_the_sample(kw, msg):
    est = OnlineBinned("pi", window=10, **kw)
    with _raises(ValueError, msg):
        est.update_many(np.zeros((3, 3)))


def test_update_refuses_a_sample_of_another_size():
    """The first update fixes the dimension: a sample with fewer numbers is refused with
    the shape message (numpy would have broadcast it over the columns)."""
    from infomotiv.estimators.online import OnlineBinned

    est = OnlineBinned(measure="entropy", bins=4, range=(-1.0, 1.0), window=8)
    est.update([0.1, 0.2])
    with pytest.raises(ValueError, match=r"a sample is 2 number\(s\) \(set by the first\)"):
        est.update(0.5)
    mi = OnlineBinned(measure="mi", bins=4, range=(-1.0, 1.0), window=8)
    mi.update(([0.1, 0.2], [0.3]))
    with pytest.raises(ValueError, match=r"a pair \(x, y\) of 2 and 1 number\(s\)"):
        mi.update(([0.1], [0.3]))
    est.update([0.3, -0.4])  # a right-sized sample still goes in; the refused one did not
    assert est.n == 2


@pytest.mark.parametrize(
    ("measure", "h", "T"),
    [("entropy", 0.5, 6), ("entropy", 10.0, 6), ("pi", 3.0, 40), ("entropy", 2.0, 3000)],
)
def test_n_with_a_half_life_is_the_sum_of_the_decayed_weights(measure, h, T):
    """sum over the ages a = 0.. of 2^(-a / h), the newest weighing 1 (PI counts pairs,
    T - 1 of them); also after the kernel rescales its counts (T = 3000 at h = 2)."""
    from infomotiv.estimators.online import OnlineBinned

    est = OnlineBinned(measure=measure, bins=4, range=(-1.0, 1.0), half_life=h)
    est.update_many(np.linspace(-0.9, 0.9, T))
    m = T - 1 if measure == "pi" else T
    assert est.n == pytest.approx(sum(2.0 ** (-a / h) for a in range(m)), rel=1e-9)
