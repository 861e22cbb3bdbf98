"""Learners: PGPE against the paper's formulas, the random baselines, ask/tell rules."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from infomotiv import learners
from infomotiv.learners import Learner, UnknownNameError
from infomotiv.learners.pgpe import PGPE
from infomotiv.learners.random_search import RandomSampling, RandomSearch
from infomotiv.testing import learner_checks

# Parameters under which each registered learner runs the conformance suite.
CONFORMANCE_PARAMS = {
    "pgpe": [
        {"n_params": 4, "seed": 3},
        {"mu_init": [1.0, -2.0], "sigma_init": [0.5, 3.0], "rollouts": 3, "seed": 1},
        {"n_params": 3, "optimizer": "adam", "fitness_shaping": "centered-ranks", "seed": 2},
        {
            "n_params": 3,
            "optimizer": "clipup",
            "max_speed": 0.3,
            "sigma_max_change": 0.2,
            "seed": 4,
        },
    ],
    "cma": [
        {"n_params": 4, "seed": 3},
        {"mu_init": [1.0, -2.0, 0.5], "sigma_init": [0.5, 3.0, 1.0], "popsize": 6, "seed": 1},
        {"n_params": 6, "diagonal": True, "seed": 2},
    ],
    "random-search": [
        {"n_params": 4, "seed": 3},
        {"n_params": 3, "rollouts": 4, "top": 2, "seed": 5},
    ],
    "random-sampling": [{"n_params": 4, "seed": 3}, {"mu_init": [1.0, 2.0, 3.0], "seed": 0}],
}


def _builtin_learners():
    """The learners this distribution declares (installed plugins test themselves)."""
    reg = learners.registry
    return [n for n in reg.available() if reg.spec(n).distribution == "infomotiv"]


def _conformance_cases():
    for name in _builtin_learners():
        for params in CONFORMANCE_PARAMS.get(name, [{}]):
            for check in learner_checks():
                yield pytest.param(name, params, check, id=f"{name}-{params}-{check.__name__}")


def test_every_learner_has_conformance_params():
    missing = set(_builtin_learners()) - set(CONFORMANCE_PARAMS)
    assert not missing, f"add conformance parameters for {missing}"


@pytest.mark.parametrize("name, params, check", list(_conformance_cases()))
def test_conformance(name, params, check):
    check(lambda: learners.get(name, **params))


# -- an independent, loop-by-loop reference of the paper's PGPE step ----------------------


def pgpe_reference(mu, sigma, eps, rewards, m, b, first, alpha, alpha_sigma, delta, floor):
    """One PGPE batch written out scalar by scalar from the issue's formulas."""
    n_pairs = len(eps)
    m = max([m, *rewards])
    pairs = [(rewards[2 * k], rewards[2 * k + 1]) for k in range(n_pairs)]
    if first:
        b = sum((rp + rm) / 2 for rp, rm in pairs) / n_pairs
    new_mu, new_sigma = [], []
    for i in range(len(mu)):
        d_mu = d_sigma = 0.0
        for k, (rp, rm) in enumerate(pairs):
            den = 2 * m - rp - rm
            if den != 0:
                d_mu += alpha * eps[k][i] * (rp - rm) / den
            if m - b != 0:
                d_sigma += (
                    alpha_sigma
                    / (m - b)
                    * ((rp + rm) / 2 - b)
                    * (eps[k][i] ** 2 - sigma[i] ** 2)
                    / sigma[i]
                )
        new_mu.append(mu[i] + d_mu / n_pairs)
        new_sigma.append(max(sigma[i] + d_sigma / n_pairs, floor))
    new_b = (1 - delta) * b + delta * sum((rp + rm) / 2 for rp, rm in pairs) / n_pairs
    return np.array(new_mu), np.array(new_sigma), m, new_b


def _eps_of(thetas, mu):
    return [list(row - mu) for row in thetas[0::2]]


