"""PGPE, policy gradients with parameter-based exploration, as in the paper.

Zahedi, Martius & Ay (2013), section "Policy Gradients with Parameter-Based
Exploration (PGPE)", Eqs. (m), (mu) and (sigma); Sehnke et al. (2010),
"Parameter-exploring policy gradients", Neural Networks 23(4), with symmetric
sampling and reward normalisation by the maximal reward.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._validation import check_int, check_real
from ._kernels import pgpe_update, symmetric_pairs
from .base import Learner

__all__ = ["PGPE"]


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
        Symmetric pairs per batch; ``ask`` returns ``2 * rollouts`` rows.
    sigma_floor : float, default 1e-8
        Lower bound kept on every :math:`\sigma_i`.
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
        self.seed = seed
        self._m = self.m_init
        self._b = 0.0  # set from the first batch (step 2) before it is used
        self._eps: np.ndarray | None = None
        self._setup(mu, sigma, 2 * self.rollouts, seed)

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
