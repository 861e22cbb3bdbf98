"""The (1+1)-ES: infomotiv's learner conformance suite and the 1/5 rule."""

import math

import numpy as np
import pytest
from infomotiv import learners
from infomotiv.testing import check_learner, learner_checks

from infomotiv_example_plugin.es import OnePlusOneES


@pytest.mark.parametrize("check", learner_checks(), ids=lambda c: c.__name__)
@pytest.mark.parametrize(
    "params",
    [{"n_params": 4, "seed": 3}, {"mu_init": [1.0, -2.0], "sigma_init": [0.5, 3.0], "seed": 0}],
)
def test_conformance(check, params):
    check(lambda: OnePlusOneES(**params))


def test_check_learner_runs_the_whole_suite():
    check_learner(lambda: OnePlusOneES(n_params=3, seed=0))


def test_registered_through_its_entry_point():
    assert "one-plus-one-es" in learners.available()
    opt = learners.get("one-plus-one-es", n_params=2, seed=0)
    assert isinstance(opt, OnePlusOneES) and opt.population == 1


def test_step_size_follows_the_one_fifth_rule():
    n = 8
    d = math.sqrt(n + 1)
    opt = OnePlusOneES(n_params=n, sigma_init=1.0, seed=0)
    opt.ask()
    opt.tell([0.0])  # first offspring: always a success
    assert opt.sigma == pytest.approx(np.full(n, math.exp(0.8 / d)))
    parent = opt.mu
    # one success in five leaves sigma where it was (the rule's fixed point)
    start = opt.sigma
    for r in (-1.0, -1.0, -1.0, -1.0):
        opt.ask()
        opt.tell([r])
    assert np.array_equal(opt.mu, parent)  # failures keep the parent
    assert opt.sigma == pytest.approx(start * math.exp(-0.8 / d))
    child = opt.ask()
    opt.tell([1.0])
    assert np.array_equal(opt.mu, child[0])  # a success replaces it
    assert opt.sigma == pytest.approx(start, rel=1e-12)


def _run(opt, f, batches):
    for _ in range(batches):
        opt.tell(f(opt.ask()))
    return opt


def test_converges_linearly_on_the_sphere():
    target = np.arange(1.0, 6.0)
    opt = _run(OnePlusOneES(n_params=5, sigma_init=1.0, seed=1),
               lambda t: -np.sum((t - target) ** 2, axis=1), 1500)  # fmt: skip
    assert np.linalg.norm(opt.mu - target) < 1e-6
    assert opt.sigma.max() < 1e-5  # the step size shrank with the distance


def test_step_size_grows_on_a_linear_slope():
    # on a linear function half of the offspring succeed (> 1/5): sigma must grow
    opt = _run(OnePlusOneES(n_params=3, sigma_init=0.1, seed=2), lambda t: t[:, :1].ravel(), 60)
    assert opt.sigma[0] > 1.0
