r"""Any Gymnasium environment as an infomotiv task (``tasks.get("gym:Pendulum-v1")``).

The task owns a parametric policy whose flat parameter vector ``theta`` is what
a learner (PGPE, CMA-ES, random search) proposes; an episode is one rollout
from ``env.reset(seed=seed)`` for at most ``horizon`` steps, R_ex is the sum
of the environment's rewards and the sensors are the observations
s_0, ..., s_{T-1} the policy acted on, so the paper's IRFs (PI and entropy of the sensor stream) and
every sweep, result table and plot work on it.

Policies, for an observation o (d values) and an action space of m dimensions
(continuous, Box) or m actions (Discrete):

* ``"linear"``: y = W o + b (W m x d, b m);
* ``"tanh-mlp"``: y = W_2 tanh(W_1 o + b_1) + b_2 with ``hidden`` units;

then a continuous action is ``clip(y, low, high)`` (linear) or
``low + (tanh(y) + 1) (high - low) / 2`` (tanh-mlp), a discrete action
``argmax y``. ``theta`` packs W (row-major) then b, layer by layer.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._validation import check_choice, check_int, check_real
from .base import Episode, Task

__all__ = ["GymTask", "POLICIES", "box_bounds"]

POLICIES = ("linear", "tanh-mlp")


def _gymnasium():
    try:
        import gymnasium
    except ImportError as exc:
        raise ImportError("gym: tasks need gymnasium: pip install 'infomotiv[gym]'") from exc
    return gymnasium


def box_bounds(space: Any, idx: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """(lo, hi) rows of a Box space's entries ``idx`` (flattened), and those of
    them whose bounds are not finite (the caller says what to do instead)."""
    r = np.stack([space.low.ravel(), space.high.ravel()], axis=1).astype(np.float64)[idx]
    bad = [int(i) for i, row in zip(idx, r, strict=True) if not np.isfinite(row).all()]
    return r, bad


class GymTask(Task):
    """A registered Gymnasium environment with a linear or tanh-MLP policy.

    Parameters
    ----------
    env_id : str
        A registered Gymnasium id (``"Pendulum-v1"``, ``"CartPole-v1"``,
        ``"Swimmer-v5"``, ...); ``tasks.get("gym:<id>")`` fills it in.
    policy : {"linear", "tanh-mlp"}, default "linear"
    hidden : int, default 8
        Hidden units of the tanh-MLP.
    horizon : int, optional
        Most steps per episode (default: the environment's
        ``max_episode_steps``, else 1000).
    observation_indices : sequence of int, optional
        The observation entries recorded as the sensors the IRF sees (default
        all; the policy always sees the whole observation); each needs a finite
        range (the observation space's bounds or ``sensor_ranges``).
    sensor_ranges : sequence of (lo, hi), optional
        One range per sensor, replacing the space's bounds (needed for
        unbounded entries).
    reward_scale : float, optional
        T * max_t r_ex(t) for the paper's beta = gamma * scale (default: the
        horizon, i.e. per-step rewards of at most 1 as in CartPole-v1).
    env_kwargs : dict, optional
        Keyword arguments of ``gymnasium.make``.
    """

    name = "gym"
    #: the registry maps "gym:<id>" to GymTask(env_id="<id>")
    registry_namespace = "env_id"
    paper_batches = None
    #: an environment may terminate an episode before the horizon
    fixed_horizon = False
    irf_estimator = ("binned", {"bins": 5})
    paper_pgpe = {"alpha": 0.1, "sigma_init": 1.0, "m_init": -math.inf, "rollouts": 2}

    def __init__(
        self,
        env_id: str = "Pendulum-v1",
        policy: str = "linear",
        hidden: int = 8,
        horizon: int | None = None,
        observation_indices: Sequence[int] | None = None,
        sensor_ranges: Sequence[Sequence[float]] | None = None,
        reward_scale: float | None = None,
        env_kwargs: dict[str, Any] | None = None,
    ) -> None:
        gymnasium = _gymnasium()
        if not isinstance(env_id, str) or not env_id:
            raise TypeError(f"env_id must be a Gymnasium id (str), got {env_id!r}")
        self.env_id = env_id
        self.policy = check_choice(policy, "policy", POLICIES)
        self.hidden = check_int(hidden, "hidden", minimum=1)
        self.env_kwargs = dict(env_kwargs or {})
        try:
            env = gymnasium.make(env_id, **self.env_kwargs)
        except gymnasium.error.Error as exc:
            raise ValueError(f"gym task {env_id!r}: {exc}") from exc
        self._env = env
        obs_space, act_space = env.observation_space, env.action_space
        if not isinstance(obs_space, gymnasium.spaces.Box) or len(obs_space.shape) != 1:
            raise ValueError(
                f"gym task {env_id!r}: needs a flat Box observation space, got {obs_space}"
            )
        self._d = int(obs_space.shape[0])
        if isinstance(act_space, gymnasium.spaces.Discrete):
            self._discrete, self._m = True, int(act_space.n)
            self._start = int(act_space.start)
        elif isinstance(act_space, gymnasium.spaces.Box) and len(act_space.shape) == 1:
            self._discrete, self._m = False, int(act_space.shape[0])
            self._low = act_space.low.astype(np.float64)
            self._high = act_space.high.astype(np.float64)
        else:
            raise ValueError(
                f"gym task {env_id!r}: needs a Discrete or flat Box action space, got {act_space}"
            )
        steps = getattr(env.spec, "max_episode_steps", None) or 1000
        self.horizon = check_int(steps if horizon is None else horizon, "horizon", minimum=1)
        self.observation_indices = (
            None if observation_indices is None else [int(i) for i in observation_indices]
        )
        idx = (
            np.arange(self._d)
            if observation_indices is None
            else np.array(self.observation_indices, dtype=np.int64)
        )
        if idx.size == 0 or ((idx < 0) | (idx >= self._d)).any():
            raise ValueError(
                f"observation_indices must be non-empty entries of 0..{self._d - 1}, "
                f"got {observation_indices!r}"
            )
        self._idx = idx
        self.sensor_ranges = self._ranges(obs_space, sensor_ranges)
        self.reward_scale = (
            float(self.horizon)
            if reward_scale is None
            else check_real(reward_scale, "reward_scale", minimum=0.0, strict_min=True)
        )
        self.sensor_names = tuple(f"obs_{i}" for i in self._idx)
        h, d, m = self.hidden, self._d, self._m
        self.n_params = (h * d + h + m * h + m) if policy == "tanh-mlp" else (m * d + m)

    def _ranges(self, space: Any, given: Any) -> np.ndarray:
        idx = self._idx
        if given is not None:
            r = np.asarray(given, dtype=np.float64)
            ok = r.shape == (idx.size, 2) and np.isfinite(r).all() and (r[:, 0] < r[:, 1]).all()
            if not ok:
                raise ValueError(
                    f"sensor_ranges must be {idx.size} finite pairs (lo, hi) with lo < hi, "
                    f"one per sensor, got {given!r}"
                )
            self._given_ranges = [list(map(float, p)) for p in r]
            return r
        self._given_ranges = None
        r, bad = box_bounds(space, idx)
        if bad:
            raise ValueError(
                f"gym task {self.env_id!r}: observation entries {bad} are unbounded; give "
                "sensor_ranges or observation_indices of bounded entries"
            )
        return r

    def get_params(self) -> dict[str, Any]:
        params = super().get_params()
        params["sensor_ranges"] = self._given_ranges  # as given (None: the space's bounds)
        return params

    # -- the policy ---------------------------------------------------------------
    def _act(self, theta: np.ndarray, obs: np.ndarray) -> Any:
        d, m = self._d, self._m
        if self.policy == "linear":
            y = theta[: m * d].reshape(m, d) @ obs + theta[m * d :]
        else:
            h = self.hidden
            w1 = theta[: h * d].reshape(h, d)
            b1 = theta[h * d : h * d + h]
            w2 = theta[h * d + h : h * d + h + m * h].reshape(m, h)
            b2 = theta[h * d + h + m * h :]
            y = w2 @ np.tanh(w1 @ obs + b1) + b2
        if self._discrete:
            return int(np.argmax(y)) + self._start
        if self.policy == "linear":
            return np.clip(y, self._low, self._high).astype(np.float32)
        return (self._low + (np.tanh(y) + 1.0) * 0.5 * (self._high - self._low)).astype(np.float32)

    def evaluate(self, theta: Any, seed: int = 0) -> Episode:
        """One rollout from ``reset(seed=seed)``: R_ex = sum of rewards, sensors =
        the chosen entries of the observations s_0..s_{T-1} the policy acted on
        (one row per step; fewer than ``horizon`` if the environment ended it)."""
        th = self.check_theta(theta)
        env = self._env
        obs, _ = env.reset(seed=int(seed))
        trace = []
        total = 0.0
        terminated = truncated = False
        for _ in range(self.horizon):
            o = np.asarray(obs, dtype=np.float64)
            trace.append(o)
            obs, r, terminated, truncated, _ = env.step(self._act(th, o))
            total += float(r)
            if terminated or truncated:
                break
        info = {"steps": len(trace), "terminated": bool(terminated)}
        return Episode(r_ex=total, sensors=np.array(trace)[:, self._idx], info=info)

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state.pop("_env", None)  # environments need not pickle: made anew in a worker
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._env = _gymnasium().make(self.env_id, **self.env_kwargs)
