"""Learner tests that kill the mutants the other learner tests let survive.

From a mutmut run over infomotiv/learners/ (random_search.py, base.py, cma.py;
scripts/mutation.py learners-rest, 2026-12-23): the exact error messages (each
names its argument or problem), the documented defaults (sigma_init 2.0,
alpha 0.1), the bounds of the validated ranges, float64 copies of the
caller's arrays, the best-reward tie rule, ``RandomSampling``'s draw
recomputed by hand, every check and fallback of ``load_state_dict``, the
exact ``state_dict`` layout, and pycma kept quiet (no output, files or
warnings). Survivors and the equivalent mutants are listed in docs/testing.md.
"""

from __future__ import annotations

import math
import sys
import warnings

import numpy as np
import pytest

from infomotiv.learners import Learner
from infomotiv.learners.base import check_mu_sigma
from infomotiv.learners.cma import CMA
from infomotiv.learners.random_search import RandomSampling, RandomSearch


class _Widened(RandomSampling):
    """A user subclass with a required parameter (no default)."""

    def __init__(self, width, n_params=None, seed=None):
        self.width = width
        super().__init__(n_params=n_params, seed=seed)


class _Ratio(Learner):
    """A learner whose update is numpy code: mu += mean(r) / sum(r**2)."""

    name = "ratio-test"

    def __init__(self, n_params=2, seed=None):
        mu, sigma = self._init_search_space(n_params, None, 1.0)
        self.seed = seed
        self._setup(mu, sigma, 2, seed)

    def _ask(self):
        return self._mu + self._rng.standard_normal((2, self.n_params))

    def _update(self, thetas, rewards):
        return {"mu": self._mu + rewards.mean() / np.sum(rewards**2)}


