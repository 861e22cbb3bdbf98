"""Every registered estimator passes the shared conformance suite."""

import pytest

from infomotiv import estimators
from infomotiv.testing import estimator_checks

# Parameters under which each built-in is checked (defaults where absent).
# New estimators add themselves here; plugins run infomotiv.testing themselves.
CONFORMANCE_PARAMS = {
    "binned": [{"bins": 8}, {"bins": 5, "range": (-3.0, 3.0)}, {"bins": [4], "base": "e"}],
    "ksg": [{}, {"k": 3, "algorithm": 2, "base": "e"}, {"n_jobs": 2}],
    "pairwise": [{"pairs": "all", "bins": 6}, {"estimator": "ksg", "pairs": 1, "k": 3}],
}

# Checks an estimator cannot run, with the reason. The suite's data are 1-D and
# pairwise needs d >= 2 columns; tests/test_pairwise.py runs these very checks
# on multi-column data instead.
_ONE_D = "pairwise needs >= 2 columns; run on multi-column data in tests/test_pairwise.py"
SKIP_CHECKS = {
    "pairwise": {
        "check_returns_finite_floats": _ONE_D,
        "check_deterministic": _ONE_D,
        "check_mi_symmetric": _ONE_D,
        "check_pi_is_lagged_mi": _ONE_D,
        "check_dependence_detected": _ONE_D,
        "check_units": _ONE_D,
        "check_one_d_equals_column": "pairwise has no 1-D data",
        "check_integer_input": _ONE_D,
    },
}


def _cases():
    for name in estimators.available():
        for params in CONFORMANCE_PARAMS.get(name, [{}]):
            for check in estimator_checks():
                reason = SKIP_CHECKS.get(name, {}).get(check.__name__)
                marks = [pytest.mark.skip(reason=reason)] if reason else []
                yield pytest.param(
                    name, params, check, id=f"{name}-{params}-{check.__name__}", marks=marks
                )


def test_every_builtin_has_conformance_params():
    missing = set(estimators.available()) - set(CONFORMANCE_PARAMS)
    assert not missing, f"add conformance parameters for {missing}"


@pytest.mark.parametrize("name, params, check", list(_cases()))
def test_conformance(name, params, check):
    check(lambda: estimators.get(name, **params))
