r"""The (1+1) evolution strategy with the 1/5 success rule.

Rechenberg (1973); the smooth form of the rule used here is Kern, Müller,
Hansen, Büche, Ocenasek & Koumoutsakos (2004), "Learning probability
distributions in continuous evolutionary algorithms", Natural Computing 3,
Alg. 1. Each batch asks for one offspring

.. math:: \theta' = \mu + \sigma \odot z, \qquad z \sim \mathcal N(0, I),

and, with its reward :math:`r'` and the parent's :math:`r`,

.. math::
    \mu \leftarrow \theta' \text{ if } r' > r, \qquad
    \sigma \leftarrow \sigma \exp\!\Big(\frac{\mathbb 1[r' > r] - 1/5}{d}\Big),
    \quad d = \sqrt{n + 1},

so the step size grows while more than one offspring in five succeeds and
shrinks otherwise (the 1/5 rule: stationary at a success rate of 1/5). The
parent's reward starts at :math:`-\infty`, so the first offspring is always
accepted.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from infomotiv.learners import Learner

__all__ = ["OnePlusOneES"]


class OnePlusOneES(Learner):
    """(1+1)-ES with the 1/5 success rule (one policy per batch).

    Parameters
    ----------
    n_params : int, optional
        Number of policy parameters (or give ``mu_init``).
    mu_init : array_like, optional
        Initial parent (default zeros).
    sigma_init : float or array_like, default 1.0
        Initial step size (one value or one per parameter, > 0).
    seed : int, optional
        Seed of the numpy Generator.
    """

    name = "one-plus-one-es"
    _state_keys = ("f_parent",)

    def __init__(
        self,
        n_params: int | None = None,
        mu_init: Any = None,
        sigma_init: Any = 1.0,
        seed: int | None = None,
    ) -> None:
        mu, sigma = self._init_search_space(n_params, mu_init, sigma_init)
        self.seed = seed
        self._f_parent = -math.inf
        self._damping = math.sqrt(self.n_params + 1.0)
        self._setup(mu, sigma, 1, seed)

    def _ask(self) -> np.ndarray:
        z = self._rng.standard_normal((1, self.n_params))
        return self._mu + self._sigma * z

    def _update(self, thetas: np.ndarray, rewards: np.ndarray) -> dict[str, Any]:
        success = bool(rewards[0] > self._f_parent)
        sigma = self._sigma * math.exp((float(success) - 0.2) / self._damping)
        if success:
            return {"mu": thetas[0].copy(), "sigma": sigma, "f_parent": float(rewards[0])}
        return {"sigma": sigma}
