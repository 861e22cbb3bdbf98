"""PGPE beyond the paper: centred ranks, Adam, ClipUp, sigma_max_change.

Each variant is checked against a plain-Python reference written from its
paper (Salimans et al. 2017; Kingma & Ba 2015, Algorithm 1; Toklu et al. 2020,
Algorithm 1) and on steps small enough to do by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from infomotiv.learners.pgpe import PGPE

# -- references, scalar by scalar -----------------------------------------------------


def centered_ranks_reference(rewards):
    """Salimans et al. (2017): rank / (n - 1) - 1/2 (rank 0 lowest); ties: mean rank."""
    n = len(rewards)
    out = []
    for r in rewards:
        below = sum(1 for x in rewards if x < r)
        equal = sum(1 for x in rewards if x == r)
        rank = below + (equal - 1) / 2  # the mean of the tied ranks below .. below+equal-1
        out.append(rank / (n - 1) - 0.5)
    return out


def coefficients_reference(rewards, m, b, first, shaping):
    k = len(rewards) // 2
    m = max([m, *rewards])
    pairs = [(rewards[2 * j], rewards[2 * j + 1]) for j in range(k)]
    mean_pair = sum((p + q) / 2 for p, q in pairs) / k
    if first:
        b = mean_pair
    if shaping == "centered-ranks":
        u = centered_ranks_reference(rewards)
        c_mu = [(u[2 * j] - u[2 * j + 1]) / 2 for j in range(k)]
        c_sigma = [(u[2 * j] + u[2 * j + 1]) / 2 for j in range(k)]
    else:
        c_mu = [(p - q) / (2 * m - p - q) if 2 * m - p - q != 0 else 0.0 for p, q in pairs]
        c_sigma = [((p + q) / 2 - b) / (m - b) if m != b else 0.0 for p, q in pairs]
    return c_mu, c_sigma, m, b, mean_pair


def adam_reference(theta, g, state, t, alpha, beta1=0.9, beta2=0.999, eps=1e-8):
    """Kingma & Ba (2015), Algorithm 1, as ascent on g (state: lists m, v)."""
    m, v = state
    new_theta, new_m, new_v = [], [], []
    for i in range(len(theta)):
        mi = beta1 * m[i] + (1 - beta1) * g[i]
        vi = beta2 * v[i] + (1 - beta2) * g[i] ** 2
        m_hat = mi / (1 - beta1**t)
        v_hat = vi / (1 - beta2**t)
        new_theta.append(theta[i] + alpha * m_hat / (math.sqrt(v_hat) + eps))
        new_m.append(mi)
        new_v.append(vi)
    return new_theta, (new_m, new_v)


def clipup_reference(theta, g, velocity, alpha, momentum, max_speed):
    """Toklu et al. (2020), Algorithm 1: v = clip(m v + alpha g/|g|), x = x + v."""
    norm = math.sqrt(sum(x * x for x in g))
    v = [momentum * velocity[i] + alpha * g[i] / norm for i in range(len(g))]
    speed = math.sqrt(sum(x * x for x in v))
    if speed > max_speed:
        v = [x * max_speed / speed for x in v]
    return [theta[i] + v[i] for i in range(len(theta))], v


def variant_reference(opt_state, eps, rewards, kw, batch):
    """One batch of the PGPE variant given by ``kw`` (state: mu, sigma, m, b, opt)."""
    mu, sigma, m, b, ostate = opt_state
    k, n = len(eps), len(mu)
    c_mu, c_sigma, m, b, mean_pair = coefficients_reference(
        rewards, m, b, batch == 0, kw.get("fitness_shaping")
    )
    g = [sum(c_mu[j] * eps[j][i] for j in range(k)) / k for i in range(n)]
    alpha = kw.get("alpha", 0.1)
    alpha_sigma = kw.get("alpha_sigma") or alpha
    new_sigma = []
    for i in range(n):
        d = sum(c_sigma[j] * (eps[j][i] ** 2 - sigma[i] ** 2) for j in range(k)) / k
        v = sigma[i] + alpha_sigma * d / sigma[i]
        c = kw.get("sigma_max_change")
        if c is not None:
            v = min(max(v, sigma[i] * (1 - c)), sigma[i] * (1 + c))
        new_sigma.append(max(v, kw.get("sigma_floor", 1e-8)))
    opt = kw.get("optimizer", "sgd")
    if opt == "sgd":
        new_mu = [mu[i] + alpha * g[i] for i in range(n)]
    elif opt == "adam":
        new_mu, ostate = adam_reference(mu, g, ostate, batch + 1, alpha)
    else:
        v_max = kw.get("max_speed") or 2 * alpha
        new_mu, ostate = clipup_reference(mu, g, ostate, alpha, kw.get("momentum", 0.9), v_max)
    delta = kw.get("delta", 0.1)
    return new_mu, new_sigma, m, (1 - delta) * b + delta * mean_pair, ostate


VARIANTS = [
    {"fitness_shaping": "centered-ranks"},
    {"optimizer": "adam"},
    {"optimizer": "adam", "fitness_shaping": "centered-ranks", "alpha": 0.05},
    {"optimizer": "clipup"},
    {"optimizer": "clipup", "fitness_shaping": "centered-ranks", "max_speed": 0.15},
    {"optimizer": "clipup", "momentum": 0.5, "max_speed": 10.0},
    {"sigma_max_change": 0.2, "alpha_sigma": 0.5},
    {"optimizer": "clipup", "fitness_shaping": "centered-ranks", "sigma_max_change": 0.2},
]


@pytest.mark.parametrize("kw", VARIANTS, ids=[str(v) for v in VARIANTS])
@pytest.mark.parametrize("rollouts", [1, 3])
def test_variant_matches_reference_over_batches(kw, rollouts):
    opt = PGPE(
        mu_init=[0.5, -1.0, 2.0], sigma_init=[1.0, 2.0, 0.5], rollouts=rollouts, seed=5, **kw
    )
    n = 3
    ostate = [0.0] * n if kw.get("optimizer") == "clipup" else ([0.0] * n, [0.0] * n)
    state = (list(opt.mu), list(opt.sigma), -math.inf, 0.0, ostate)
    rng = np.random.default_rng(2)
    for batch in range(6):
        thetas = opt.ask()
        eps = [list(row - np.asarray(state[0])) for row in thetas[0::2]]
        rewards = list(np.round(rng.normal(size=2 * rollouts) * 3.0, 1))  # some ties
        state = variant_reference(state, eps, rewards, kw, batch)
        opt.tell(rewards)
        np.testing.assert_allclose(opt.mu, state[0], rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(opt.sigma, state[1], rtol=1e-12, atol=1e-14)
        assert opt.m == state[2] and opt.b == pytest.approx(state[3], rel=1e-13, abs=1e-14)


def test_centered_ranks_by_hand():
    from infomotiv.learners._kernels import centered_ranks

    got = centered_ranks(np.array([3.0, -1.0, 10.0, 0.0, 5.0]))
    # ranks 2, 0, 4, 1, 3 of n = 5 -> rank/4 - 1/2
    np.testing.assert_array_equal(got, [0.0, -0.5, 0.5, -0.25, 0.25])
    # a tie shares the mean of ranks 1 and 2: 1.5/3 - 1/2 = 0
    np.testing.assert_array_equal(
        centered_ranks(np.array([7.0, 2.0, 2.0, -4.0])), [0.5, 0, 0, -0.5]
    )
    assert centered_ranks(np.array([4.0, 4.0, 4.0, 4.0])).tolist() == [0.0] * 4


def test_centered_ranks_one_pair_by_hand():
    opt = PGPE(mu_init=[1.0, 0.0], sigma_init=2.0, alpha=0.1, rollouts=1, seed=0,
               fitness_shaping="centered-ranks")  # fmt: skip
    theta = opt.ask()
    eps = theta[0] - [1.0, 0.0]
    opt.tell([-50.0, -1000.0])  # u = (1/2, -1/2): c_mu = 1/2, c_sigma = 0
    np.testing.assert_allclose(opt.mu, [1.0, 0.0] + 0.1 * 0.5 * eps, rtol=1e-15)
    assert np.array_equal(opt.sigma, [2.0, 2.0])


def test_centered_ranks_is_invariant_to_monotone_transforms():
    a = PGPE(n_params=4, seed=3, fitness_shaping="centered-ranks", optimizer="adam")
    b = PGPE(n_params=4, seed=3, fitness_shaping="centered-ranks", optimizer="adam")
    for _ in range(20):
        ta, tb = a.ask(), b.ask()
        assert np.array_equal(ta, tb)
        r = -np.sum((ta - 1.0) ** 2, axis=1)
        a.tell(r)
        b.tell(np.exp(r / 10.0) * 1e3 - 7.0)  # strictly increasing in r
    assert np.array_equal(a.mu, b.mu) and np.array_equal(a.sigma, b.sigma)


def test_equal_rewards_give_no_step_under_centered_ranks():
    opt = PGPE(n_params=3, seed=1, fitness_shaping="centered-ranks")
    opt.ask()
    opt.tell(np.zeros(4))  # e.g. a cart-pole that never swings up
    assert np.array_equal(opt.mu, np.zeros(3)) and np.array_equal(opt.sigma, np.full(3, 2.0))


def test_adam_first_step_is_alpha_times_sign():
    # t = 1: m_hat = g, v_hat = g^2, so the step is alpha g / (|g| + eps)
    opt = PGPE(mu_init=[0.0, 0.0, 0.0], sigma_init=1.0, alpha=0.3, rollouts=1, seed=2,
               optimizer="adam")  # fmt: skip
    theta = opt.ask()
    eps = theta[0]
    opt.tell([2.0, 1.0])  # m = 2, first b = 1.5: c_mu = 1/(4 - 3) = 1, g = eps
    np.testing.assert_allclose(opt.mu, 0.3 * eps / (np.abs(eps) + 1e-8), rtol=1e-14)


def test_clipup_speed_grows_with_momentum_and_is_clipped():
    opt = PGPE(n_params=2, sigma_init=1.0, alpha=0.1, seed=0, optimizer="clipup", max_speed=0.25)
    # first step: v = alpha g/|g|, length alpha
    opt.ask()
    opt.tell([1.0, 0.0, 0.5, 0.2])
    assert np.linalg.norm(opt.mu) == pytest.approx(0.1, rel=1e-14)
    speeds = []
    for _ in range(30):  # a linear reward: the gradient keeps its direction on average
        mu, thetas = opt.mu, opt.ask()
        opt.tell(thetas @ np.array([1.0, 2.0]))
        speeds.append(np.linalg.norm(opt.mu - mu))
    assert max(speeds) == pytest.approx(0.25, rel=1e-12)  # reached and clipped
    assert all(s <= 0.25 * (1 + 1e-12) for s in speeds)


def test_sigma_max_change_bounds_the_relative_step():
    opt = PGPE(n_params=5, sigma_init=1.0, alpha_sigma=5.0, seed=0, sigma_max_change=0.1)
    for _ in range(10):
        s, thetas = opt.sigma, opt.ask()
        opt.tell(-np.sum(thetas**2, axis=1))
        ratio = opt.sigma / s
        assert ((ratio >= 0.9 - 1e-15) & (ratio <= 1.1 + 1e-15)).all()
    assert (np.abs(ratio - 1) > 0.0999).any()  # the bound was active


def test_variant_path_equals_paper_kernel_bit_for_bit():
    """The split kernels the variants use compute the paper's step exactly."""
    a = PGPE(mu_init=[0.3, -2.0, 1.0, 4.0], seed=8, rollouts=3)
    b = PGPE(mu_init=[0.3, -2.0, 1.0, 4.0], seed=8, rollouts=3, sigma_max_change=1e300)
    for _ in range(200):
        ta, tb = a.ask(), b.ask()
        assert np.array_equal(ta, tb)
        r = -np.sum((ta - 1.0) ** 2 * [1, 10, 100, 1000], axis=1)
        a.tell(r)
        b.tell(r)
    assert np.array_equal(a.mu, b.mu) and np.array_equal(a.sigma, b.sigma)
    assert (a.m, a.b) == (b.m, b.b)


