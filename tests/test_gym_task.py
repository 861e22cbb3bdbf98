"""Gymnasium environments as infomotiv tasks ("gym:<id>"): the conformance suite,
episodes against a rollout written here on the bare environment, and runs."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from infomotiv import experiments, tasks  # noqa: E402
from infomotiv.estimators.base import UndersamplingWarning  # noqa: E402
from infomotiv.testing import check_task  # noqa: E402


def _bare_return(env_id, theta, seed, policy, hidden=8, steps=None):
    """R_ex and observations of one episode, the policy written out by hand."""
    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    d = obs.shape[0]
    space = env.action_space
    discrete = isinstance(space, gym.spaces.Discrete)
    m = space.n if discrete else space.shape[0]
    total, trace = 0.0, []
    for _ in range(steps or env.spec.max_episode_steps):
        o = np.asarray(obs, float)
        trace.append(o)
        if policy == "linear":
            y = theta[: m * d].reshape(m, d) @ o + theta[m * d :]
        else:
            w1 = theta[: hidden * d].reshape(hidden, d)
            b1 = theta[hidden * d : hidden * d + hidden]
            rest = theta[hidden * d + hidden :]
            y = rest[: m * hidden].reshape(m, hidden) @ np.tanh(w1 @ o + b1) + rest[m * hidden :]
        if discrete:
            a = int(np.argmax(y))
        elif policy == "linear":
            a = np.clip(y, space.low, space.high).astype(np.float32)
        else:
            a = (space.low + (np.tanh(y) + 1) / 2 * (space.high - space.low)).astype(np.float32)
        obs, r, term, trunc, _ = env.step(a)
        total += float(r)
        if term or trunc:
            break
    return total, np.array(trace, dtype=float)


@pytest.mark.parametrize(
    "name, params",
    [
        ("gym:Pendulum-v1", dict(horizon=30)),
        ("gym:Pendulum-v1", dict(horizon=30, policy="tanh-mlp", hidden=3)),
        ("gym:CartPole-v1", dict(horizon=40, observation_indices=[0, 2])),
    ],
)
def test_conformance_suite(name, params):
    check_task(lambda: tasks.get(name, **params))


@pytest.mark.parametrize("policy", ["linear", "tanh-mlp"])
@pytest.mark.parametrize("env_id", ["Pendulum-v1", "CartPole-v1"])
def test_episode_equals_a_hand_written_rollout(env_id, policy):
    idx = [0, 2] if env_id == "CartPole-v1" else None
    task = tasks.get(f"gym:{env_id}", policy=policy, observation_indices=idx)
    theta = np.random.default_rng(1).normal(size=task.n_params)
    ep = task.evaluate(theta, seed=7)
    r, trace = _bare_return(env_id, theta, 7, policy)
    assert ep.r_ex == r
    np.testing.assert_array_equal(ep.sensors, trace if idx is None else trace[:, idx])


def test_parameter_counts():
    assert tasks.get("gym:Pendulum-v1").n_params == 1 * 3 + 1
    assert tasks.get("gym:Pendulum-v1", policy="tanh-mlp", hidden=5).n_params == 5 * 3 + 5 + 5 + 1
    assert tasks.get("gym:CartPole-v1", observation_indices=[0]).n_params == 2 * 4 + 2


def test_runs_are_seeded_and_bit_identical():
    kw = dict(task="gym:Pendulum-v1", irf="pi", gamma=0.01, batches=4, seed=3,
              task_params={"horizon": 40})  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndersamplingWarning)
        a, b = experiments.run(**kw), experiments.run(**kw)
        c = experiments.run(**{**kw, "seed": 4})
    for k in ("r_ex", "r_in", "reward", "mu", "sigma"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    assert not np.array_equal(a.r_ex, c.r_ex)
    assert a.config["task"] == "gym:Pendulum-v1"
    assert a.config["task_params"]["env_id"] == "Pendulum-v1"
    # the sweep's records name the task back: the same task is made from the config
    again = tasks.get(a.config["task"], **a.config["task_params"])
    assert again.get_params() == a.config["task_params"]


def test_errors_name_the_problem():
    with pytest.raises(ValueError, match=r"entries \[1, 3\] are unbounded"):
        tasks.get("gym:CartPole-v1")
    with pytest.raises(ValueError, match="NoSuchEnv"):
        tasks.get("gym:NoSuchEnv-v0")
    with pytest.raises(ValueError, match="policy must be one of"):
        tasks.get("gym:Pendulum-v1", policy="rnn")
    with pytest.raises(ValueError, match="sensor_ranges must be 2 finite pairs"):
        tasks.get("gym:CartPole-v1", observation_indices=[1, 3], sensor_ranges=[(-1, 1)])
    with pytest.raises(ValueError, match="observation_indices must be"):
        tasks.get("gym:Pendulum-v1", observation_indices=[5])
    with pytest.raises(tasks.UnknownNameError, match="unknown task 'gymx:Pendulum-v1'"):
        tasks.get("gymx:Pendulum-v1")


def test_plugins_list_the_adapter():
    assert "gym" in tasks.available()
    info = {p.name: p for p in tasks.registry.describe()}
    assert info["gym"].status == "ok"
