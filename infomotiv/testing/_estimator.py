"""Conformance checks every estimator must pass (built-in or plugin).

Like scikit-learn's ``estimator_checks``: small ``check_*`` functions, each
taking a factory (a zero-argument callable returning a fresh estimator) and
raising ``AssertionError`` on failure. :func:`check_estimator` runs them all;
:func:`estimator_checks` yields the checks for pytest parametrisation::

    @pytest.mark.parametrize("check", estimator_checks())
    def test_conformance(check):
        check(lambda: estimators.get("myestimator", k=3))
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable

import numpy as np

from ..estimators.base import Estimator
from ._common import check_params_round_trip, conformance_check, get_params
from ._common import raises as _raises

__all__ = ["check_estimator", "estimator_checks", "ESTIMATOR_CHECKS"]

Factory = Callable[[], Estimator]


def _d(est: Estimator) -> int:
    """Columns of the suite's data: 1, or as many as the estimator needs."""
    return max(1, int(getattr(est, "min_columns", 1)))


def _data(n: int = 400, d: int = 1, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, d)) if d > 1 else rng.normal(size=n)


def _series(n: int = 600, seed: int = 1, d: int = 1) -> np.ndarray:
    """AR(1) columns with clear one-step dependence."""
    rng = np.random.default_rng(seed)
    s = np.zeros((n, d))
    for t in range(1, n):
        s[t] = 0.8 * s[t - 1] + rng.normal(size=d)
    return s[:, 0] if d == 1 else s


@conformance_check
def check_is_estimator(make: Factory) -> None:
    est = make()
    assert isinstance(est, Estimator), f"{est!r} does not derive from Estimator"
    params = check_params_round_trip(est)
    clone = type(est)(**params)
    assert get_params(clone) == params, (
        f"get_params() does not round-trip: {get_params(clone)} != {params}"
    )


@conformance_check
def check_returns_finite_floats(make: Factory) -> None:
    est = make()
    d = _d(est)
    x, y = _data(seed=0, d=d), _data(seed=1, d=d)
    for value in (
        est.entropy(x),
        est.mutual_information(x, y),
        est.predictive_information(_series(d=d)),
    ):
        assert isinstance(value, float), f"expected float, got {type(value).__name__}"
        assert math.isfinite(value), f"non-finite result {value}"


@conformance_check
def check_deterministic(make: Factory) -> None:
    est = make()
    s = _series(d=_d(est))
    a, b = make().predictive_information(s), make().predictive_information(s)
    assert a == b, f"two estimators made alike give {a!r} and {b!r} on the same data"
    a, b = est.predictive_information(s), est.predictive_information(s)
    assert a == b, f"one estimator gives {a!r}, then {b!r} on the same data"


@conformance_check
def check_mi_symmetric(make: Factory) -> None:
    est = make()
    d = _d(est)
    x = _data(seed=2, d=d)
    y = x + 0.5 * _data(seed=3, d=d)
    a, b = est.mutual_information(x, y), est.mutual_information(y, x)
    assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12), f"I(X;Y)={a} != I(Y;X)={b}"


@conformance_check
def check_pi_is_lagged_mi(make: Factory) -> None:
    est = make()
    d = _d(est)
    s = _series(d=d)
    for lag in (1, 3):
        pi = est.predictive_information(s, lag=lag)
        mi = est.mutual_information(s[:-lag], s[lag:])
        assert math.isclose(pi, mi, rel_tol=1e-9, abs_tol=1e-12), (
            f"PI at lag {lag} = {pi} != MI(s[:-lag], s[lag:]) = {mi}"
        )


@conformance_check
def check_dependence_detected(make: Factory) -> None:
    est = make()
    d = _d(est)
    s = _series(d=d)
    x = _data(seed=4, d=d)
    dep = est.predictive_information(s)
    indep = est.mutual_information(x, _data(seed=5, d=d))
    assert dep > indep, f"PI of AR(1) {dep} not above MI of independent data {indep}"


@conformance_check
def check_units(make: Factory) -> None:
    est = make()
    d = _d(est)
    if getattr(est, "normalise", False):
        return
    params = get_params(est)
    if "base" not in params:
        return
    s = _series(d=d)
    bits = type(est)(**{**params, "base": 2}).predictive_information(s)
    nats = type(est)(**{**params, "base": "e"}).predictive_information(s)
    assert math.isclose(bits * math.log(2), nats, rel_tol=1e-9, abs_tol=1e-12), (
        f"base=2 gives {bits} bits, base='e' {nats} nats: not {bits} * log 2"
    )