def test_state_of_older_pgpe_without_variant_params_still_loads():
    opt = PGPE(n_params=3, seed=0)
    opt.ask()
    opt.tell([1.0, 0.0, 2.0, 0.5])
    state = opt.state_dict()
    for k in ("optimizer", "fitness_shaping", "max_speed", "momentum", "adam_beta1",
              "adam_beta2", "adam_eps", "sigma_max_change"):  # fmt: skip
        del state["params"][k]
    resumed = PGPE(n_params=3)
    resumed.load_state_dict(state)
    assert np.array_equal(resumed.ask(), opt.ask())
    with pytest.raises(ValueError, match="optimizer"):
        PGPE(n_params=3, optimizer="adam").load_state_dict(state)


def test_optimizer_state_is_in_the_state_dict():
    opt = PGPE(n_params=2, seed=0, optimizer="adam")
    opt.ask()
    opt.tell([1.0, 0.0, 2.0, 0.5])
    st = opt.state_dict()["state"]
    assert set(st) == {"mu", "sigma", "m", "b", "eps", "adam_m", "adam_v"}
    assert (st["adam_v"] > 0).all()
    clip = PGPE(n_params=2, seed=0, optimizer="clipup")
    assert "velocity" in clip.state_dict()["state"]
    assert "velocity" not in PGPE(n_params=2).state_dict()["state"]


@pytest.mark.parametrize(
    "kwargs, exc, word",
    [
        ({"optimizer": "rmsprop"}, ValueError, "optimizer"),
        ({"fitness_shaping": "ranks"}, ValueError, "fitness_shaping"),
        ({"max_speed": 0.2}, ValueError, "clipup"),
        ({"optimizer": "clipup", "max_speed": 0.0}, ValueError, "max_speed"),
        ({"momentum": 1.0}, ValueError, "momentum"),
        ({"adam_beta1": -0.1}, ValueError, "adam_beta1"),
        ({"adam_beta2": 1.0}, ValueError, "adam_beta2"),
        ({"adam_eps": 0.0}, ValueError, "adam_eps"),
        ({"sigma_max_change": 0.0}, ValueError, "sigma_max_change"),
        ({"sigma_max_change": "a"}, TypeError, "sigma_max_change"),
    ],
)
def test_variant_parameter_validation(kwargs, exc, word):
    with pytest.raises(exc, match=word):
        PGPE(n_params=2, **kwargs)


def test_n_pairs_is_rollouts():
    assert PGPE(n_params=2, rollouts=5).n_pairs == 5 == PGPE(n_params=2, rollouts=5).population // 2
