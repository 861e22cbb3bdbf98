"""Conformance checks every reward combiner must pass (built-in or plugin).

Each ``check_*`` takes a factory (a zero-argument callable returning a fresh
combiner, always with the same parameters) and raises ``AssertionError`` on
failure. Intrinsic rewards are drawn from [0, 1], the range of the normalised
IRF, so combiners that require it (``normalised_r_in``) accept them.
"""

from __future__ import annotations

import math
import pickle
from collections.abc import Callable

import numpy as np

from ..combiners import Combiner
from ._common import check_params_round_trip, conformance_check, raises

__all__ = ["check_combiner", "combiner_checks", "COMBINER_CHECKS"]

Factory = Callable[[], Combiner]


def _rewards(n: int = 12, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-50.0, 200.0, n), rng.uniform(0.0, 1.0, n)


@conformance_check
def check_is_combiner(make: Factory) -> None:
    c = make()
    assert isinstance(c, Combiner), f"{c!r} does not derive from Combiner"
    check_params_round_trip(c)
    assert c.weight_name in ("beta", "gamma"), f"weight_name {c.weight_name!r}"


@conformance_check
def check_weight(make: Factory) -> None:
    c = make()
    for batch in (0, 1, 10, 1000):
        w = c.weight(batch)
        assert isinstance(w, float) and math.isfinite(w), f"weight({batch}) = {w!r}"
    assert make().weight(7) == c.weight(7), "weight is not a function of the batch"


@conformance_check
def check_vectorised(make: Factory) -> None:
    c = make()
    ex, inn = _rewards()
    out = c(ex, inn, batch=3)
    assert isinstance(out, np.ndarray) and out.shape == ex.shape, (
        f"arrays in gave {type(out).__name__} of shape {np.shape(out)}, not {ex.shape}"
    )
    assert out.dtype == np.float64 and np.isfinite(out).all(), (
        f"arrays in gave dtype {out.dtype} (must be float64, finite)"
    )
    one = [c(float(a), float(b), batch=3) for a, b in zip(ex, inn, strict=True)]
    assert all(isinstance(v, float) for v in one), "scalars in must give a float"
    np.testing.assert_allclose(out, one, rtol=1e-14, atol=0, err_msg="array != element-wise")
    same = c(ex, np.full_like(ex, inn[0]), batch=3)
    broadcast = c(ex, float(inn[0]), batch=3)
    np.testing.assert_allclose(broadcast, same, rtol=1e-14, err_msg="scalar r_in not broadcast")


@conformance_check
def check_inputs_unchanged(make: Factory) -> None:
    ex, inn = _rewards(seed=1)
    ex0, inn0 = ex.copy(), inn.copy()
    make()(ex, inn, batch=0)
    assert np.array_equal(ex, ex0) and np.array_equal(inn, inn0), "the combiner changed its input"


@conformance_check
def check_bad_input(make: Factory) -> None:
    c = make()
    ex, inn = _rewards(seed=2)
    nan = ex.copy()
    nan[1] = np.nan
    raises(ValueError, lambda: c(nan, inn, batch=0), "NaN in r_ex")
    raises(ValueError, lambda: c(ex, np.r_[np.inf, inn[1:]], batch=0), "inf in r_in")
    raises(ValueError, lambda: c(ex, inn[:-1], batch=0), "shape mismatch")
    raises(TypeError, lambda: c(np.array(["a"] * 3), inn[:3], batch=0), "string r_ex")
    raises((TypeError, ValueError), lambda: c(ex, inn, batch=-1), "negative batch")
    raises((TypeError, ValueError), lambda: c(ex, inn, batch=1.5), "fractional batch")


@conformance_check
def check_picklable(make: Factory) -> None:
    c = make()
    back = pickle.loads(pickle.dumps(c))
    ex, inn = _rewards(seed=3)
    assert np.array_equal(back(ex, inn, batch=5), c(ex, inn, batch=5)), "pickled copy differs"


COMBINER_CHECKS: tuple[Callable[[Factory], None], ...] = (
    check_is_combiner,
    check_weight,
    check_vectorised,
    check_inputs_unchanged,
    check_bad_input,
    check_picklable,
)


def combiner_checks() -> tuple[Callable[[Factory], None], ...]:
    """The combiner conformance checks, for ``pytest.mark.parametrize``."""
    return COMBINER_CHECKS


def check_combiner(make: Factory) -> None:
    """Run every combiner conformance check on combiners made by ``make()``."""
    for check in COMBINER_CHECKS:
        check(make)
