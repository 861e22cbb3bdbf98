"""Every registered estimator passes the shared conformance suite."""

import pytest

from infomotiv import estimators
from infomotiv.testing import estimator_checks

# Parameters under which each built-in is checked (defaults where absent).
# New estimators add themselves here; plugins run infomotiv.testing themselves.
# The suite's data have ``Estimator.min_columns`` columns (2 for pairwise).
CONFORMANCE_PARAMS = {
    "binned": [{"bins": 8}, {"bins": 5, "range": (-3.0, 3.0)}, {"bins": [4], "base": "e"}],
    "ksg": [{}, {"k": 3, "algorithm": 2, "base": "e"}, {"n_jobs": 2}],
    "pairwise": [{"pairs": "all", "bins": 6}, {"estimator": "ksg", "pairs": 1, "k": 3}],
}


def _cases():
    for name in estimators.available():
        for params in CONFORMANCE_PARAMS.get(name, [{}]):
            for check in estimator_checks():
                yield pytest.param(name, params, check, id=f"{name}-{params}-{check.__name__}")


def test_every_builtin_has_conformance_params():
    missing = set(estimators.available()) - set(CONFORMANCE_PARAMS)
    assert not missing, f"add conformance parameters for {missing}"


@pytest.mark.parametrize("name, params, check", list(_cases()))
def test_conformance(name, params, check):
    check(lambda: estimators.get(name, **params))