@conformance_check
def check_one_d_equals_column(make: Factory) -> None:
    est = make()
    d = _d(est)
    if d > 1:  # an estimator that needs several columns must refuse one, clearly
        _raises(ValueError, lambda: est.entropy(_data(seed=6)), "1-D data")
        return
    x = _data(seed=6)
    a, b = est.entropy(x), est.entropy(x.reshape(-1, 1))
    assert math.isclose(a, b, rel_tol=1e-12), f"H of 1-D x = {a} != H of x as a column = {b}"


@conformance_check
def check_bad_input(make: Factory) -> None:
    est = make()
    d = _d(est)
    good = _data(seed=7, d=d)
    nan = good.copy()
    nan[3] = np.nan
    inf = good.copy()
    inf[5] = np.inf
    _raises(ValueError, lambda: est.entropy(nan), "entropy with NaN")
    _raises(ValueError, lambda: est.entropy(inf), "entropy with inf")
    _raises(ValueError, lambda: est.mutual_information(good, nan), "MI with NaN in y")
    _raises(ValueError, lambda: est.predictive_information(nan), "PI with NaN")
    _raises(ValueError, lambda: est.entropy(np.zeros((4, 2, 2, 2))), "4-D input")
    _raises(
        ValueError,
        lambda: est.entropy(
            [good[:50], good[:40, :1]] if d > 1 else [good[:50], np.zeros((40, 2))]
        ),
        "trials with different columns",
    )
    _raises(ValueError, lambda: est.mutual_information([good[:50]], [good[:40]]), "trial lengths")
    _raises(ValueError, lambda: est.entropy(np.zeros(1)), "one sample")
    _raises(ValueError, lambda: est.entropy(np.zeros((10, 0))), "no columns")
    _raises(ValueError, lambda: est.mutual_information(good, good[:-1]), "length mismatch")
    _raises((TypeError, ValueError), lambda: est.predictive_information(good, lag=0), "lag=0")
    _raises(TypeError, lambda: est.predictive_information(good, lag=1.5), "lag=1.5")
    _raises(ValueError, lambda: est.predictive_information(good[:3], lag=2), "T < lag + 2")
    _raises(TypeError, lambda: est.entropy(np.array(["a", "b", "c"])), "string data")
    _raises(TypeError, lambda: est.entropy(np.array([1 + 1j, 2j, 3])), "complex data")
    # the message names the argument (as a word: "array" does not name y)
    try:
        est.mutual_information(good, nan)
    except ValueError as e:
        assert re.search(r"\by\b", str(e)), f"message does not name y: {e}"


@conformance_check
def check_integer_input(make: Factory) -> None:
    est = make()
    d = _d(est)
    x = np.arange(50) % 7
    if d > 1:
        x = np.column_stack([np.arange(50) % (7 + j) for j in range(d)])
    a = est.entropy(x)
    b = est.entropy(x.astype(float))
    assert math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12), (
        f"H of integer data = {a} != H of the same data as floats = {b}"
    )


@conformance_check
def check_trials_pool(make: Factory) -> None:
    """Trials (a list of arrays) pool their samples: MI of trials is MI of the
    concatenation, one trial is the series itself, local values come per trial."""
    est = make()
    d = _d(est)
    x, y = _data(seed=8, d=d), _data(seed=9, d=d)
    y = x + y
    a = est.mutual_information([x[:150], x[150:]], [y[:150], y[150:]])
    b = est.mutual_information(x, y)
    assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12), f"pooled MI {a} != MI {b}"
    s = _series(d=d)
    one = est.predictive_information([s])
    whole = est.predictive_information(s)
    assert math.isclose(one, whole, rel_tol=1e-9, abs_tol=1e-12), (
        f"PI of one trial [s] = {one} != PI of the series s = {whole}"
    )
    local = est.local_entropy([x[:150], x[150:]]) if _has_local(est) else None
    if local is not None:
        lengths = [len(v) for v in local]
        assert lengths == [150, len(x) - 150], (
            f"local entropy of trials of 150 and {len(x) - 150} samples has lengths {lengths}"
        )


def _has_local(est: Estimator) -> bool:
    impl = getattr(type(est), "_local_entropy", None)
    return impl is not None and impl is not Estimator._local_entropy


ESTIMATOR_CHECKS: tuple[Callable[[Factory], None], ...] = (
    check_is_estimator,
    check_returns_finite_floats,
    check_deterministic,
    check_mi_symmetric,
    check_pi_is_lagged_mi,
    check_dependence_detected,
    check_units,
    check_one_d_equals_column,
    check_bad_input,
    check_integer_input,
    check_trials_pool,
)


def estimator_checks() -> tuple[Callable[[Factory], None], ...]:
    """The conformance checks, for ``pytest.mark.parametrize``."""
    return ESTIMATOR_CHECKS


def check_estimator(make: Factory) -> None:
    """Run every conformance check on estimators made by ``make()``."""
    for check in ESTIMATOR_CHECKS:
        check(make)
