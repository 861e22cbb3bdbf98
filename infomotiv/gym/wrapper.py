r"""The paper's intrinsic rewards for any Gymnasium environment.

:class:`IntrinsicReward` adds an intrinsic reward function (IRF) of the
observation stream to the environment's reward, combined by any of
:mod:`infomotiv.combiners` with weight ``gamma``:

* ``mode="episode"``, the paper's scheme (Zahedi, Martius & Ay 2013, Eq. (beta)):
  R_in is the binned PI I(S_t; S_{t+1}) (or entropy H(S_t)) of the episode's
  whole sensor trace, normalised by log|S| to [0, 1], and the episode's return
  becomes ``combiner(R_ex, R_in)``, e.g. R_ex + beta R_in with
  beta = gamma * scale, paid at the episode's last step.
* ``mode="step"``: a dense reward, the local PI (or local entropy) of the
  newest observation pair against a sliding window of the stream
  (:class:`~infomotiv.estimators.OnlineBinned`), combined with each step's
  reward: r_t = r_ex,t + beta i(s_{t-1}; s_t) for the linear combiner.

``info`` carries ``r_ex``, ``r_in`` and ``beta`` (the combiner's weight) at every
step. The estimator state starts anew with each episode (``reset_on_episode``).
For vector environments wrap each sub-environment (one estimator state each)::

    envs = gymnasium.vector.SyncVectorEnv(
        [lambda: IntrinsicReward(gymnasium.make("Pendulum-v1")) for _ in range(4)])
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium
import numpy as np

from .. import combiners as combiners_mod
from .. import estimators as estimators_mod
from .._validation import check_choice, check_real
from ..estimators.online import OnlineBinned
from ..tasks.gymnasium_env import box_bounds

__all__ = ["IntrinsicReward", "IRFS", "MODES"]

IRFS = ("pi", "entropy")
MODES = ("step", "episode")


def _sensor_range(space: gymnasium.Space, idx: np.ndarray | None) -> list[tuple[float, float]]:
    """(lo, hi) of each observed sensor from a Box or Discrete space; finite only."""
    if isinstance(space, gymnasium.spaces.Discrete):
        return [(space.start - 0.5, space.start + space.n - 0.5)]
    if not isinstance(space, gymnasium.spaces.Box):
        raise TypeError(
            f"IntrinsicReward needs a Box or Discrete observation space to bin, got {space}; "
            "give observation_indices as a function of the observation and range="
        )
    r, bad = box_bounds(space, np.arange(space.low.size) if idx is None else idx)
    if bad:
        raise ValueError(
            f"observation index(es) {bad} have an unbounded range in {space}: give "
            "range=(lo, hi) (or one pair per sensor), or choose bounded observation_indices"
        )
    return [(float(lo), float(hi)) for lo, hi in r]


class IntrinsicReward(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """A Gymnasium wrapper adding an information-theoretic intrinsic reward.

    Parameters
    ----------
    env : gymnasium.Env
        The environment; its observations are the sensors.
    irf : {"pi", "entropy"}, default "pi"
        The one-step predictive information I(S_t; S_{t+1}) or the entropy H(S_t).
    gamma : float, default 0.01
        The combiner's weight factor.
    combiner : str, default "linear"
        A registered combiner (``linear``, ``decaying``, ``multiplicative``,
        ``exponential``, a plugin's); its ``batch`` is the episode index, so a
        decaying factor decays over episodes.
    mode : {"step", "episode"}, default "step"
        Dense per-step local values, or the paper's per-episode R_in paid at the
        episode's last step.
    estimator : optional
        Step mode: an :class:`~infomotiv.estimators.OnlineBinned` to use (its
        ``measure`` must match ``irf``); episode mode: any infomotiv estimator
        (default: binned with ``normalise=True``, so R_in is in [0, 1]).
    observation_indices : sequence of int or callable, optional
        The observation entries the IRF sees (default: all), or a function
        mapping an observation to its sensor vector (then give ``range``).
    window : int, default 1000
        Step mode: samples in the sliding window (``half_life`` instead decays).
    bins : int or sequence of int, default 10
        Bins per sensor.
    range : (lo, hi) or sequence of them, optional
        Sensor ranges; default: the observation space's bounds (must be finite).
    scale : float, default 1.0
        The linear combiners' beta = gamma * scale; the paper's normalisation is
        scale = T * max_t r_ex(t) (e.g. 500 for CartPole-v1).
    combiner_params : dict, optional
        Further parameters of the combiner (e.g. ``{"zero_at": 100}``).
    reset_on_episode : bool, default True
        Empty the estimator's window at every ``reset``.
    half_life : float, optional
        Step mode: decaying counts instead of a window.
    """

    def __init__(
        self,
        env: gymnasium.Env,
        irf: str = "pi",
        gamma: float = 0.01,
        combiner: str = "linear",
        mode: str = "step",
        estimator: Any = None,
        observation_indices: Sequence[int] | Callable[[Any], Any] | None = None,
        window: int | None = 1000,
        bins: int | Sequence[int] = 10,
        range: Any = None,  # noqa: A002
        scale: float = 1.0,
        combiner_params: dict[str, Any] | None = None,
        reset_on_episode: bool = True,
        half_life: float | None = None,
    ) -> None:
        # recorded so that gymnasium can re-create the wrapped env from its spec
        gymnasium.utils.RecordConstructorArgs.__init__(
            self, irf=irf, gamma=gamma, combiner=combiner, mode=mode, estimator=estimator,
            observation_indices=observation_indices, window=window, bins=bins, range=range,
            scale=scale, combiner_params=combiner_params, reset_on_episode=reset_on_episode,
            half_life=half_life,
        )  # fmt: skip
        gymnasium.Wrapper.__init__(self, env)
        self.irf = check_choice(irf, "irf", IRFS)
        self.mode = check_choice(mode, "mode", MODES)
        self.gamma = check_real(gamma, "gamma")
        self.scale = check_real(scale, "scale", minimum=0.0, strict_min=True)
        self.reset_on_episode = bool(reset_on_episode)
        self._select = self._selector(observation_indices)
        if range is None:
            if callable(observation_indices):
                raise ValueError("observation_indices is a function: give range= for its sensors")
            idx = None if observation_indices is None else np.asarray(observation_indices)
            range = _sensor_range(env.observation_space, idx)  # noqa: A001
        params = dict(combiner_params or {})
        params.setdefault("gamma", self.gamma)
        if combiner in ("linear", "decaying"):
            params.setdefault("scale", self.scale)
        self.combiner = combiners_mod.get(combiner, **params)
        if self.mode == "step":
            if estimator is None:
                if half_life is not None:
                    window = None
                estimator = OnlineBinned(
                    "pi" if irf == "pi" else "entropy", window=window, half_life=half_life,
                    bins=bins, range=range,
                )  # fmt: skip
            elif not isinstance(estimator, OnlineBinned):
                raise TypeError(
                    "mode='step' needs an OnlineBinned estimator (a streaming one), got "
                    f"{type(estimator).__name__}"
                )
            elif estimator.measure != irf:
                raise ValueError(f"the estimator measures {estimator.measure!r}, irf is {irf!r}")
        elif estimator is None:
            estimator = estimators_mod.get("binned", bins=bins, range=range, normalise=True)
        self.estimator = estimator
        self._episode = -1
        self._trace: list[np.ndarray] = []
        self._r_ex_total = 0.0

    @staticmethod
    def _selector(indices: Any) -> Callable[[Any], np.ndarray]:
        if indices is None:
            return lambda obs: np.asarray(obs, dtype=np.float64).ravel()
        if callable(indices):
            return lambda obs: np.asarray(indices(obs), dtype=np.float64).ravel()
        idx = np.asarray(indices)
        if idx.ndim != 1 or idx.size == 0 or idx.dtype.kind not in "iu":
            raise ValueError(
                f"observation_indices must be a non-empty list of ints, got {indices!r}"
            )
        return lambda obs: np.asarray(obs, dtype=np.float64).ravel()[idx]

    # -- the gymnasium API ---------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._episode += 1
        sensors = self._select(obs)
        if self.mode == "step":
            if self.reset_on_episode:
                self.estimator.reset()
            self.estimator.update(sensors if sensors.size > 1 else float(sensors[0]))
        self._trace = [sensors]
        self._r_ex_total = 0.0
        info = dict(info)
        info.update(r_ex=0.0, r_in=0.0, beta=self.combiner.weight(batch=self._episode))
        return obs, info

    def step(self, action: Any):
        if self._episode < 0:
            raise RuntimeError("IntrinsicReward: call reset() before step()")
        obs, r_ex, terminated, truncated, info = self.env.step(action)
        r_ex = float(r_ex)
        sensors = self._select(obs)
        batch = self._episode
        beta = self.combiner.weight(batch=batch)
        if self.mode == "step":
            r_in = self.estimator.update(sensors if sensors.size > 1 else float(sensors[0]))
            if math.isnan(r_in):
                r_in = 0.0  # no pair yet (reset_on_episode=False keeps them)
            reward = float(self.combiner(r_ex, r_in, batch=batch))
        else:
            self._trace.append(sensors)
            self._r_ex_total += r_ex
            r_in = 0.0
            reward = r_ex
            if terminated or truncated:
                r_in = self._episode_r_in()
                total = float(self.combiner(self._r_ex_total, r_in, batch=batch))
                reward = r_ex + (total - self._r_ex_total)
        info = dict(info)
        info.update(r_ex=r_ex, r_in=r_in, beta=beta)
        return obs, reward, terminated, truncated, info

    def _episode_r_in(self) -> float:
        trace = np.asarray(self._trace)
        if self.irf == "pi":
            if trace.shape[0] < 3:
                return 0.0  # one pair carries no estimate
            return float(self.estimator.predictive_information(trace))
        if trace.shape[0] < 2:
            return 0.0
        return float(self.estimator.entropy(trace))
