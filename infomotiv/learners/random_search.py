"""Baselines: basic random search (ARS V1 / V1-t) and pure random sampling.

Mania, Guy & Recht (2018), "Simple random search of static linear policies is
competitive for reinforcement learning", NeurIPS, Algorithm 1 (V1, V1-t).
Both learners evaluate as many policies per batch as :class:`~.pgpe.PGPE` with
the same ``rollouts``, so learning curves compare batch for batch.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import check_int, check_real
from ._kernels import ars_update, symmetric_pairs
from .base import Learner

__all__ = ["RandomSearch", "RandomSampling"]


class RandomSearch(Learner):
    r"""Augmented random search, versions V1 and V1-t (Mania, Guy & Recht 2018).

    Each batch draws ``rollouts`` directions :math:`\delta_k \sim \mathcal N(0, I)`
    and asks for :math:`\mu + \nu\delta_k` and :math:`\mu - \nu\delta_k`, in the
    row order (+1, -1, +2, -2, ...), where :math:`\nu` is ``sigma_init``. With
    the rewards :math:`r^{\pm}_k`, the ``top`` directions with the largest
    :math:`\max(r^+_k, r^-_k)` are kept (all of them when ``top`` is None: V1;
    fewer: V1-t) and

    .. math::
        \mu \leftarrow \mu + \frac{\alpha}{b\,\sigma_R}
            \sum_{k \in \mathrm{top}\,b} (r^+_k - r^-_k)\,\delta_k ,

    with :math:`\sigma_R` the standard deviation of the :math:`2b` rewards
    used (``scale_by_std=False`` drops it: basic random search, BRS). A zero
    :math:`\sigma_R` gives a zero step. The exploration std never changes;
    :attr:`sigma` reports :math:`\nu`.

    Parameters
    ----------
    n_params, mu_init : as for :class:`~infomotiv.learners.pgpe.PGPE`.
    sigma_init : float or array_like, default 2.0
        Exploration noise :math:`\nu` (the paper's :math:`\nu`; one value or one
        per parameter).
    alpha : float, default 0.1
        Step size :math:`\alpha`.
    rollouts : int, default 2
        Directions :math:`N` per batch; ``ask`` returns ``2 * rollouts`` rows.
    top : int, optional
        Number :math:`b \le N` of best directions used (V1-t); None means N.
    scale_by_std : bool, default True
        Divide the step by the std of the used rewards (V1) or not (BRS).
    seed : int, optional
        Seed of the numpy Generator.
    """

    name = "random-search"
    _state_keys = ("delta",)

    def __init__(
        self,
        n_params: int | None = None,
        mu_init: Any = None,
        sigma_init: Any = 2.0,
        alpha: float = 0.1,
        rollouts: int = 2,
        top: int | None = None,
        scale_by_std: bool = True,
        seed: int | None = None,
    ) -> None:
        mu, nu = self._init_search_space(n_params, mu_init, sigma_init)
        self.alpha = check_real(alpha, "alpha", minimum=0.0, strict_min=True)
        self.rollouts = check_int(rollouts, "rollouts", minimum=1)
        if top is not None:
            top = check_int(top, "top", minimum=1)
            if top > self.rollouts:
                raise ValueError(f"top must be <= rollouts={self.rollouts}, got {top}")
        self.top = top
        if not isinstance(scale_by_std, (bool, np.bool_)):
            raise TypeError(f"scale_by_std must be a bool, got {scale_by_std!r}")
        self.scale_by_std = bool(scale_by_std)
        self.seed = seed
        self._delta: np.ndarray | None = None
        self._setup(mu, nu, 2 * self.rollouts, seed)

    def _ask(self) -> np.ndarray:
        delta = self._rng.standard_normal((self.rollouts, self.n_params))
        self._delta = delta
        return symmetric_pairs(self._mu, delta * self._sigma)

    def _update(self, thetas: np.ndarray, rewards: np.ndarray) -> dict[str, Any]:
        assert self._delta is not None  # set by _ask, which tell() requires
        top = self.rollouts if self.top is None else self.top
        mu = ars_update(self._mu, self._delta, rewards, self.alpha, top, self.scale_by_std)
        return {"mu": mu}


class RandomSampling(Learner):
    r"""Pure random sampling around ``mu_init``, keeping the best: the floor to beat.

    Every batch asks for ``2 * rollouts`` independent draws
    :math:`\theta \sim \mathcal N(\mu_\mathrm{init}, \operatorname{diag}\sigma^2)`
    (always around ``mu_init``: nothing is learnt). :attr:`mu` is the best
    parameter vector told so far (``mu_init`` before that); ties keep the
    earlier one. :attr:`sigma` stays ``sigma_init``.

    Parameters
    ----------
    n_params, mu_init, sigma_init, rollouts, seed : as for
        :class:`~infomotiv.learners.pgpe.PGPE`.
    """

    name = "random-sampling"

    def __init__(
        self,
        n_params: int | None = None,
        mu_init: Any = None,
        sigma_init: Any = 2.0,
        rollouts: int = 2,
        seed: int | None = None,
    ) -> None:
        mu, sigma = self._init_search_space(n_params, mu_init, sigma_init)
        self.rollouts = check_int(rollouts, "rollouts", minimum=1)
        self.seed = seed
        self._centre = mu.copy()
        self._setup(mu, sigma, 2 * self.rollouts, seed)

    def _ask(self) -> np.ndarray:
        z = self._rng.standard_normal((self.population, self.n_params))
        return self._centre + z * self._sigma

    def _update(self, thetas: np.ndarray, rewards: np.ndarray) -> dict[str, Any]:
        i = int(np.argmax(rewards))
        if rewards[i] > self.best_reward:
            return {"mu": thetas[i].copy()}
        return {}
