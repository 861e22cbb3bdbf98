"""The task interface: a parametrised controller evaluated for one episode.

A task owns its environment *and* its controller: ``theta`` is the flat
parameter vector a learner proposes, ``evaluate`` runs one deterministic
episode with it and returns the extrinsic reward and the sensor stream the
intrinsic reward is computed on.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._params import ParamsMixin
from .._validation import check_vector

__all__ = ["Episode", "SimulationUnstableError", "Task"]


class SimulationUnstableError(RuntimeError):
    """The simulator flagged the episode as numerically unstable (never a reward).

    :func:`infomotiv.experiments.run` counts such an episode as a failed one
    where the task has a :attr:`Task.failure_r_ex`, and re-raises otherwise.
    """


@dataclass
class Episode:
    """Outcome of one episode.

    Attributes
    ----------
    r_ex : float
        Extrinsic reward R_ex of the episode (sum or final value, per task).
    sensors : ndarray, shape (T, d)
        Recorded sensor stream; ``Task.intrinsic_columns`` says which columns
        the intrinsic reward uses.
    info : dict
        Task-specific extras (e.g. final position), never needed by learners.
    """

    r_ex: float
    sensors: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)


class Task(ParamsMixin, abc.ABC):
    """Abstract base class of tasks.

    Subclasses set, in ``__init__`` (keyword parameters only, validated once):

    n_params : int
        Length of the controller parameter vector ``theta``.
    horizon : int
        Number of control steps T of an episode.
    reward_scale : float
        T * max_t R_ex(t), the scale of the paper's beta(gamma) = gamma * scale.
    sensor_names : tuple of str
        One name per column of ``Episode.sensors``.
    sensor_ranges : ndarray, shape (d, 2)
        Fixed (lo, hi) per sensor column, used for binning.
    intrinsic_columns : tuple of int
        Columns of ``sensors`` the intrinsic reward is computed on (default all).

    Class attributes with the paper's settings for the task, the defaults of
    :func:`infomotiv.experiments.run`:

    irf_estimator : (name, params)
        Estimator of the intrinsic reward (default binned, 30 bins per column).
    paper_pgpe : dict
        PGPE parameters (default: the cart-pole's alpha 0.1, sigma_init 5,
        m_init -inf, 2 rollouts).
    paper_batches : int or None
        Number of learning batches (default 10000); None where the paper ran
        no such set-up (then :func:`~infomotiv.experiments.run` needs ``batches``).
    thresholds : tuple of float
        R_ex levels whose first crossing measures learning speed (the
        defaults of :func:`infomotiv.experiments.cells`; default none).
    fixed_horizon : bool
        True (default): every episode lasts ``horizon`` steps, so ``sensors``
        has ``horizon`` rows; False: an episode may end earlier (at least one
        row).
    failure_r_ex : float or None
        R_ex of an episode whose simulation failed
        (:class:`SimulationUnstableError`) during learning: the ERF's minimum,
        "the robot got nowhere" (the hexapods: 0). None (default): such an
        episode stops the run.
    """

    irf_estimator: tuple[str, dict[str, Any]] = ("binned", {"bins": 30})
    paper_pgpe: dict[str, Any] = {
        "alpha": 0.1, "sigma_init": 5.0, "m_init": -float("inf"), "rollouts": 2
    }  # fmt: skip
    paper_batches: int | None = 10000
    thresholds: tuple[float, ...] = ()
    failure_r_ex: float | None = None
    fixed_horizon: bool = True

    name: str = ""
    n_params: int
    horizon: int
    reward_scale: float
    sensor_names: tuple[str, ...]
    sensor_ranges: np.ndarray

    @property
    def intrinsic_columns(self) -> tuple[int, ...]:
        return tuple(range(len(self.sensor_names)))

    def check_theta(self, theta: Any, name: str = "theta") -> np.ndarray:
        """``theta`` as a finite float64 vector of length ``n_params``; clear errors."""
        return check_vector(theta, name, self.n_params, what=f" for {self!r}")

    def check_thetas(self, thetas: Any) -> np.ndarray:
        """``thetas`` as a float64 (population, n_params) array."""
        arr = np.asarray(thetas)
        if arr.dtype.kind not in "biuf":
            raise TypeError(f"thetas must hold real numbers, got dtype {arr.dtype}")
        if arr.ndim != 2 or arr.shape[1] != self.n_params:
            raise ValueError(
                f"thetas must have shape (population, {self.n_params}), got {arr.shape}"
            )
        arr = np.ascontiguousarray(arr, dtype=np.float64)
        if not np.isfinite(arr).all():
            raise ValueError("thetas contains NaN or infinite values")
        return arr

    @abc.abstractmethod
    def evaluate(self, theta: Any, seed: int = 0) -> Episode:
        """Run one deterministic episode (given theta and seed)."""

    def evaluate_batch(self, thetas: Any, seeds: Sequence[int] | None = None) -> list[Episode]:
        """Evaluate a population; subclasses run it jitted or in parallel.

        Returns the same numbers as calling :meth:`evaluate` row by row.
        """
        arr = self.check_thetas(thetas)
        if seeds is None:
            seeds = [0] * arr.shape[0]
        if len(seeds) != arr.shape[0]:
            raise ValueError(f"seeds must have one entry per row of thetas ({arr.shape[0]})")
        return [self.evaluate(row, seed=int(s)) for row, s in zip(arr, seeds, strict=True)]