# -- validation: messages and bounds --------------------------------------------------


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: RandomSearch(), ValueError,
         r"^give n_params or mu_init \(the number of policy parameters\)$"),
        (lambda: RandomSearch(n_params=0), ValueError, r"^n_params must be >= 1, got 0$"),
        (lambda: RandomSearch(mu_init=[0.0, math.nan]), ValueError,
         r"^mu_init contains NaN or infinite values$"),
        (lambda: RandomSearch(mu_init=[[1.0], [1.0, 2.0]]), TypeError,
         r"^mu_init must be a 1-D array of real numbers, got \[\[1\.0\], \[1\.0, 2\.0\]\]$"),
        (lambda: RandomSearch(n_params=2, sigma_init=0.0), ValueError,
         r"^sigma_init must be > 0\.0, got 0\.0$"),
        (lambda: RandomSearch(n_params=2, sigma_init=-1.0), ValueError,
         r"^sigma_init must be > 0\.0, got -1\.0$"),
        (lambda: RandomSampling(n_params=2, sigma_init=0.0), ValueError,
         r"^sigma_init must be > 0\.0, got 0\.0$"),
        (lambda: RandomSearch(n_params=2, sigma_init=["a", "b"]), TypeError,
         r"^sigma_init must be a real number or a 1-D array of them$"),
        (lambda: RandomSearch(n_params=2, sigma_init=[1.0, 0.0]), ValueError,
         r"^sigma_init must be finite and > 0 everywhere$"),
        (lambda: RandomSearch(n_params=2, sigma_init=[1.0, math.inf]), ValueError,
         r"^sigma_init must be finite and > 0 everywhere$"),
        (lambda: RandomSearch(n_params=2, alpha=0.0), ValueError,
         r"^alpha must be > 0\.0, got 0\.0$"),
        (lambda: RandomSearch(n_params=2, alpha=-1.0), ValueError,
         r"^alpha must be > 0\.0, got -1\.0$"),
        (lambda: RandomSearch(n_params=2, rollouts=0), ValueError,
         r"^rollouts must be >= 1, got 0$"),
        (lambda: RandomSampling(n_params=2, rollouts=0), ValueError,
         r"^rollouts must be >= 1, got 0$"),
        (lambda: RandomSearch(n_params=2, top=0), ValueError, r"^top must be >= 1, got 0$"),
        (lambda: RandomSearch(n_params=2, seed=-1), ValueError, r"^seed must be >= 0, got -1$"),
        (lambda: CMA(n_params=2, popsize=1), ValueError, r"^popsize must be >= 2, got 1$"),
        (lambda: CMA(n_params=2, options=[("CMA_active", False)]), TypeError,
         r"^options must be a dict of pycma options, got \[\('CMA_active', False\)\]$"),
    ],
)  # fmt: skip
def test_construction_errors_say_what_is_wrong(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_smallest_valid_sizes_are_accepted():
    """n_params >= 1, rollouts >= 1, top <= rollouts, popsize >= 2 (inclusive bounds)."""
    assert RandomSearch(n_params=1).mu.shape == (1,)
    assert RandomSearch(n_params=2, rollouts=1).ask().shape == (2, 2)
    assert RandomSampling(n_params=2, rollouts=1).ask().shape == (2, 2)
    assert RandomSearch(n_params=2, rollouts=3, top=3).top == 3
    cma1 = CMA(n_params=1, seed=0)  # a scalar sigma_init with one parameter
    np.testing.assert_array_equal(cma1.sigma, [2.0])
    cma2 = CMA(n_params=3, popsize=2, seed=0)
    assert cma2.population == 2
    assert cma2.ask().shape == (2, 3)


def test_ask_and_tell_errors_say_what_is_wrong():
    opt = RandomSearch(n_params=2, alpha=1e300, scale_by_std=False, seed=0)
    with pytest.raises(
        RuntimeError, match=r"^tell\(\) without a pending ask\(\): call ask\(\) first$"
    ):
        opt.tell(np.zeros(4))
    opt.ask()
    with pytest.raises(
        RuntimeError,
        match=r"^ask\(\) called twice: tell\(\) the rewards of the pending population first$",
    ):
        opt.ask()
    with pytest.raises(
        ValueError,
        match=r"^rewards must have shape \(4,\), one per row of the last ask\(\); "
        r"got shape \(3,\)$",
    ):
        opt.tell(np.zeros(3))
    # (r+ - r-) = 2e308 overflows to inf
    with pytest.raises(
        ValueError,
        match=r"^rewards produced a non-finite mu \(overflow: rewards too large\?\); "
        r"the learner is unchanged and the ask is still pending$",
    ):
        opt.tell([1e308, -1e308, 0.0, 0.0])
    assert opt.pending


def test_cma_without_pycma_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "cma", None)  # makes ``import cma`` raise ImportError
    with pytest.raises(ImportError, match=r"^the 'cma' learner needs pycma: pip install cma$"):
        CMA(n_params=2)


# -- defaults, dtypes and copies -------------------------------------------------------


def test_random_search_documented_defaults():
    """sigma_init 2.0 and alpha 0.1 (docstring); one V1 step recomputed by hand."""
    opt = RandomSearch(n_params=2, seed=3)
    assert opt.get_params() == {
        "n_params": 2, "mu_init": None, "sigma_init": 2.0, "alpha": 0.1, "rollouts": 2,
        "top": None, "scale_by_std": True, "seed": 3,
    }  # fmt: skip
    delta = np.random.default_rng(3).standard_normal((2, 2))
    thetas = opt.ask()
    expected = np.array([2.0 * delta[0], -2.0 * delta[0], 2.0 * delta[1], -2.0 * delta[1]])
    np.testing.assert_allclose(thetas, expected, rtol=1e-15)
    # rewards (r1+, r1-, r2+, r2-) = (3, 1, 0, 2): mean 1.5, std sqrt(1.25)
    opt.tell([3.0, 1.0, 0.0, 2.0])
    step = 0.1 / (2 * math.sqrt(1.25)) * ((3.0 - 1.0) * delta[0] + (0.0 - 2.0) * delta[1])
    np.testing.assert_allclose(opt.mu, step, rtol=1e-13)


