"""PGPE, policy gradients with parameter-based exploration, as in the paper.

Zahedi, Martius & Ay (2013), section "Policy Gradients with Parameter-Based
Exploration (PGPE)", Eqs. (m), (mu) and (sigma); Sehnke et al. (2010),
"Parameter-exploring policy gradients", Neural Networks 23(4), with symmetric
sampling and reward normalisation by the maximal reward.

Beyond the paper (all off by default): centred-rank fitness shaping (Salimans
et al. 2017), the Adam (Kingma & Ba 2015) and ClipUp (Toklu et al. 2020)
optimisers for the mean, and a bound on sigma's relative change per batch, as
in pgpelib and EvoTorch's PGPE.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._validation import check_choice, check_int, check_real
from ._kernels import (
    SHAPING_CENTERED_RANKS,
    SHAPING_MAX_REWARD,
    adam_step,
    clipup_step,
    pgpe_coefficients,
    pgpe_sigma_step,
    pgpe_sums,
    pgpe_update,
    sgd_step,
    symmetric_pairs,
)
from .base import Learner

__all__ = ["PGPE", "OPTIMIZERS", "FITNESS_SHAPINGS"]

#: optimisers of the mean: "sgd" is the paper's plain step
OPTIMIZERS = ("sgd", "adam", "clipup")
#: reward shapings: None is the paper's max-reward normalisation
FITNESS_SHAPINGS = (None, "centered-ranks")


class PGPE(Learner):
    r"""Symmetric-sampling PGPE with max-reward normalisation (the paper's learner).

    Each batch draws ``rollouts`` perturbations
    :math:`\epsilon^k \sim \mathcal N(0, \operatorname{diag}\sigma^2)` and asks
    for the pairs :math:`\theta^{+,k} = \mu + \epsilon^k`,
    :math:`\theta^{-,k} = \mu - \epsilon^k`, in the row order
    (+1, -1, +2, -2, ...). With the pair rewards :math:`r^{+,k}, r^{-,k}` the
    tell does, in this order:

    1. :math:`m \leftarrow \max(m, \max_k r^{+,k}, \max_k r^{-,k})` (Eq. m);
    2. on the first batch only, :math:`b \leftarrow \operatorname{mean}_k
       (r^{+,k} + r^{-,k})/2`;
    3. with this :math:`m` and :math:`b`, each step the mean over the pairs:

       .. math::
          \Delta\mu_i = \operatorname{mean}_k
              \frac{\alpha\,\epsilon^k_i (r^{+,k} - r^{-,k})}{2m - r^{+,k} - r^{-,k}},
          \qquad
          \Delta\sigma_i = \operatorname{mean}_k \frac{\alpha_\sigma}{m - b}
              \left(\frac{r^{+,k} + r^{-,k}}{2} - b\right)
              \frac{(\epsilon^k_i)^2 - \sigma_i^2}{\sigma_i},

       then :math:`\mu \leftarrow \mu + \Delta\mu`,
       :math:`\sigma \leftarrow \max(\sigma + \Delta\sigma, \sigma_\mathrm{floor})`;
    4. :math:`b \leftarrow (1 - \delta) b + \delta \operatorname{mean}_k
       (r^{+,k} + r^{-,k})/2`.

    The :math:`\sigma` step uses the *mean* reward of the pair,
    :math:`(r^+ + r^-)/2`, as Sehnke et al. (2010) do; the paper's Eq. (sigma)
    prints :math:`(r^+ - r^-)/2`, which would make the step blind to the
    pair's overall quality and is taken to be a misprint.

    A zero denominator (:math:`2m - r^+ - r^- = 0`, i.e. both rewards equal
    :math:`m`, or :math:`m - b = 0`) gives a zero step for that term instead of
    NaN/inf. :math:`2m - r^+ - r^-` is evaluated as
    :math:`(m - r^+) + (m - r^-)`, a sum of non-negative terms (no
    cancellation, no overflow of :math:`2m`).

    **Variants** (off by default; the defaults are the paper's form above, bit
    for bit). Write :math:`g_\mu = \operatorname{mean}_k c^\mu_k \epsilon^k`
    and :math:`g_\sigma = \operatorname{mean}_k c^\sigma_k
    ((\epsilon^k)^2 - \sigma^2)/\sigma`, so that the paper's step is
    :math:`\mu \leftarrow \mu + \alpha g_\mu`,
    :math:`\sigma \leftarrow \sigma + \alpha_\sigma g_\sigma` with
    :math:`c^\mu_k = (r^{+,k} - r^{-,k}) / (2m - r^{+,k} - r^{-,k})` and
    :math:`c^\sigma_k = ((r^{+,k} + r^{-,k})/2 - b)/(m - b)`.

    * ``fitness_shaping="centered-ranks"`` (Salimans et al. 2017): the
      :math:`2K` rewards are replaced by their centred ranks
      :math:`u = \mathrm{rank}/(2K - 1) - 1/2` (lowest 0; ties share their
      mean rank) and :math:`c^\mu_k = (u^{+,k} - u^{-,k})/2`,
      :math:`c^\sigma_k = (u^{+,k} + u^{-,k})/2` (EvoTorch's symmetric PGPE;
      the ranks have mean 0, so no baseline).
    * ``optimizer="adam"`` (Kingma & Ba 2015, Algorithm 1, ascending
      :math:`g_\mu` with step size ``alpha``, ``adam_beta1``, ``adam_beta2``,
      ``adam_eps``; step count t = batch + 1); ``optimizer="clipup"`` (Toklu
      et al. 2020): :math:`v \leftarrow \mathrm{clip}_{v_\max}(\text{momentum}\,
      v + \alpha g_\mu / \lVert g_\mu \rVert)`, :math:`\mu \leftarrow \mu + v`,
      with :math:`v_\max` = ``max_speed`` (default ``2 alpha``, the paper's
      rule alpha = max_speed / 2). The optimiser moves only the mean; sigma
      keeps its plain step, as in pgpelib and EvoTorch.
    * ``sigma_max_change`` = c keeps each new :math:`\sigma_i` within
      :math:`[(1 - c)\sigma_i, (1 + c)\sigma_i]` before the floor (pgpelib's
      and EvoTorch's ``stdev_max_change``, 0.2 there).

    Parameters
    ----------
    n_params : int, optional
        Number of policy parameters; needed unless ``mu_init`` is given.
    mu_init : array_like, shape (n_params,), optional
        Initial mean; zeros by default (as in the paper).
    sigma_init : float or array_like, default 2.0
        Initial standard deviation, one value or one per parameter (the paper
        uses 2 for the hexapods and 5 for the cart-pole).
    alpha : float, default 0.1
        Learning rate of :math:`\mu` (the paper's best cart-pole value).
    alpha_sigma : float, optional
        Learning rate of :math:`\sigma`; ``alpha`` by default (the self-rescue
        experiment uses 0.05).
    m_init : float, default -inf
        Initial maximal reward; -inf is overwritten by the first batch (the
        paper's best choice).
    delta : float, default 0.1
        Baseline adaptation rate (the recommended value).
    rollouts : int, default 2
        Symmetric pairs per batch (the population size is ``2 * rollouts``,
        also readable as :attr:`n_pairs`); ``ask`` returns ``2 * rollouts`` rows.
    sigma_floor : float, default 1e-8
        Lower bound kept on every :math:`\sigma_i`.
    optimizer : {"sgd", "adam", "clipup"}, default "sgd"
        Optimiser of the mean ("sgd": the paper's step).
    fitness_shaping : {None, "centered-ranks"}, default None
        None: the paper's max-reward normalisation.
    max_speed : float, optional
        ClipUp's maximal speed (default ``2 * alpha``); only with "clipup".
    momentum : float, default 0.9
        ClipUp's momentum, in [0, 1).
    adam_beta1, adam_beta2, adam_eps : float, default 0.9, 0.999, 1e-8
        Adam's decay rates (in [0, 1)) and denominator offset (> 0).
    sigma_max_change : float, optional
        Bound on the relative change of each sigma_i per batch (> 0); None: none.
    seed : int, optional
        Seed of the numpy Generator (None: fresh entropy).
    """

    name = "pgpe"
    _state_keys = ("m", "b", "eps")

    def __init__(
        self,
        n_params: int | None = None,
        mu_init: Any = None,
        sigma_init: Any = 2.0,
        alpha: float = 0.1,
        alpha_sigma: float | None = None,
        m_init: float = -math.inf,
        delta: float = 0.1,
        rollouts: int = 2,
        sigma_floor: float = 1e-8,
        optimizer: str = "sgd",
        fitness_shaping: str | None = None,
        max_speed: float | None = None,
        momentum: float = 0.9,
        adam_beta1: float = 0.9,
        adam_beta2: float = 0.999,
        adam_eps: float = 1e-8,
        sigma_max_change: float | None = None,
        seed: int | None = None,
    ) -> None:
        mu, sigma = self._init_search_space(n_params, mu_init, sigma_init)
        self.alpha = check_real(alpha, "alpha", minimum=0.0, strict_min=True)
        self.alpha_sigma = (
            None if alpha_sigma is None else check_real(alpha_sigma, "alpha_sigma", minimum=0.0)
        )
        self.m_init = check_real(m_init, "m_init", allow_inf=True)
        if self.m_init == math.inf:
            raise ValueError("m_init must be < +inf (a finite value or -inf)")
        self.delta = check_real(delta, "delta", minimum=0.0, maximum=1.0)
        self.rollouts = check_int(rollouts, "rollouts", minimum=1)
        self.sigma_floor = check_real(sigma_floor, "sigma_floor", minimum=0.0, strict_min=True)
        if (sigma < self.sigma_floor).any():
            raise ValueError(f"sigma_init must be >= sigma_floor={self.sigma_floor}")
        self.optimizer = check_choice(optimizer, "optimizer", OPTIMIZERS)
        self.fitness_shaping = check_choice(fitness_shaping, "fitness_shaping", FITNESS_SHAPINGS)
        if max_speed is not None:
            if self.optimizer != "clipup":
                raise ValueError(
                    f"max_speed is ClipUp's; it needs optimizer='clipup', not {optimizer!r}"
                )
            max_speed = check_real(max_speed, "max_speed", minimum=0.0, strict_min=True)
        self.max_speed = max_speed
        self.momentum = _check_rate(momentum, "momentum")
        self.adam_beta1 = _check_rate(adam_beta1, "adam_beta1")
        self.adam_beta2 = _check_rate(adam_beta2, "adam_beta2")
        self.adam_eps = check_real(adam_eps, "adam_eps", minimum=0.0, strict_min=True)
        if sigma_max_change is not None:
            sigma_max_change = check_real(
                sigma_max_change, "sigma_max_change", minimum=0.0, strict_min=True
            )
        self.sigma_max_change = sigma_max_change
        self.seed = seed
        self._m = self.m_init
        self._b = 0.0  # set from the first batch (step 2) before it is used
        self._eps: np.ndarray | None = None
        n = len(mu)
        if self.optimizer == "adam":
            self._adam_m = np.zeros(n)
            self._adam_v = np.zeros(n)
        elif self.optimizer == "clipup":
            self._velocity = np.zeros(n)
        self._setup(mu, sigma, 2 * self.rollouts, seed)

    def _all_state_keys(self) -> tuple[str, ...]:
        # the optimiser's own state only where it has one, so a paper-form
        # state has the same keys as before the variants existed
        extra = {"sgd": (), "adam": ("adam_m", "adam_v"), "clipup": ("velocity",)}
        return (*super()._all_state_keys(), *extra[self.optimizer])

    @property
    def n_pairs(self) -> int:
        """Symmetric pairs per batch (the ``rollouts`` parameter)."""
        return self.rollouts

    @property
    def m(self) -> float:
        """Maximal reward seen so far (``m_init`` before the first batch)."""
        return self._m

    @property
    def b(self) -> float:
        """Reward baseline (meaningful after the first batch)."""
        return self._b

    def _ask(self) -> np.ndarray:
        eps = self._rng.standard_normal((self.rollouts, self.n_params)) * self._sigma
        self._eps = eps
        return symmetric_pairs(self._mu, eps)

    def _update(self, thetas: np.ndarray, rewards: np.ndarray) -> dict[str, Any]:
        assert self._eps is not None  # set by _ask, which tell() requires
        alpha_sigma = self.alpha if self.alpha_sigma is None else self.alpha_sigma
        if (
            self.optimizer != "sgd"
            or self.fitness_shaping is not None
            or self.sigma_max_change is not None
        ):
            return self._update_variant(rewards, alpha_sigma)
        mu, sigma, m, b = pgpe_update(
            self._mu,
            self._sigma,
            self._eps,
            rewards,
            float(self._m),
            float(self._b),
            self._batch == 0,
            self.alpha,
            alpha_sigma,
            self.delta,
            self.sigma_floor,
        )
        return {"mu": mu, "sigma": sigma, "m": m, "b": b}

    # -- the run loop's fast path ----------------------------------------------------
    @property
    def _paper_form(self) -> bool:
        return (
            type(self) is PGPE
            and self.optimizer == "sgd"
            and self.fitness_shaping is None
            and self.sigma_max_change is None
        )

    def _ask_trusted(self) -> np.ndarray:
        """:meth:`ask` without the copy: the caller must not change the rows."""
        if self._pending is not None:
            return self.ask()  # raises
        thetas = self._ask()
        self._pending = thetas
        return thetas

    def _tell_trusted(self, rewards: np.ndarray) -> None:
        """:meth:`tell` for finite float64 rewards of the right length (the run
        loop's; it screens them): the same update, without the per-call checks
        of a public entry point. Any doubt (a variant, a non-finite update)
        goes through :meth:`tell`, which decides and reports."""
        if not self._paper_form or self._pending is None or self._eps is None:
            self.tell(rewards)
            return
        alpha_sigma = self.alpha if self.alpha_sigma is None else self.alpha_sigma
        # (jitted: numpy's error state does not apply, and nothing is needed)
        mu, sigma, m, b = pgpe_update(
            self._mu, self._sigma, self._eps, rewards, float(self._m), float(self._b),
            self._batch == 0, self.alpha, alpha_sigma, self.delta, self.sigma_floor,
        )  # fmt: skip
        with np.errstate(over="ignore", invalid="ignore"):
            ok = math.isfinite(mu.sum() + sigma.sum() + m + b)
        if not ok:
            self.tell(rewards)  # recomputes the same update and raises, or commits
            return
        self._mu, self._sigma, self._m, self._b = mu, sigma, m, b
        i = int(rewards.argmax())
        if rewards[i] > self._best_reward:
            self._best_reward = float(rewards[i])
            self._best_theta = self._pending[i].copy()
        self._pending = None
        self._batch += 1

    def _update_variant(self, rewards: np.ndarray, alpha_sigma: float) -> dict[str, Any]:
        assert self._eps is not None
        k = self.rollouts
        shaping = SHAPING_MAX_REWARD if self.fitness_shaping is None else SHAPING_CENTERED_RANKS
        c_mu, c_sigma, m, b, mean_pair = pgpe_coefficients(
            rewards, float(self._m), float(self._b), self._batch == 0, shaping
        )
        d_mu, d_sigma = pgpe_sums(self._sigma, self._eps, c_mu, c_sigma)
        max_change = math.inf if self.sigma_max_change is None else self.sigma_max_change
        new: dict[str, Any] = {
            "sigma": pgpe_sigma_step(
                self._sigma, d_sigma, k, alpha_sigma, self.sigma_floor, max_change
            ),
            "m": m,
            "b": (1.0 - self.delta) * b + self.delta * mean_pair,
        }
        if self.optimizer == "sgd":
            new["mu"] = sgd_step(self._mu, d_mu, k, self.alpha)
        elif self.optimizer == "adam":
            new["mu"], new["adam_m"], new["adam_v"] = adam_step(
                self._mu, d_mu, k, self.alpha, self._adam_m, self._adam_v,
                float(self._batch + 1), self.adam_beta1, self.adam_beta2, self.adam_eps,
            )  # fmt: skip
        else:
            v_max = 2.0 * self.alpha if self.max_speed is None else self.max_speed
            new["mu"], new["velocity"] = clipup_step(
                self._mu, d_mu, k, self.alpha, self._velocity, self.momentum, v_max
            )
        return new


def _check_rate(value: Any, name: str) -> float:
    v = check_real(value, name, minimum=0.0)
    if not v < 1.0:
        raise ValueError(f"{name} must be in [0, 1), got {v}")
    return v
