r"""CMA-ES through pycma, as an ask/tell learner.

Hansen & Ostermeier (2001), "Completely derandomized self-adaptation in
evolution strategies", Evolutionary Computation 9(2); Hansen (2016), "The CMA
Evolution Strategy: A Tutorial", arXiv:1604.00772; the diagonal variant
(sep-CMA-ES): Ros & Hansen (2008), "A simple modification in CMA-ES achieving
linear time and space complexity", PPSN X. The algorithm is pycma's
(``cma.CMAEvolutionStrategy``, ``pip install cma``); this module adds the
learner contract: seeding, validated rewards, maximisation and a
``state_dict`` of JSON values and arrays.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import check_int
from ._pycma_state import decode_es, encode_es
from .base import Learner

__all__ = ["CMA"]

# options the learner sets itself (so they cannot be given in ``options``)
_OWN_OPTIONS = ("seed", "randn", "popsize", "CMA_diagonal", "CMA_stds", "verbose", "verb_log")


class CMA(Learner):
    r"""CMA-ES (pycma's ``CMAEvolutionStrategy``) maximising the told rewards.

    ``ask`` returns pycma's population :math:`\theta_i = m + \sigma B D z_i`
    (:math:`z_i \sim \mathcal N(0, I)` drawn from this learner's generator);
    ``tell`` hands pycma the negated rewards (pycma minimises), which updates
    the mean, the step size (CSA) and the covariance (rank-one and rank-mu)
    from the rewards' *ranks* only. :attr:`mu` is pycma's mean and
    :attr:`sigma` its per-parameter standard deviation
    :math:`\sigma \sqrt{\operatorname{diag} C}` (``es.stds``).

    Parameters
    ----------
    n_params, mu_init : as for :class:`~infomotiv.learners.pgpe.PGPE`.
    sigma_init : float or array_like, default 2.0
        Initial standard deviation: pycma's ``sigma0`` for a scalar; for an
        array ``sigma0 = 1`` and ``CMA_stds = sigma_init`` (one per parameter).
    popsize : int, optional
        Population :math:`\lambda` (rows of ``ask``); default pycma's
        :math:`4 + \lfloor 3 \ln n \rfloor` (14 for the cart-pole's 29
        parameters, 19 for the hexapods' 156).
    diagonal : bool, default False
        sep-CMA-ES (pycma's ``CMA_diagonal=True``): a diagonal covariance,
        O(n) per sample instead of O(n^2), learning rates scaled up for it; the
        choice for the 156-parameter self-rescue controller.
    options : dict, optional
        Further pycma options (e.g. ``{"CMA_active": False}``), JSON values
        only; the ones this class sets (seed, sampler, popsize, diagonal,
        stds, verbosity) cannot be given.
    seed : int, optional
        Seed of the numpy Generator all of pycma's normals come from.

    Notes
    -----
    pycma's own termination criteria (``es.stop()``) are not consulted: the
    caller decides how many batches to run (after a stop condition pycma keeps
    sampling around its mean). The update is made in place by pycma; it
    depends only on the order of the (validated, finite) rewards, so it cannot
    overflow. ``state_dict`` stores the whole pycma object graph as JSON values
    and arrays (:mod:`._pycma_state`), tied to the installed ``cma`` version.
    """

    name = "cma"
    _state_keys = ("es",)

    def __init__(
        self,
        n_params: int | None = None,
        mu_init: Any = None,
        sigma_init: Any = 2.0,
        popsize: int | None = None,
        diagonal: bool = False,
        options: dict[str, Any] | None = None,
        seed: int | None = None,
    ) -> None:
        try:
            import cma
        except ImportError as e:  # pragma: no cover - cma is a dependency
            raise ImportError("the 'cma' learner needs pycma: pip install cma") from e
        mu, sigma = self._init_search_space(n_params, mu_init, sigma_init)
        if popsize is not None:
            popsize = check_int(popsize, "popsize", minimum=2)
        self.popsize = popsize
        if not isinstance(diagonal, (bool, np.bool_)):
            raise TypeError(f"diagonal must be a bool, got {diagonal!r}")
        self.diagonal = bool(diagonal)
        if options is not None:
            if not isinstance(options, dict):
                raise TypeError(f"options must be a dict of pycma options, got {options!r}")
            own = sorted(set(options) & set(_OWN_OPTIONS))
            if own:
                raise ValueError(f"options may not set {own}: use the learner's parameters")
            bad = [k for k, v in options.items() if not isinstance(v, (bool, int, float, str))]
            if bad:
                raise TypeError(f"options must have JSON scalar values; {bad} do not")
            unknown = sorted(set(options) - set(cma.CMAOptions.defaults()))
            if unknown:
                raise ValueError(f"unknown pycma options {unknown}")
            options = dict(options)
        self.options = options
        self.seed = seed
        opts: dict[str, Any] = dict(options or {})
        opts.update(
            seed=np.nan,  # never touch numpy's global generator ...
            randn=self._randn,  # ... all normals come from self._rng
            CMA_diagonal=self.diagonal,
            verbose=-9,
            verb_log=0,
            verb_disp=0,
        )
        if popsize is not None:
            opts["popsize"] = popsize
        if np.ndim(sigma_init) == 0:
            sigma0 = float(sigma[0])
        else:
            sigma0, opts["CMA_stds"] = 1.0, sigma.copy()
        self._rng = np.random.default_rng(seed)  # pycma may draw while set up
        self._es = cma.CMAEvolutionStrategy(mu.copy(), sigma0, opts)
        self._setup(self._es.mean.copy(), np.asarray(self._es.stds, float), self._es.popsize, seed)

    def _randn(self, *shape: int) -> np.ndarray:
        """pycma's ``randn(lam, n)``: standard normals from this learner's generator."""
        return self._rng.standard_normal(shape)

    def _ask(self) -> np.ndarray:
        return np.array(self._es.ask(), dtype=np.float64)

    def _update(self, thetas: np.ndarray, rewards: np.ndarray) -> dict[str, Any]:
        es = self._es
        es.tell(list(thetas), (-rewards).tolist())
        return {"es": es, "mu": es.mean.copy(), "sigma": np.asarray(es.stds, float).copy()}

    def _export_state(self, key: str, value: Any) -> Any:
        if key == "es":
            return encode_es(value, self._randn)
        return super()._export_state(key, value)

    def _import_state(self, key: str, value: Any) -> Any:
        if key == "es":
            return decode_es(value, self._randn)
        return super()._import_state(key, value)
