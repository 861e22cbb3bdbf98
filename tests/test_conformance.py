"""Every built-in plugin of every kind passes its shared conformance suite.

Built-ins are the names this distribution declares (plugins installed beside
it run :mod:`infomotiv.testing` in their own tests). Learners run theirs in
tests/test_learners.py.
"""

import pytest

from infomotiv import combiners, estimators, tasks
from infomotiv.experiments import engines
from infomotiv.testing import combiner_checks, engine_checks, estimator_checks, task_checks


def builtins(registry):
    """The names the infomotiv distribution itself registers."""
    return [n for n in registry.available() if registry.spec(n).distribution == "infomotiv"]


# Parameters under which each built-in is checked (defaults where absent).
# New estimators add themselves here; plugins run infomotiv.testing themselves.
# The suite's data have ``Estimator.min_columns`` columns (2 for pairwise).
CONFORMANCE_PARAMS = {
    "binned": [{"bins": 8}, {"bins": 5, "range": (-3.0, 3.0)}, {"bins": [4], "base": "e"}],
    "ksg": [{}, {"k": 3, "algorithm": 2, "base": "e"}, {"n_jobs": 2}],
    "gaussian": [{}, {"base": "e"}],
    "pairwise": [{"pairs": "all", "bins": 6}, {"estimator": "ksg", "pairs": 1, "k": 3}],
}
# Short episodes: the suite runs about a dozen per task.
TASK_PARAMS = {
    "cartpole-swingup": [{"horizon": 60}, {"controller": "D", "start_noise": 0.1, "horizon": 40}],
    "hexapod-locomotion": [{"horizon": 20}],
    "hexapod-rescue": [{"horizon": 20, "wall_height": 0.2}],
    "gym": [
        {"env_id": "Pendulum-v1", "horizon": 30},
        {"env_id": "CartPole-v1", "horizon": 40, "observation_indices": [0, 2]},
    ],
}
COMBINER_PARAMS = {
    "linear": [{"gamma": 0.0125, "scale": 4000.0}, {}],
    "decaying": [{"gamma": 0.05, "scale": 10.0, "half_life": 100.0}, {"gamma": 0.1, "zero_at": 5}],
    "multiplicative": [{"gamma": 0.5}],
    "exponential": [{"gamma": -0.3}],
}
ENGINE_PARAMS = {"serial": [{}], "joblib": [{"n_jobs": 2}, {"n_jobs": 1}], "dask": [{}]}


def _cases(registry, params, checks):
    for name in builtins(registry):
        for p in params.get(name, [{}]):
            for check in checks():
                yield pytest.param(name, p, check, id=f"{name}-{p}-{check.__name__}")


@pytest.mark.parametrize(
    "registry, params",
    [
        (estimators.registry, CONFORMANCE_PARAMS),
        (tasks.registry, TASK_PARAMS),
        (combiners.registry, COMBINER_PARAMS),
        (engines.registry, ENGINE_PARAMS),
    ],
    ids=lambda x: getattr(x, "kind", ""),
)
def test_every_builtin_has_conformance_params(registry, params):
    missing = set(builtins(registry)) - set(params)
    assert not missing, f"add conformance parameters for {missing}"
    assert builtins(registry), "no built-ins found: is infomotiv installed (pip install -e .)?"


@pytest.mark.parametrize("name, params, check", list(_cases(estimators.registry,
                         CONFORMANCE_PARAMS, estimator_checks)))  # fmt: skip
def test_conformance(name, params, check):
    check(lambda: estimators.get(name, **params))


@pytest.mark.parametrize("name, params, check", list(_cases(tasks.registry, TASK_PARAMS,
                         task_checks)))  # fmt: skip
def test_task_conformance(name, params, check):
    if name == "gym":
        pytest.importorskip("gymnasium")  # the [gym] extra
    check(lambda: tasks.get(name, **params))


@pytest.mark.parametrize("name, params, check", list(_cases(combiners.registry,
                         COMBINER_PARAMS, combiner_checks)))  # fmt: skip
def test_combiner_conformance(name, params, check):
    check(lambda: combiners.get(name, **params))


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("dask.distributed", reason="dask is the [cluster] extra")
    with distributed.Client(
        processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None
    ) as client:
        yield client


@pytest.mark.parametrize("name, params, check", list(_cases(engines.registry, ENGINE_PARAMS,
                         engine_checks)))  # fmt: skip
def test_engine_conformance(name, params, check, request):
    if name == "dask":  # an in-process cluster: no worker processes on a 2-core machine
        params = {**params, "client": request.getfixturevalue("dask_client")}
    check(lambda: engines.get(name, **params))
