"""Combiner tests that kill the mutants tests/test_combiners.py let survive.

From a mutmut run over infomotiv/combiners.py (scripts/mutation.py, survivors
in docs/testing.md): documented defaults, the argument named in each error
message, the exact bounds of the validated ranges and the float returned for
scalar input. The expected values are the docstrings' (the API as documented),
not the code's.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from infomotiv.combiners import (
    R_IN_TOLERANCE,
    DecayingCombiner,
    ExponentialCombiner,
    LinearCombiner,
    MultiplicativeCombiner,
)


def test_documented_defaults():
    """gamma 0.0 (the extrinsic reward alone) and scale 1.0 everywhere."""
    assert LinearCombiner().get_params() == {"gamma": 0.0, "scale": 1.0}
    assert DecayingCombiner(half_life=3.0).get_params() == {
        "gamma": 0.0, "scale": 1.0, "half_life": 3.0, "zero_at": None,
    }  # fmt: skip
    assert MultiplicativeCombiner().get_params() == {"gamma": 0.0}
    assert ExponentialCombiner().get_params() == {"gamma": 0.0}
    r_ex, r_in = np.array([-3.0, 0.0, 7.5]), np.array([0.2, 1.0, 0.0])
    for c in (LinearCombiner(), DecayingCombiner(zero_at=4), MultiplicativeCombiner(),
              ExponentialCombiner()):  # fmt: skip
        np.testing.assert_array_equal(c(r_ex, r_in, batch=2), r_ex)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: LinearCombiner()(np.array([1.0, np.nan]), np.zeros(2), batch=0), "r_ex"),
        (lambda: LinearCombiner()(np.zeros(2), np.array([np.inf, 0.0]), batch=0), "r_in"),
        (lambda: LinearCombiner()(np.zeros(2), np.zeros(2), batch=-1), "batch"),
        (lambda: LinearCombiner(gamma=float("nan")), "gamma"),
        (lambda: LinearCombiner(scale=0.0), "scale"),
        (lambda: DecayingCombiner(half_life=0.0), "half_life"),
        (lambda: DecayingCombiner(zero_at=-1.0), "zero_at"),
        (lambda: DecayingCombiner(half_life=2.0).gamma_at(-1), "batch"),
    ],
)
def test_errors_name_the_argument(call, name):
    with pytest.raises(ValueError) as info:
        call()
    assert re.search(rf"(?<![A-Za-z_]){name}(?![A-Za-z_])", str(info.value)), str(info.value)


@pytest.mark.parametrize("kw", [{}, {"half_life": 1.0, "zero_at": 1.0}])
def test_decaying_needs_exactly_one_schedule(kw):
    with pytest.raises(ValueError, match=r"^give exactly one of half_life .* or zero_at .*\)$"):
        DecayingCombiner(**kw)


def test_r_in_range_bounds_are_inclusive_up_to_the_tolerance():
    """Normalised R_in in [0, 1] with a rounding slack of 1e-9 either side."""
    c = MultiplicativeCombiner(gamma=0.5)
    edge = np.array([-R_IN_TOLERANCE, 1.0 + R_IN_TOLERANCE])
    np.testing.assert_allclose(c(np.ones(2), edge, batch=0), 1.0 + 0.5 * edge, rtol=1e-15)
    for bad in (-3 * R_IN_TOLERANCE, 1.0 + 3 * R_IN_TOLERANCE):
        with pytest.raises(ValueError, match="r_in must be the normalised"):
            c(np.ones(1), np.array([bad]), batch=0)


def test_schedule_parameters_accept_any_positive_value():
    """half_life and zero_at > 0 (not >= 1), zero itself refused."""
    c = DecayingCombiner(gamma=1.0, half_life=0.5)
    assert c.gamma_at(1) == pytest.approx(0.25)  # 2^(-1 / 0.5)
    d = DecayingCombiner(gamma=1.0, zero_at=0.5)
    assert d.gamma_at(0) == 1.0 and d.gamma_at(1) == 0.0
    with pytest.raises(ValueError, match="zero_at"):
        DecayingCombiner(zero_at=0.0)
    with pytest.raises(ValueError, match="half_life"):
        DecayingCombiner(half_life=0.0)


def test_scalars_in_give_a_python_float():
    for c in (LinearCombiner(gamma=0.5, scale=2.0), MultiplicativeCombiner(gamma=0.5)):
        out = c(3.0, 0.5, batch=1)
        assert type(out) is float
    assert LinearCombiner(gamma=0.5, scale=2.0)(3.0, 0.5, batch=1) == 3.0 + 1.0 * 0.5
    assert math.isclose(ExponentialCombiner(gamma=2.0)(1.5, 0.5, batch=0), 1.5 * math.e)