def test_random_sampling_draws_centre_plus_z_times_sigma():
    """Default sigma_init 2.0 (as for PGPE); z from a generator with the same seed."""
    opt = RandomSampling(mu_init=[1.0, -3.0], seed=5)
    assert opt.get_params()["sigma_init"] == 2.0
    np.testing.assert_array_equal(opt.sigma, [2.0, 2.0])
    z = np.random.default_rng(5).standard_normal((4, 2))
    thetas = opt.ask()
    for i in range(4):
        for j, centre in enumerate([1.0, -3.0]):
            assert thetas[i, j] == pytest.approx(centre + 2.0 * z[i, j], rel=1e-15)


def test_cma_documented_defaults_and_options_kept():
    opt = CMA(n_params=3, options={"CMA_active": False}, seed=0)
    assert opt.get_params()["sigma_init"] == 2.0
    # pycma reports its stds up to a normalisation of ~3e-5
    np.testing.assert_allclose(opt.sigma, [2.0, 2.0, 2.0], rtol=1e-4)
    assert opt.get_params()["options"] == {"CMA_active": False}
    assert "options={'CMA_active': False}" in repr(opt)


def test_integer_arrays_become_float64():
    """check_mu_sigma returns float64 arrays; the stored parameters are float64 too."""
    n, mu, sigma = check_mu_sigma(None, [1, 2], [3, 4])
    assert n == 2
    assert mu.dtype == np.float64 and sigma.dtype == np.float64
    np.testing.assert_array_equal(mu, [1.0, 2.0])
    np.testing.assert_array_equal(sigma, [3.0, 4.0])
    for cls in (RandomSearch, RandomSampling):
        opt = cls(mu_init=[1, 2], sigma_init=[3, 4], seed=0)
        assert opt.mu.dtype == np.float64 and opt.sigma.dtype == np.float64
        assert opt.get_params()["mu_init"].dtype == np.float64
        assert opt.get_params()["sigma_init"].dtype == np.float64
        assert opt.ask().dtype == np.float64


@pytest.mark.parametrize("cls", [RandomSearch, RandomSampling])
def test_the_callers_arrays_are_copied(cls):
    mu0, sigma0 = np.array([1.0, 2.0]), np.array([0.5, 3.0])
    opt = cls(mu_init=mu0, sigma_init=sigma0, seed=0)
    mu0[:] = 7.0
    sigma0[:] = 9.0
    np.testing.assert_array_equal(opt.mu, [1.0, 2.0])
    np.testing.assert_array_equal(opt.sigma, [0.5, 3.0])
    np.testing.assert_array_equal(opt.get_params()["mu_init"], [1.0, 2.0])
    np.testing.assert_array_equal(opt.get_params()["sigma_init"], [0.5, 3.0])


# -- tell ------------------------------------------------------------------------------


def test_best_reward_ties_keep_the_first():
    opt = RandomSearch(n_params=2, seed=0)
    first = opt.ask()
    opt.tell([5.0, 0.0, 0.0, 0.0])
    second = opt.ask()
    opt.tell([5.0, 5.0, 1.0, 0.0])
    assert opt.best_reward == 5.0
    np.testing.assert_array_equal(opt.best_theta, first[0])
    assert not np.array_equal(first[0], second[0])


