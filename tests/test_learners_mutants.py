"""PGPE tests that kill the mutants tests/test_learners.py let survive.

From a mutmut run over infomotiv/learners/pgpe.py (scripts/mutation.py,
survivors in docs/testing.md): each invalid parameter's error names the
parameter, and the documented bounds hold exactly (delta in [0, 1],
sigma_init >= sigma_floor).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from infomotiv.learners.pgpe import PGPE


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"alpha": 0.0}, "alpha"),
        ({"alpha": -1.0}, "alpha"),
        ({"alpha_sigma": -0.5}, "alpha_sigma"),
        ({"m_init": float("nan")}, "m_init"),
        ({"delta": -0.1}, "delta"),
        ({"delta": 1.5}, "delta"),
        ({"rollouts": 0}, "rollouts"),
        ({"sigma_floor": 0.0}, "sigma_floor"),
        ({"optimizer": "rmsprop"}, "optimizer"),
        ({"fitness_shaping": "ranks"}, "fitness_shaping"),
        ({"optimizer": "clipup", "max_speed": 0.0}, "max_speed"),
        ({"momentum": 1.0}, "momentum"),
        ({"adam_beta1": 1.0}, "adam_beta1"),
        ({"adam_beta2": -0.1}, "adam_beta2"),
        ({"adam_eps": 0.0}, "adam_eps"),
        ({"sigma_max_change": 0.0}, "sigma_max_change"),
    ],
)
def test_errors_name_the_parameter(kwargs, name):
    with pytest.raises(ValueError) as info:
        PGPE(n_params=2, **kwargs)
    assert re.search(rf"(?<![A-Za-z_]){name}(?![A-Za-z_])", str(info.value)), str(info.value)


def test_m_init_plus_inf_is_refused_with_its_reason():
    with pytest.raises(ValueError, match=r"^m_init must be < \+inf \(a finite value or -inf\)$"):
        PGPE(n_params=2, m_init=math.inf)


def test_delta_bounds_are_inclusive():
    for delta in (0.0, 1.0):
        assert PGPE(n_params=2, delta=delta).delta == delta


def test_sigma_init_may_equal_the_floor():
    """sigma_init >= sigma_floor (docstring): equality is allowed."""
    opt = PGPE(n_params=2, sigma_init=1e-3, sigma_floor=1e-3, seed=0)
    np.testing.assert_array_equal(opt.sigma, [1e-3, 1e-3])
    with pytest.raises(ValueError, match="sigma_floor"):
        PGPE(n_params=2, sigma_init=1e-4, sigma_floor=1e-3)
