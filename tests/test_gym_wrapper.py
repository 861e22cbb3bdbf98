"""infomotiv.gym.IntrinsicReward on Gymnasium's own environments: the rewards it pays
against the batch binned estimator on the recorded observations."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from infomotiv.estimators import BinnedEstimator, OnlineBinned  # noqa: E402
from infomotiv.estimators.base import UndersamplingWarning  # noqa: E402
from infomotiv.gym import IntrinsicReward  # noqa: E402

PENDULUM_RANGE = [(-1.0, 1.0), (-1.0, 1.0), (-8.0, 8.0)]


def _rollout(env, seed, steps, actions_seed=0):
    """Observations, wrapped rewards and infos of one episode with seeded random actions."""
    obs, info = env.reset(seed=seed)
    env.action_space.seed(actions_seed)
    trace, rewards, infos = [np.asarray(obs, float)], [], [info]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        trace.append(np.asarray(obs, float))
        rewards.append(r)
        infos.append(info)
        if term or trunc:
            break
    return np.array(trace), np.array(rewards), infos


@pytest.mark.parametrize("mode", ["step", "episode"])
def test_passes_gymnasium_env_checker(mode):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(IntrinsicReward(gym.make("Pendulum-v1"), mode=mode), skip_render_check=True)
        check_env(
            IntrinsicReward(gym.make("CartPole-v1"), mode=mode, observation_indices=[0, 2]),
            skip_render_check=True,
        )


def test_step_mode_pays_r_ex_plus_beta_local_pi_of_the_window():
    W, gamma, scale = 50, 0.2, 3.0
    env = IntrinsicReward(gym.make("Pendulum-v1"), gamma=gamma, scale=scale, window=W, bins=4)
    trace, rewards, infos = _rollout(env, seed=3, steps=120)
    # the same actions on the bare environment give the extrinsic rewards
    _, r_bare, _ = _rollout(gym.make("Pendulum-v1"), seed=3, steps=120)
    batch = BinnedEstimator(bins=4, range=PENDULUM_RANGE)
    beta = gamma * scale
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndersamplingWarning)
        for t in range(1, len(trace)):
            info = infos[t]
            assert info["r_ex"] == r_bare[t - 1]
            assert info["beta"] == beta
            window = trace[max(0, t - W + 1) : t + 1]
            want = batch.local_predictive_information(window)[-1] if t >= 2 else 0.0
            assert abs(info["r_in"] - want) <= 1e-12, t
            assert rewards[t - 1] == info["r_ex"] + beta * info["r_in"]


@pytest.mark.parametrize("irf", ["pi", "entropy"])
def test_episode_mode_pays_the_papers_r_in_at_the_last_step(irf):
    gamma, scale = 0.01, 500.0
    env = IntrinsicReward(
        gym.make("CartPole-v1"), irf=irf, mode="episode", gamma=gamma, scale=scale,
        observation_indices=[0, 2], bins=5,
    )  # fmt: skip
    trace, rewards, infos = _rollout(env, seed=1, steps=600)
    assert len(rewards) >= 3
    est = BinnedEstimator(bins=5, range=[(-4.8, 4.8), (-0.41887903, 0.41887903)], normalise=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndersamplingWarning)
        sensors = trace[:, [0, 2]]
        r_in = est.predictive_information(sensors) if irf == "pi" else est.entropy(sensors)
    r_ex = np.array([i["r_ex"] for i in infos[1:]])
    np.testing.assert_array_equal(rewards[:-1], r_ex[:-1])  # nothing added before the end
    assert infos[-1]["r_in"] == pytest.approx(r_in, abs=1e-12)
    assert 0.0 <= r_in <= 1.0
    assert rewards.sum() == pytest.approx(r_ex.sum() + gamma * scale * r_in, abs=1e-9)


def test_episode_mode_with_the_multiplicative_combiner():
    env = IntrinsicReward(
        gym.make("CartPole-v1"), mode="episode", gamma=0.5, combiner="multiplicative",
        observation_indices=[0, 2], bins=5,
    )  # fmt: skip
    trace, rewards, infos = _rollout(env, seed=2, steps=600)
    r_ex = sum(i["r_ex"] for i in infos[1:])
    r_in = infos[-1]["r_in"]
    assert rewards.sum() == pytest.approx(r_ex * (1 + 0.5 * r_in), abs=1e-9)


def test_decaying_combiner_decays_over_episodes():
    env = IntrinsicReward(
        gym.make("Pendulum-v1"), gamma=0.1, combiner="decaying",
        combiner_params={"zero_at": 4}, bins=4,
    )  # fmt: skip
    betas = []
    for ep in range(5):
        _, _, infos = _rollout(env, seed=ep, steps=3)
        betas.append(infos[-1]["beta"])
    np.testing.assert_allclose(betas, [0.1 * max(0.0, 1 - n / 4) for n in range(5)])


def test_estimator_state_resets_with_the_episode():
    env = IntrinsicReward(gym.make("Pendulum-v1"), window=30, bins=4)
    _rollout(env, seed=0, steps=50)
    _, _, second = _rollout(env, seed=5, steps=40)
    _, _, fresh = _rollout(IntrinsicReward(gym.make("Pendulum-v1"), window=30, bins=4), 5, 40)
    assert [i["r_in"] for i in second] == [i["r_in"] for i in fresh]
    keep = IntrinsicReward(gym.make("Pendulum-v1"), window=30, bins=4, reset_on_episode=False)
    _rollout(keep, seed=0, steps=50)
    _, _, carried = _rollout(keep, seed=5, steps=40)
    assert [i["r_in"] for i in carried] != [i["r_in"] for i in fresh]


def test_vector_env_keeps_one_estimator_per_sub_environment():
    def make():
        return IntrinsicReward(gym.make("Pendulum-v1"), gamma=0.5, window=20, bins=4)

    envs = gym.vector.SyncVectorEnv([make for _ in range(3)])
    envs.reset(seed=[10, 11, 12])
    envs.action_space.seed(0)
    actions = [envs.action_space.sample() for _ in range(25)]
    vec_r = np.array([envs.step(a)[1] for a in actions])
    for k in range(3):
        single = make()
        single.reset(seed=10 + k)
        r = [single.step(a[k])[1] for a in actions]
        np.testing.assert_array_equal(vec_r[:, k], r)


def test_observation_function_and_a_given_online_estimator():
    est = OnlineBinned("entropy", window=20, bins=6, range=(0, 8))
    env = IntrinsicReward(
        gym.make("Pendulum-v1"), irf="entropy", estimator=est,
        observation_indices=lambda obs: abs(obs[2]), range=(0, 8),
    )  # fmt: skip
    trace, _, infos = _rollout(env, seed=0, steps=30)
    speeds = np.abs(trace[:, 2])
    t = len(trace) - 1
    want = BinnedEstimator(bins=6, range=(0, 8)).local_entropy(speeds[max(0, t - 19) :])[-1]
    assert infos[-1]["r_in"] == pytest.approx(want, abs=1e-12)


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        (dict(irf="te"), ValueError, "irf must be one of"),
        (dict(mode="batch"), ValueError, "mode must be one of"),
        (dict(observation_indices=[1]), None, None),
        (dict(estimator=BinnedEstimator()), TypeError, "needs an OnlineBinned"),
        (dict(observation_indices=lambda o: o[:1]), ValueError, "give range="),
        (dict(combiner="nope"), Exception, "nope"),
    ],
)
def test_bad_arguments_are_named(kwargs, error, match):
    if error is None:
        IntrinsicReward(gym.make("Pendulum-v1"), **kwargs)
        return
    with pytest.raises(error, match=match):
        IntrinsicReward(gym.make("Pendulum-v1"), **kwargs)


def test_unbounded_observations_need_a_range():
    with pytest.raises(ValueError, match=r"index\(es\) \[1, 3\] have an unbounded range"):
        IntrinsicReward(gym.make("CartPole-v1"))


def test_stable_baselines3_ppo_learns_with_the_wrapper():
    sb3 = pytest.importorskip("stable_baselines3")
    env = IntrinsicReward(gym.make("Pendulum-v1"), gamma=0.01, bins=4)
    model = sb3.PPO("MlpPolicy", env, n_steps=64, batch_size=32, seed=0, verbose=0)
    model.learn(total_timesteps=128)
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action)