@pytest.mark.parametrize("rollouts", [1, 2, 3])
def test_pgpe_matches_hand_computation_over_batches(rollouts):
    kw = dict(alpha=0.2, alpha_sigma=0.05, delta=0.1, sigma_floor=1e-8)
    opt = PGPE(
        mu_init=[0.5, -1.0, 2.0], sigma_init=[1.0, 2.0, 0.5], rollouts=rollouts, seed=11, **kw
    )
    rng = np.random.default_rng(0)
    m, b = -math.inf, 0.0
    for batch in range(4):
        mu, sigma = opt.mu, opt.sigma
        thetas = opt.ask()
        rewards = rng.normal(size=2 * rollouts) * 3.0
        exp_mu, exp_sigma, m, b = pgpe_reference(
            mu,
            sigma,
            _eps_of(thetas, mu),
            list(rewards),
            m,
            b,
            batch == 0,
            kw["alpha"],
            kw["alpha_sigma"],
            kw["delta"],
            kw["sigma_floor"],
        )
        opt.tell(rewards)
        np.testing.assert_allclose(opt.mu, exp_mu, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(opt.sigma, exp_sigma, rtol=1e-12, atol=1e-14)
        assert opt.m == m
        assert opt.b == pytest.approx(b, rel=1e-13, abs=1e-14)


def test_pgpe_one_step_by_hand():
    """A single pair worked out with pen and paper numbers."""
    opt = PGPE(mu_init=[1.0], sigma_init=2.0, alpha=0.1, rollouts=1, seed=0)
    theta = opt.ask()
    eps = theta[0, 0] - 1.0
    assert theta[1, 0] == pytest.approx(1.0 - eps)
    opt.tell([3.0, 1.0])
    # m = 3; first batch b = (3 + 1)/2 = 2; d_mu = 0.1 eps (3 - 1)/(6 - 4) = 0.1 eps;
    # d_sigma = 0.1/(3 - 2) * (2 - 2) * ... = 0; then b = 0.9*2 + 0.1*2 = 2.
    assert opt.mu[0] == pytest.approx(1.0 + 0.1 * eps, rel=1e-14)
    assert opt.sigma[0] == 2.0
    assert (opt.m, opt.b) == (3.0, pytest.approx(2.0))
    # second batch: pair (r+, r-) = (0, 4); m = 4; b stays 2 for the steps
    mu, theta = opt.mu[0], opt.ask()
    eps = theta[0, 0] - mu
    opt.tell([0.0, 4.0])
    # d_mu = 0.1 eps (0 - 4)/(8 - 4) = -0.1 eps
    # d_sigma = 0.1/(4 - 2) * (2 - 2) * ... = 0 (the pair mean equals b)
    assert opt.mu[0] == pytest.approx(mu - 0.1 * eps, rel=1e-14)
    assert opt.sigma[0] == 2.0
    # third batch: pair (5, 3): m = 5, b = 2, pair mean 4
    mu, theta = opt.mu[0], opt.ask()
    eps = theta[0, 0] - mu
    opt.tell([5.0, 3.0])
    # d_mu = 0.1 eps (2)/(10 - 8) = 0.1 eps; d_sigma = 0.1/3 * 2 * (eps^2 - 4)/2
    assert opt.mu[0] == pytest.approx(mu + 0.1 * eps, rel=1e-14)
    assert opt.sigma[0] == pytest.approx(2.0 + 0.1 / 3.0 * (eps**2 - 4.0), rel=1e-13)
    assert opt.b == pytest.approx(0.9 * 2.0 + 0.1 * 4.0)


def test_pgpe_zero_denominators_give_zero_steps():
    opt = PGPE(n_params=3, seed=2)
    opt.ask()
    opt.tell(np.full(4, 7.0))  # every r = m (2m - r+ - r- = 0) and m - b = 0
    assert np.array_equal(opt.mu, np.zeros(3))
    assert np.array_equal(opt.sigma, np.full(3, 2.0))
    assert (opt.m, opt.b) == (7.0, 7.0)
    # m - b = 0 again but the mu step is defined: only the sigma term vanishes
    thetas = opt.ask()
    opt.tell([7.0, 5.0, 7.0, 7.0])
    assert np.isfinite(opt.mu).all() and np.isfinite(opt.sigma).all()
    eps = thetas[0] - 0.0
    # d_mu = alpha/2 * eps1 * (7-5)/(14-12) = 0.05 eps1; d_sigma = 0
    np.testing.assert_allclose(opt.mu, 0.05 * eps, rtol=1e-13)
    assert np.array_equal(opt.sigma, np.full(3, 2.0))


def test_pgpe_sigma_floor():
    floor = 1e-3
    opt = PGPE(n_params=6, sigma_init=1.0, sigma_floor=floor, seed=4)
    opt.ask()
    opt.tell([1e-3, 0.0, 0.0, 0.0])  # m - b becomes tiny ...
    mu, sigma, m, b = opt.mu, opt.sigma, opt.m, opt.b
    thetas = opt.ask()
    rewards = [-100.0, -100.0, 0.0, 0.0]  # ... so this pair's sigma term is huge
    raw = pgpe_reference(
        mu, sigma, _eps_of(thetas, mu), rewards, m, b, False, 0.1, 0.1, 0.1, -math.inf
    )[1]
    assert (raw < floor).any() and (raw > floor).any()  # the case is a real test
    opt.tell(rewards)
    np.testing.assert_allclose(opt.sigma, np.maximum(raw, floor), rtol=1e-12)
    assert opt.sigma.min() == floor


def test_pgpe_ask_rows_are_symmetric_pairs_in_order():
    opt = PGPE(mu_init=[1.0, -3.0, 0.0, 2.0], sigma_init=[0.1, 1.0, 10.0, 3.0], rollouts=3, seed=9)
    thetas = opt.ask()
    assert thetas.shape == (6, 4)
    plus, minus = thetas[0::2], thetas[1::2]
    np.testing.assert_allclose((plus + minus) / 2, np.tile(opt.mu, (3, 1)), atol=1e-12)
    assert not np.allclose(plus[0], plus[1])  # three different perturbations


def test_pgpe_perturbations_have_std_sigma():
    sigma = np.array([0.1, 1.0, 5.0])
    opt = PGPE(n_params=3, sigma_init=sigma, rollouts=4000, seed=1)
    eps = opt.ask()[0::2]  # mu = 0, so these are the perturbations
    # 4000 normal draws: the sample std is within ~5 standard errors (2.2 %)
    np.testing.assert_allclose(eps.std(axis=0), sigma, rtol=0.06)
    np.testing.assert_allclose(eps.mean(axis=0), 0.0, atol=5 * sigma.max() / math.sqrt(4000))


def test_pgpe_alpha_sigma_defaults_to_alpha():
    a = PGPE(n_params=3, alpha=0.3, seed=5)
    b = PGPE(n_params=3, alpha=0.3, alpha_sigma=0.3, seed=5)
    for _ in range(3):
        ta, tb = a.ask(), b.ask()
        r = -np.sum(ta**2, axis=1)
        a.tell(r)
        b.tell(-np.sum(tb**2, axis=1))
    assert np.array_equal(a.sigma, b.sigma) and a.get_params()["alpha_sigma"] is None


def test_pgpe_overflowing_update_is_rejected_and_learner_unchanged():
    opt = PGPE(n_params=2, seed=0)
    opt.ask()
    state = opt.state_dict()
    with pytest.raises(ValueError, match="non-finite"):
        opt.tell([1e308, -1e308, 0.0, 0.0])
    assert opt.pending and opt.batch == 0
    after = opt.state_dict()
    assert after["rng"] == state["rng"] and np.array_equal(after["pending"], state["pending"])
    opt.tell([1.0, 0.0, 0.0, 0.0])
    assert opt.batch == 1


@given(
    rewards=st.lists(
        st.floats(min_value=-1e6, max_value=1e6, allow_nan=False), min_size=4, max_size=4
    ),
    seed=st.integers(0, 2**16),
)
@settings(max_examples=60)
def test_pgpe_steps_bounded_and_finite(rewards, seed):
    """|d_mu_i| <= alpha max_k |eps_ki|: the max-reward normalisation bounds the step."""
    opt = PGPE(n_params=3, alpha=0.1, seed=seed)
    thetas = opt.ask()
    eps = thetas[0::2]
    opt.tell(rewards)
    assert np.isfinite(opt.mu).all() and (opt.sigma >= opt.sigma_floor).all()
    bound = 0.1 * np.abs(eps).max(axis=0)
    assert (np.abs(opt.mu) <= bound * (1 + 1e-12)).all()


# -- solving standard problems from the documented defaults ------------------------------


def _solve(f, opt, batches):
    for _ in range(batches):
        thetas = opt.ask()
        opt.tell(f(thetas))
    return opt


def sphere(thetas):
    return -np.sum(thetas**2, axis=1)


SHIFT = np.array([3.0, -6.0, 9.0, 1.5, -4.5])


def shifted_quadratic(thetas):
    """An isotropic bowl centred away from mu_init = 0 (optimum SHIFT, value 0)."""
    return -np.sum((thetas - SHIFT) ** 2, axis=1)


@pytest.mark.parametrize("seed", range(4))
def test_pgpe_solves_sphere_from_defaults(seed):
    opt = _solve(sphere, PGPE(mu_init=np.full(5, 3.0), seed=seed), 2000)
    assert -sphere(opt.mu[None])[0] < 1e-8  # from 45 at mu_init


@pytest.mark.parametrize("seed", range(4))
def test_pgpe_solves_shifted_quadratic_from_defaults(seed):
    opt = _solve(shifted_quadratic, PGPE(n_params=5, seed=seed), 3000)
    np.testing.assert_allclose(opt.mu, SHIFT, atol=1e-3)


def rosenbrock(thetas):
    x, y = thetas[:, 0], thetas[:, 1]
    return -(100.0 * (y - x**2) ** 2 + (1.0 - x) ** 2)


@pytest.mark.xfail(
    strict=True,
    reason="the paper's PGPE stalls in Rosenbrock's curved valley: sigma collapses and the "
    "max-reward normalisation shrinks the mu step (see docs/learners.md)",
)
def test_pgpe_solves_rosenbrock_2d_from_defaults():
    for seed in range(2):
        opt = _solve(rosenbrock, PGPE(mu_init=[-1.2, 1.0], seed=seed), 5000)
        assert -rosenbrock(opt.mu[None])[0] < 1e-2  # from 24.2 at the classic start


# -- random search (ARS V1 / V1-t) --------------------------------------------------------


def ars_reference(mu, nu, delta, rewards, alpha, top, scale_by_std):
    pairs = [(rewards[2 * k], rewards[2 * k + 1], delta[k]) for k in range(len(delta))]
    pairs = sorted(pairs, key=lambda p: -max(p[0], p[1]))[:top]  # sorted() is stable
    used = [p[0] for p in pairs] + [p[1] for p in pairs]
    mean = sum(used) / len(used)
    std = math.sqrt(sum((u - mean) ** 2 for u in used) / len(used))
    step = np.zeros_like(mu)
    for rp, rm, d in pairs:
        step += (rp - rm) * np.asarray(d)
    scale = alpha / top
    if scale_by_std:
        if std == 0:
            return mu.copy()
        scale /= std
    return mu + scale * step


@pytest.mark.parametrize("top, scale_by_std", [(None, True), (2, True), (1, True), (None, False)])
def test_random_search_matches_ars_formula(top, scale_by_std):
    nu = np.array([0.5, 2.0, 1.0])
    opt = RandomSearch(
        mu_init=[1.0, 0.0, -1.0],
        sigma_init=nu,
        alpha=0.05,
        rollouts=4,
        top=top,
        scale_by_std=scale_by_std,
        seed=7,
    )
    rng = np.random.default_rng(1)
    for _ in range(3):
        mu = opt.mu
        thetas = opt.ask()
        plus, minus = thetas[0::2], thetas[1::2]
        np.testing.assert_allclose((plus + minus) / 2, np.tile(mu, (4, 1)), atol=1e-12)
        delta = (plus - mu) / nu  # the standard-normal directions
        rewards = rng.normal(size=8)
        expected = ars_reference(mu, nu, list(delta), list(rewards), 0.05, top or 4, scale_by_std)
        opt.tell(rewards)
        np.testing.assert_allclose(opt.mu, expected, rtol=1e-12, atol=1e-14)
        assert np.array_equal(opt.sigma, nu)  # exploration noise is fixed


def test_random_search_top_one_uses_only_the_best_direction():
    opt = RandomSearch(n_params=2, alpha=0.1, rollouts=3, top=1, seed=0)
    thetas = opt.ask()
    # direction 2 (rows 2, 3) holds the best reward; its pair difference is 5 - 1
    opt.tell([0.0, 0.5, 1.0, 5.0, -2.0, 0.0])
    d = (thetas[2] - 0.0) / 2.0
    # mu = 0.1 / (1 * std(1, 5)) * (1 - 5) * d with std = 2
    np.testing.assert_allclose(opt.mu, 0.1 / 2.0 * (1.0 - 5.0) * d, rtol=1e-13)


def test_random_search_equal_rewards_do_not_move():
    opt = RandomSearch(n_params=3, seed=0)
    opt.ask()
    opt.tell(np.ones(4))
    assert np.array_equal(opt.mu, np.zeros(3))


def test_random_search_same_evaluations_per_batch_as_pgpe():
    for rollouts in (1, 2, 5):
        ars = RandomSearch(n_params=3, rollouts=rollouts, seed=0)
        assert ars.population == PGPE(n_params=3, rollouts=rollouts).population == 2 * rollouts
        assert ars.ask().shape == (2 * rollouts, 3)


def test_random_search_descends_sphere():
    opt = _solve(
        sphere, RandomSearch(mu_init=np.full(5, 3.0), alpha=0.1, sigma_init=0.5, seed=0), 400
    )
    # the normalised step has a fixed length ~alpha: it reaches the optimum to ~alpha
    assert np.linalg.norm(opt.mu) < 0.5  # from 6.7


def test_random_search_rejects_bad_top():
    with pytest.raises(ValueError, match="top"):
        RandomSearch(n_params=2, rollouts=2, top=3)
    with pytest.raises(ValueError, match="top"):
        RandomSearch(n_params=2, top=0)
    with pytest.raises(TypeError, match="scale_by_std"):
        RandomSearch(n_params=2, scale_by_std="yes")


# -- random sampling ----------------------------------------------------------------------


def test_random_sampling_keeps_the_best_and_samples_around_mu_init():
    mu_init = np.array([2.0, -1.0])
    opt = RandomSampling(mu_init=mu_init, sigma_init=0.5, rollouts=3, seed=3)
    assert np.array_equal(opt.mu, mu_init)
    seen, rows = [], []
    for _ in range(200):
        thetas = opt.ask()
        r = shifted_quadratic(np.pad(thetas, ((0, 0), (0, 3))))
        opt.tell(r)
        seen.extend(r)
        rows.extend(thetas)
        best = int(np.argmax(seen))  # first of the maxima, as the learner keeps
        assert np.array_equal(opt.mu, rows[best])
        assert opt.best_reward == seen[best]
    rows = np.asarray(rows)
    # nothing is learnt: the draws stay centred on mu_init with std sigma_init
    np.testing.assert_allclose(rows.mean(axis=0), mu_init, atol=5 * 0.5 / math.sqrt(1200))
    np.testing.assert_allclose(rows.std(axis=0), 0.5, rtol=0.1)
    assert np.array_equal(opt.sigma, np.full(2, 0.5))


def test_random_sampling_ties_keep_the_first():
    opt = RandomSampling(n_params=2, seed=0)
    thetas = opt.ask()
    opt.tell([1.0, 1.0, 0.0, 0.0])
    assert np.array_equal(opt.mu, thetas[0])
    opt.ask()
    opt.tell([1.0, 1.0, 1.0, 1.0])  # not strictly better: keep
    assert np.array_equal(opt.mu, thetas[0])


# -- the ask/tell contract and the state -----------------------------------------------


@pytest.mark.parametrize("cls", [PGPE, RandomSearch, RandomSampling])
def test_resume_bit_identical_over_pickle(cls):
    whole = cls(n_params=5, seed=42)
    asked = [t.copy() for t in (_ask_tell(whole) for _ in range(8))]
    part = cls(n_params=5, seed=42)
    for _ in range(3):
        _ask_tell(part)
    blob = pickle.dumps(part.state_dict())
    resumed = cls.from_state_dict(pickle.loads(blob))
    rest = [_ask_tell(resumed) for _ in range(5)]
    for x, y in zip(asked[3:], rest, strict=True):
        assert np.array_equal(x, y)
    assert np.array_equal(resumed.mu, whole.mu) and np.array_equal(resumed.sigma, whole.sigma)
    assert resumed.batch == whole.batch == 8


def _ask_tell(opt):
    thetas = opt.ask()
    opt.tell(shifted_quadratic(thetas))
    return thetas


def test_load_state_dict_checks_class_and_params():
    a = PGPE(n_params=3, seed=0)
    state = a.state_dict()
    with pytest.raises(ValueError, match="PGPE"):
        RandomSearch(n_params=3).load_state_dict(state)
    with pytest.raises(ValueError, match="alpha"):
        PGPE(n_params=3, alpha=0.5).load_state_dict(state)
    with pytest.raises(ValueError, match="n_params"):
        PGPE(n_params=4).load_state_dict(state)
    with pytest.raises(TypeError):
        PGPE(n_params=3).load_state_dict([1, 2])
    PGPE(n_params=3, seed=123).load_state_dict(state)  # another seed is fine


def test_rejected_tell_keeps_pending_ask():
    opt = PGPE(n_params=2, seed=0)
    thetas = opt.ask()
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        opt.tell([1.0, 2.0])
    with pytest.raises(ValueError, match="NaN"):
        opt.tell([1.0, np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="NaN or infinite"):
        opt.tell([1.0, -np.inf, 0.0, 0.0])
    opt.tell(sphere(thetas))
    assert opt.batch == 1
    with pytest.raises(RuntimeError, match="ask"):
        opt.tell(sphere(thetas))


def test_ask_twice_and_tell_first_raise():
    opt = RandomSearch(n_params=2, seed=0)
    with pytest.raises(RuntimeError, match="ask"):
        opt.tell(np.zeros(4))
    opt.ask()
    with pytest.raises(RuntimeError, match="twice"):
        opt.ask()


@pytest.mark.parametrize(
    "kwargs, exc, word",
    [
        ({}, ValueError, "n_params"),
        ({"n_params": 0}, ValueError, "n_params"),
        ({"n_params": 2.5}, TypeError, "n_params"),
        ({"mu_init": [1.0, 2.0], "n_params": 3}, ValueError, "mu_init"),
        ({"mu_init": [[1.0, 2.0]]}, ValueError, "mu_init"),
        ({"mu_init": [1.0, np.nan]}, ValueError, "mu_init"),
        ({"mu_init": ["a", "b"]}, TypeError, "mu_init"),
        ({"n_params": 2, "sigma_init": 0.0}, ValueError, "sigma_init"),
        ({"n_params": 2, "sigma_init": [1.0, -1.0]}, ValueError, "sigma_init"),
        ({"n_params": 2, "sigma_init": [1.0, 1.0, 1.0]}, ValueError, "sigma_init"),
        ({"n_params": 2, "alpha": 0.0}, ValueError, "alpha"),
        ({"n_params": 2, "alpha_sigma": -0.1}, ValueError, "alpha_sigma"),
        ({"n_params": 2, "m_init": math.inf}, ValueError, "m_init"),
        ({"n_params": 2, "m_init": math.nan}, ValueError, "m_init"),
        ({"n_params": 2, "delta": 1.5}, ValueError, "delta"),
        ({"n_params": 2, "rollouts": 0}, ValueError, "rollouts"),
        ({"n_params": 2, "sigma_floor": 0.0}, ValueError, "sigma_floor"),
        ({"n_params": 2, "sigma_init": 1e-9}, ValueError, "sigma_floor"),
        ({"n_params": 2, "seed": -1}, ValueError, "seed"),
        ({"n_params": 2, "seed": True}, TypeError, "seed"),
    ],
)
def test_pgpe_parameter_validation(kwargs, exc, word):
    with pytest.raises(exc, match=word):
        PGPE(**kwargs)


def test_pgpe_m_init_finite_is_used():
    opt = PGPE(n_params=2, m_init=100.0, seed=0)
    opt.ask()
    opt.tell([1.0, 2.0, 3.0, 4.0])
    assert opt.m == 100.0


def test_get_params_round_trip_and_mu_init_is_copied():
    mu0 = np.array([1.0, 2.0])
    opt = PGPE(mu_init=mu0, sigma_init=[1.0, 3.0], alpha=0.2, seed=1)
    mu0[0] = 99.0
    params = opt.get_params()
    assert params["mu_init"][0] == 1.0 and params["n_params"] == 2
    clone = PGPE(**params)
    assert np.array_equal(
        clone.ask(), PGPE(mu_init=[1.0, 2.0], sigma_init=[1.0, 3.0], alpha=0.2, seed=1).ask()
    )
    assert repr(opt).startswith("PGPE(")


# -- registry ----------------------------------------------------------------------------


def test_registry_lists_builtins_and_rejects_unknown():
    assert {"pgpe", "random-search", "random-sampling"} <= set(learners.available())
    with pytest.raises(UnknownNameError, match="pgpe") as info:
        learners.get("pgep")
    assert "Did you mean 'pgpe'" in str(info.value)
    assert isinstance(info.value, ValueError)


def test_registry_get_by_name_class_and_instance():
    opt = learners.get("pgpe", n_params=29, sigma_init=5.0, alpha=0.1, seed=0)
    assert isinstance(opt, PGPE) and isinstance(opt, Learner)
    assert opt.ask().shape == (4, 29)
    assert learners.get(opt) is opt
    with pytest.raises(TypeError):
        learners.get(opt, seed=1)
    assert isinstance(learners.get(RandomSampling, n_params=2), RandomSampling)
    assert type(learners.get("random-search", n_params=2)) is RandomSearch
    assert type(learners.get("random-sampling", n_params=2)) is RandomSampling


def test_register_a_plugin_learner():
    class Constant(RandomSampling):
        name = "constant-test"

    learners.register("constant-test", Constant)
    try:
        assert "constant-test" in learners.available()
        assert isinstance(learners.get("constant-test", n_params=2), Constant)
    finally:
        learners.registry.unregister("constant-test")
