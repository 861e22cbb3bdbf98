"""Reward combiners against their closed forms; registry behaviour."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from infomotiv import combiners
from infomotiv.combiners import (
    Combiner,
    DecayingCombiner,
    ExponentialCombiner,
    LinearCombiner,
    MultiplicativeCombiner,
    UnknownNameError,
)

reals = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
unit = st.floats(min_value=0.0, max_value=1.0)


def test_linear_is_the_papers_beta():
    # the paper's cart-pole: T = 2000, max_t R_ex(t) = 2 (scale 4000), gamma = 1.25 %
    c = combiners.get("linear", gamma=0.0125, scale=4000.0)
    assert c.weight(batch=0) == pytest.approx(50.0)
    assert c.weight_name == "beta"
    r_ex = np.array([100.0, -20.0, 0.0, 3.5])
    r_in = np.array([0.1, 0.9, 0.5, 0.0])
    out = c(r_ex, r_in, batch=7)
    assert isinstance(out, np.ndarray) and out.shape == (4,)
    expected = [100.0 + 50.0 * 0.1, -20.0 + 50.0 * 0.9, 0.0 + 25.0, 3.5]
    np.testing.assert_allclose(out, expected, rtol=1e-15)


@given(r_ex=reals, r_in=reals, gamma=st.floats(0, 1), scale=st.floats(1e-3, 1e4))
def test_linear_scalar_formula(r_ex, r_in, gamma, scale):
    c = LinearCombiner(gamma=gamma, scale=scale)
    out = c(r_ex, r_in, batch=0)
    assert isinstance(out, float)
    assert out == pytest.approx(r_ex + gamma * scale * r_in, rel=1e-12, abs=1e-9)


def test_gamma_zero_is_the_extrinsic_reward():
    r_ex, r_in = np.array([3.0, -1.0]), np.array([0.2, 0.7])
    for c in (
        LinearCombiner(gamma=0.0, scale=10.0),
        DecayingCombiner(gamma=0.0, half_life=3),
        MultiplicativeCombiner(gamma=0.0),
        ExponentialCombiner(gamma=0.0),
    ):
        assert np.array_equal(c(r_ex, r_in, batch=4), r_ex), c


def test_decaying_half_life():
    c = combiners.get("decaying", gamma=0.04, scale=100.0, half_life=10)
    for n in (0, 5, 10, 20, 35):
        assert c.gamma_at(n) == pytest.approx(0.04 * 0.5 ** (n / 10), rel=1e-14)
        assert c.weight(n) == pytest.approx(4.0 * 0.5 ** (n / 10), rel=1e-14)
    assert c.weight(10) == pytest.approx(c.weight(0) / 2)
    assert c.weight(20) == pytest.approx(c.weight(0) / 4)
    out = c(np.array([1.0, 2.0]), np.array([0.5, 1.0]), batch=10)
    np.testing.assert_allclose(out, [1.0 + 2.0 * 0.5, 2.0 + 2.0 * 1.0])


def test_decaying_linear_to_zero():
    c = DecayingCombiner(gamma=0.05, scale=20.0, zero_at=100)
    assert c.weight(0) == pytest.approx(1.0)
    assert c.weight(25) == pytest.approx(0.75)
    assert c.weight(50) == pytest.approx(0.5)
    assert c.weight(100) == 0.0
    assert c.weight(1000) == 0.0  # stays at zero, never negative
    assert c(5.0, 0.3, batch=200) == 5.0


@given(batch=st.integers(0, 10_000))
def test_decaying_weights_are_monotone(batch):
    for c in (DecayingCombiner(gamma=0.1, half_life=50), DecayingCombiner(gamma=0.1, zero_at=500)):
        assert 0.0 <= c.weight(batch + 1) <= c.weight(batch) <= c.weight(0)


def test_decaying_needs_exactly_one_schedule():
    with pytest.raises(ValueError, match="exactly one"):
        DecayingCombiner(gamma=0.1)
    with pytest.raises(ValueError, match="exactly one"):
        DecayingCombiner(gamma=0.1, half_life=10, zero_at=100)
    with pytest.raises(ValueError, match="half_life"):
        DecayingCombiner(gamma=0.1, half_life=0)
    with pytest.raises(ValueError, match="zero_at"):
        DecayingCombiner(gamma=0.1, zero_at=-5)


@given(r_ex=reals, r_in=unit, gamma=st.floats(-2, 2))
def test_multiplicative_and_exponential_formulas(r_ex, r_in, gamma):
    m = MultiplicativeCombiner(gamma=gamma)
    e = ExponentialCombiner(gamma=gamma)
    assert m(r_ex, r_in, batch=0) == pytest.approx(r_ex * (1 + gamma * r_in), rel=1e-12)
    assert e(r_ex, r_in, batch=0) == pytest.approx(r_ex * math.exp(gamma * r_in), rel=1e-12)
    assert m.weight(3) == e.weight(3) == gamma
    assert m.weight_name == e.weight_name == "gamma"


def test_nonlinear_combiners_with_negative_extrinsic_reward():
    """Documented: the factor keeps the sign of R_ex, so information is penalised if R_ex < 0."""
    r_in = np.array([0.0, 0.5, 1.0])
    for c in (MultiplicativeCombiner(gamma=0.5), ExponentialCombiner(gamma=0.5)):
        neg = c(np.full(3, -2.0), r_in, batch=0)
        pos = c(np.full(3, 2.0), r_in, batch=0)
        assert np.all(np.diff(pos) > 0) and np.all(np.diff(neg) < 0)
        np.testing.assert_array_equal(neg, -pos)
        assert np.array_equal(c(np.zeros(3), r_in, batch=0), np.zeros(3))


def test_nonlinear_combiners_require_normalised_r_in():
    for name in ("multiplicative", "exponential"):
        c = combiners.get(name, gamma=0.1)
        with pytest.raises(ValueError, match=r"r_in .*\[0, 1\]"):
            c([1.0, 2.0], [0.5, 1.5], batch=0)
        with pytest.raises(ValueError, match="r_in"):
            c([1.0], [-0.1], batch=0)
        c([1.0], [1.0 + 1e-12], batch=0)  # rounding slack of a normalised estimate
    LinearCombiner(gamma=0.1)([1.0], [7.0], batch=0)  # linear takes any R_in


def test_vectorised_equals_elementwise():
    rng = np.random.default_rng(0)
    r_ex, r_in = rng.normal(size=20) * 10, rng.uniform(size=20)
    for c in (
        LinearCombiner(gamma=0.02, scale=300.0),
        DecayingCombiner(gamma=0.02, scale=300.0, half_life=7),
        MultiplicativeCombiner(gamma=0.7),
        ExponentialCombiner(gamma=0.7),
    ):
        vec = c(r_ex, r_in, batch=3)
        one = [c(float(a), float(b), batch=3) for a, b in zip(r_ex, r_in, strict=True)]
        np.testing.assert_allclose(vec, one, rtol=1e-15)
        # one intrinsic value broadcast over rollouts
        np.testing.assert_allclose(c(r_ex, 0.25, batch=3), c(r_ex, np.full(20, 0.25), batch=3))


def test_input_validation():
    c = LinearCombiner(gamma=0.1, scale=2.0)
    with pytest.raises(ValueError, match="r_ex"):
        c([1.0, np.nan], [0.0, 0.0], batch=0)
    with pytest.raises(ValueError, match="r_in"):
        c([1.0, 2.0], [0.0, np.inf], batch=0)
    with pytest.raises(ValueError, match="same shape"):
        c([1.0, 2.0], [0.0, 0.0, 0.0], batch=0)
    with pytest.raises(TypeError, match="r_ex"):
        c(["a"], [0.0], batch=0)
    with pytest.raises(ValueError, match="batch"):
        c([1.0], [0.0], batch=-1)
    with pytest.raises(TypeError, match="batch"):
        c([1.0], [0.0], batch=1.5)
    with pytest.raises(TypeError):
        c([1.0], [0.0])  # batch is required: a silent default would skip a decay
    with pytest.raises(ValueError, match="scale"):
        LinearCombiner(gamma=0.1, scale=0.0)
    with pytest.raises(ValueError, match="gamma"):
        LinearCombiner(gamma=math.nan)
    with pytest.raises(TypeError, match="gamma"):
        MultiplicativeCombiner(gamma="big")


def test_get_params_round_trip():
    for c in (
        LinearCombiner(gamma=0.1, scale=2.0),
        DecayingCombiner(gamma=0.1, scale=2.0, zero_at=50),
        MultiplicativeCombiner(gamma=0.3),
        ExponentialCombiner(gamma=0.3),
    ):
        clone = type(c)(**c.get_params())
        assert clone.get_params() == c.get_params()
        assert clone(2.0, 0.5, batch=10) == c(2.0, 0.5, batch=10)
        assert repr(c).startswith(type(c).__name__)


def test_registry():
    assert set(combiners.available()) >= {"linear", "decaying", "multiplicative", "exponential"}
    for name, cls in (
        ("linear", LinearCombiner),
        ("decaying", DecayingCombiner),
        ("multiplicative", MultiplicativeCombiner),
        ("exponential", ExponentialCombiner),
    ):
        params = {"half_life": 5} if name == "decaying" else {}
        c = combiners.get(name, **params)
        assert type(c) is cls and isinstance(c, Combiner) and c.name == name
    with pytest.raises(UnknownNameError, match="Available: decaying, exponential") as info:
        combiners.get("lineer")
    assert "Did you mean 'linear'" in str(info.value)
    c = LinearCombiner()
    assert combiners.get(c) is c
    assert isinstance(combiners.get(ExponentialCombiner, gamma=1.0), ExponentialCombiner)


def test_register_plugin_combiner():
    class Clipped(LinearCombiner):
        name = "clipped-test"

        def _combine(self, r_ex, r_in, w):
            return np.minimum(super()._combine(r_ex, r_in, w), 1.0)

    combiners.register("clipped-test", Clipped, gamma=1.0)
    try:
        c = combiners.get("clipped-test")
        assert c.gamma == 1.0
        np.testing.assert_array_equal(c([0.2, 3.0], [0.3, 0.0], batch=0), [0.5, 1.0])
    finally:
        combiners.registry.unregister("clipped-test")