def test_numpy_floating_point_warnings_of_an_update_do_not_escape():
    """tell: an overflowing update is a ValueError (or a finite result), never a warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        opt = _Ratio(seed=0)
        opt.ask()
        opt.tell([1e200, 1e200])  # r**2 overflows to inf: the step is 1e200 / inf = 0
        np.testing.assert_array_equal(opt.mu, [0.0, 0.0])
        assert opt.batch == 1
        opt.ask()
        with pytest.raises(ValueError, match="non-finite mu"):
            opt.tell([0.0, 0.0])  # 0 / 0 (invalid)
        with pytest.raises(ValueError, match="non-finite mu"):
            opt.tell([1e-200, 1e-200])  # r**2 underflows to 0: 1e-200 / 0 (divide)
        assert opt.pending


# -- state_dict / load_state_dict --------------------------------------------------------


def test_state_dict_layout():
    opt = RandomSearch(mu_init=[1.0, 2.0], sigma_init=0.5, seed=4)
    state = opt.state_dict()
    assert set(state) == {"version", "learner", "class", "params", "rng", "batch", "pending",
                          "best_reward", "best_theta", "state"}  # fmt: skip
    assert state["version"] == 1
    assert state["learner"] == "random-search"
    assert state["class"] == "infomotiv.learners.random_search.RandomSearch"
    assert state["batch"] == 0 and state["pending"] is None
    assert state["best_reward"] == -math.inf
    np.testing.assert_array_equal(state["best_theta"], [1.0, 2.0])
    assert set(state["state"]) == {"mu", "sigma", "delta"}
    np.testing.assert_array_equal(state["state"]["mu"], [1.0, 2.0])
    np.testing.assert_array_equal(state["state"]["sigma"], [0.5, 0.5])
    assert state["state"]["delta"] is None
    assert state["rng"] == np.random.default_rng(4).bit_generator.state


def _told_random_search():
    opt = RandomSearch(n_params=2, seed=1)
    opt.tell(-np.sum(opt.ask() ** 2, axis=1))
    return opt


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda s: [1, 2], r"^state must be a dict from state_dict\(\), got list$"),
        (lambda s: {k: v for k, v in s.items() if k not in ("rng", "batch")},
         r"^state is missing \['batch', 'rng'\]; is it from state_dict\(\)\?$"),
        (lambda s: {**s, "version": 99}, r"^state has version 99, expected 1$"),
        (lambda s: {**s, "class": "x.Other"},
         r"^state is of a x\.Other, not of this infomotiv\.learners\.random_search\.RandomSearch$"),
        (lambda s: {**s, "params": {**s["params"], "alpha": 0.2, "rollouts": 3}},
         r"^state was made with different parameters: alpha, rollouts "
         r"\(state: alpha=0\.2, rollouts=3\)$"),
        (lambda s: {**s, "params": {**s["params"], "extra": 1}},
         r"^state was made with different parameters: extra \(state: extra=1\)$"),
        (lambda s: {**s, "state": {**s["state"], "extra": 1}},
         r"^state\['state'\] has keys \['delta', 'extra', 'mu', 'sigma'\], "
         r"expected \['delta', 'mu', 'sigma'\]$"),
    ],
)  # fmt: skip
def test_load_state_dict_refusals_say_what_is_wrong(change, message):
    state = change(_told_random_search().state_dict())
    opt = RandomSearch(n_params=2, seed=1)
    before = opt.state_dict()
    with pytest.raises((TypeError, ValueError), match=message):
        opt.load_state_dict(state)
    after = opt.state_dict()
    np.testing.assert_array_equal(after["state"]["mu"], before["state"]["mu"])
    assert after["rng"] == before["rng"]


@pytest.mark.parametrize("name", ["mu_init", "sigma_init"])
def test_an_array_parameter_against_none_is_a_difference(name):
    """An array-valued parameter on one side and None or a string on the other is a
    named difference, either way round (it once raised numpy's "truth value of an array
    is ambiguous": None == array compares elementwise)."""
    arrays = RandomSearch(n_params=2, **{name: np.array([1.0, 2.0])}).state_dict()
    plain = RandomSearch(n_params=2, **({"sigma_init": 2.0} if name == "sigma_init" else {}))
    for opt, state in ((plain, arrays), (RandomSearch(n_params=2, **{name: [1.0, 2.0]}),
                                           plain.state_dict())):  # fmt: skip
        with pytest.raises(ValueError, match=rf"^state was made with different parameters: "
                                             rf"{name} \(state: "):  # fmt: skip
            opt.load_state_dict(state)
    named = {**arrays, "params": {**arrays["params"], name: "12"}}
    with pytest.raises(ValueError, match=rf"different parameters: {name} \(state: {name}='12'"):
        RandomSearch(n_params=2, **{name: [1.0, 2.0]}).load_state_dict(named)


def test_a_parameter_missing_from_the_state_had_its_default():
    saved = _told_random_search()
    state = saved.state_dict()
    del state["params"]["alpha"]  # a state from before alpha existed: it was 0.1 then
    opt = RandomSearch(n_params=2, seed=1)
    opt.load_state_dict(state)
    np.testing.assert_array_equal(opt.mu, saved.mu)
    other = RandomSearch(n_params=2, alpha=0.2, seed=1)
    with pytest.raises(ValueError, match=r"different parameters: alpha \(state: alpha=0\.1\)$"):
        other.load_state_dict(state)


def test_param_defaults_are_the_constructors_defaulted_parameters():
    assert RandomSearch._param_defaults() == {
        "n_params": None, "mu_init": None, "sigma_init": 2.0, "alpha": 0.1, "rollouts": 2,
        "top": None, "scale_by_std": True, "seed": None,
    }  # fmt: skip
    assert _Widened._param_defaults() == {"n_params": None, "seed": None}
    state = _Widened(1.5, n_params=2, seed=0).state_dict()
    del state["params"]["width"]  # a required parameter has no default to fall back on
    with pytest.raises(ValueError, match=r"different parameters: width \(state: width=None\)$"):
        _Widened(1.5, n_params=2).load_state_dict(state)


def test_best_values_are_restored_and_default_to_minus_inf_and_mu():
    saved = _told_random_search()
    assert not np.array_equal(saved.best_theta, saved.mu)
    opt = RandomSearch(n_params=2)
    opt.load_state_dict(saved.state_dict())
    assert opt.best_reward == saved.best_reward
    np.testing.assert_array_equal(opt.best_theta, saved.best_theta)
    state = saved.state_dict()
    del state["best_reward"], state["best_theta"]
    opt = RandomSearch(n_params=2)
    opt.load_state_dict(state)
    assert opt.best_reward == -math.inf
    np.testing.assert_array_equal(opt.best_theta, saved.mu)
    assert opt.best_theta.dtype == np.float64
    state["best_theta"] = [4, 5]  # e.g. from JSON
    opt.load_state_dict(state)
    assert opt.best_theta.dtype == np.float64
    np.testing.assert_array_equal(opt.best_theta, [4.0, 5.0])


def test_pending_is_restored_as_float():
    opt = RandomSampling(n_params=2, seed=0)
    opt.ask()
    state = opt.state_dict()
    state["pending"] = [[1, 2], [3, 4], [5, 6], [7, 8]]  # integers, e.g. from JSON
    fresh = RandomSampling(n_params=2)
    fresh.load_state_dict(state)
    assert fresh.state_dict()["pending"].dtype == np.float64
    fresh.tell([0.0, 0.0, 9.0, 0.0])
    assert fresh.mu.dtype == np.float64 and fresh.best_theta.dtype == np.float64
    np.testing.assert_array_equal(fresh.mu, [5.0, 6.0])


def test_cma_state_holds_and_restores_mu_and_sigma():
    saved = CMA(n_params=3, seed=2)
    saved.tell(-np.sum(saved.ask() ** 2, axis=1))
    state = saved.state_dict()
    np.testing.assert_array_equal(state["state"]["mu"], saved.mu)
    np.testing.assert_array_equal(state["state"]["sigma"], saved.sigma)
    opt = CMA(n_params=3)
    opt.load_state_dict(state)
    np.testing.assert_array_equal(opt.mu, saved.mu)  # before any tell
    np.testing.assert_array_equal(opt.sigma, saved.sigma)


# -- pycma kept quiet --------------------------------------------------------------------


def test_pycma_prints_writes_and_warns_nothing(capsys, tmp_path, monkeypatch):
    """verbose=-9 silences even pycma's warnings (CMA_elitist='initial' warns otherwise)."""
    monkeypatch.chdir(tmp_path)
    np.random.seed(11)  # noqa: NPY002 - the legacy global generator is the point
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for options in (None, {"CMA_elitist": "initial"}):
            opt = CMA(n_params=3, options=options, seed=0)
            for _ in range(3):
                t = opt.ask()
                opt.tell(-np.sum(t**2, axis=1))
    out, err = capsys.readouterr()
    assert out == "" and err == ""
    assert list(tmp_path.iterdir()) == []
    assert np.array_equal(np.random.get_state()[1], before)  # noqa: NPY002
