"""The learner interface: an ask/tell optimiser that maximises episode rewards.

>>> from infomotiv import learners
>>> opt = learners.get("pgpe", n_params=3, sigma_init=2.0, alpha=0.1, seed=0)
>>> thetas = opt.ask()                      # (population, n_params), the caller's own
>>> opt.tell(-(thetas**2).sum(axis=1))      # one reward per row, higher is better
>>> opt.batch
1

A learner alternates :meth:`Learner.ask` and :meth:`Learner.tell`; one pair is
one *batch* (one update of the search distribution). Everything random comes
from one :class:`numpy.random.Generator` seeded by ``seed``, so a run is a
function of its parameters, and :meth:`Learner.state_dict` /
:meth:`Learner.load_state_dict` resume it bit-identically (the generator state
is part of the state, and so is a pending ask).

Subclasses (see :mod:`infomotiv.learners.pgpe`) store their constructor
parameters under their own names, call :meth:`Learner._setup` at the end of
``__init__`` and implement two hooks:

* ``_ask()`` draws the next population from ``self._rng`` and returns it as a
  float64 array of shape (population, n_params); it may keep what the update
  needs (e.g. the perturbations) in attributes listed in ``_state_keys``;
* ``_update(thetas, rewards)`` computes the update from the pending
  population and its validated rewards *without changing the learner* and
  returns the new values as ``{key: value}`` for keys in ``_state_keys``
  (stored as ``self._<key>``). The base class commits them only if they are all
  finite, so a failing tell never leaves a half-updated learner.
"""

from __future__ import annotations

import abc
import copy
import inspect
import math
from typing import Any, ClassVar

import numpy as np

from .._params import ParamsMixin
from .._validation import check_int, check_real, check_vector

__all__ = ["Learner", "check_mu_sigma"]

#: version of the layout of :meth:`Learner.state_dict`
STATE_VERSION = 1


def _copy(value: Any) -> Any:
    """A deep copy that keeps numpy arrays numpy arrays."""
    if isinstance(value, np.ndarray):
        return value.copy()
    return copy.deepcopy(value)


def _same(a: Any, b: Any) -> bool:
    """Parameter equality for scalars, None, sequences and arrays."""
    if a is None or b is None:
        return a is b  # (None == array would compare elementwise)
    if isinstance(a, str) or isinstance(b, str):
        return isinstance(a, str) and isinstance(b, str) and a == b
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    except (TypeError, ValueError):  # pragma: no cover - exotic parameter types
        return a == b


def check_mu_sigma(
    n_params: Any, mu_init: Any, sigma_init: Any, *, sigma_name: str = "sigma_init"
) -> tuple[int, np.ndarray, np.ndarray]:
    """Validate the search-space parameters shared by the built-in learners.

    Returns ``(n_params, mu, sigma)``: the dimension, the initial mean (zeros
    when ``mu_init`` is None) and the per-parameter std (``sigma_init``
    broadcast), as fresh float64 arrays.
    """
    if n_params is None and mu_init is None:
        raise ValueError("give n_params or mu_init (the number of policy parameters)")
    if n_params is not None:
        n_params = check_int(n_params, "n_params", minimum=1)
    if mu_init is None:
        mu = np.zeros(n_params)
    else:
        if not _is_numeric(mu_init):
            raise TypeError(f"mu_init must be a 1-D array of real numbers, got {mu_init!r}")
        mu = np.array(mu_init, dtype=float, copy=True)
        if mu.ndim != 1 or mu.size == 0:
            raise ValueError(f"mu_init must be a non-empty 1-D array, got shape {mu.shape}")
        if not np.isfinite(mu).all():
            raise ValueError("mu_init contains NaN or infinite values")
        if n_params is not None and mu.size != n_params:
            raise ValueError(f"mu_init has {mu.size} entries but n_params={n_params}")
        n_params = mu.size
    if np.ndim(sigma_init) == 0:
        s = check_real(sigma_init, sigma_name, minimum=0.0, strict_min=True)
        sigma = np.full(n_params, s)
    else:
        if not _is_numeric(sigma_init):
            raise TypeError(f"{sigma_name} must be a real number or a 1-D array of them")
        sigma = np.array(sigma_init, dtype=float, copy=True)
        if sigma.shape != (n_params,):
            raise ValueError(
                f"{sigma_name} must be a scalar or have shape ({n_params},), got {sigma.shape}"
            )
        if not (np.isfinite(sigma).all() and (sigma > 0).all()):
            raise ValueError(f"{sigma_name} must be finite and > 0 everywhere")
    return n_params, mu, sigma


def _is_numeric(x: Any) -> bool:
    try:
        return np.asarray(x).dtype.kind in "biuf"
    except (TypeError, ValueError):
        return False


def _stored(value: Any) -> Any:
    """A parameter as stored by a constructor: arrays copied, scalars as given."""
    if value is None or np.ndim(value) == 0:
        return value
    return np.array(value, dtype=float, copy=True)


class Learner(ParamsMixin, abc.ABC):
    """Abstract base class of ask/tell learners (maximisers of rewards).

    Attributes
    ----------
    n_params : int
        Number of policy parameters (columns of :meth:`ask`).
    population : int
        Rows of each :meth:`ask` (policies evaluated per batch).
    batch : int
        Number of completed batches (successful :meth:`tell` calls).
    mu, sigma : ndarray, shape (n_params,)
        Current mean and per-parameter standard deviation of the search
        distribution (copies).
    best_reward, best_theta
        Highest reward told so far (``-inf`` before the first tell) and the row
        that earned it (``mu_init`` before the first tell).
    """

    #: registry name, set by subclasses
    name: ClassVar[str] = ""
    #: subclass state (beyond mu and sigma), stored as ``self._<key>``
    _state_keys: ClassVar[tuple[str, ...]] = ()

    _rng: np.random.Generator
    _mu: np.ndarray
    _sigma: np.ndarray

    # -- set-up ------------------------------------------------------------------
    def _init_search_space(
        self, n_params: Any, mu_init: Any, sigma_init: Any
    ) -> tuple[np.ndarray, np.ndarray]:
        """Validate and store ``n_params``, ``mu_init``, ``sigma_init``; return (mu, sigma).

        ``n_params`` is stored resolved (an int, also when only ``mu_init`` is
        given), arrays as copies.
        """
        self.n_params, mu, sigma = check_mu_sigma(n_params, mu_init, sigma_init)
        self.mu_init = _stored(mu_init)
        self.sigma_init = _stored(sigma_init)
        return mu, sigma

    def _setup(self, mu: np.ndarray, sigma: np.ndarray, population: int, seed: Any) -> None:
        """Initialise the common state; call at the end of ``__init__``."""
        if seed is not None:
            seed = check_int(seed, "seed", minimum=0)
        self._rng = np.random.default_rng(seed)
        self._mu = mu
        self._sigma = sigma
        self.population = int(population)
        self._pending: np.ndarray | None = None
        self._batch = 0
        self._best_reward = -math.inf
        self._best_theta = mu.copy()

    # -- read-only views ---------------------------------------------------------
    @property
    def mu(self) -> np.ndarray:
        """Current mean of the search distribution (a copy)."""
        return self._mu.copy()

    @property
    def sigma(self) -> np.ndarray:
        """Current per-parameter standard deviation (a copy)."""
        return self._sigma.copy()

    @property
    def batch(self) -> int:
        """Number of completed batches."""
        return self._batch

    @property
    def pending(self) -> bool:
        """True between an :meth:`ask` and its :meth:`tell`."""
        return self._pending is not None

    @property
    def best_reward(self) -> float:
        """Highest single reward told so far."""
        return self._best_reward

    @property
    def best_theta(self) -> np.ndarray:
        """The parameters that earned :attr:`best_reward` (a copy)."""
        return self._best_theta.copy()

    # -- hooks ---------------------------------------------------------------------
    @abc.abstractmethod
    def _ask(self) -> np.ndarray:
        """The next population, shape (population, n_params), drawn from ``self._rng``."""

    @abc.abstractmethod
    def _update(self, thetas: np.ndarray, rewards: np.ndarray) -> dict[str, Any]:
        """New state values for the told batch; must not modify ``self``."""

    # -- ask / tell ------------------------------------------------------------------
    def ask(self) -> np.ndarray:
        """The next population to evaluate, shape (population, n_params).

        The returned array belongs to the caller (changing it does not change
        the learner). Raises ``RuntimeError`` if the previous ask was not told.
        """
        if self._pending is not None:
            raise RuntimeError(
                "ask() called twice: tell() the rewards of the pending population first"
            )
        thetas = self._ask()
        self._pending = thetas
        return thetas.copy()

    def tell(self, rewards: Any) -> None:
        """Update the learner with one reward per row of the last :meth:`ask`.

        Higher rewards are better. Raises ``RuntimeError`` without a pending
        ask, ``TypeError`` for non-numeric rewards and ``ValueError`` for a
        wrong length, NaN or inf (or an update that overflows); after any of
        these the learner is unchanged and the ask is still pending, so the
        caller can tell again.
        """
        if self._pending is None:
            raise RuntimeError("tell() without a pending ask(): call ask() first")
        r = self._check_rewards(rewards)
        thetas = self._pending
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            new = self._update(thetas, r)
        for key, value in new.items():
            if isinstance(value, float):
                ok = math.isfinite(value)
            elif isinstance(value, np.ndarray):
                ok = bool(np.isfinite(value).all())
            else:  # an algorithm's own object (e.g. pycma's strategy)
                ok = True
            if not ok:
                raise ValueError(
                    f"rewards produced a non-finite {key} (overflow: rewards too large?); "
                    "the learner is unchanged and the ask is still pending"
                )
        for key, value in new.items():
            setattr(self, "_" + key, value)
        i = int(np.argmax(r))
        if r[i] > self._best_reward:
            self._best_reward = float(r[i])
            self._best_theta = thetas[i].copy()
        self._pending = None
        self._batch += 1

    def _check_rewards(self, rewards: Any) -> np.ndarray:
        return check_vector(
            rewards, "rewards", self.population, what=", one per row of the last ask()"
        )

    # -- state ---------------------------------------------------------------------
    def _all_state_keys(self) -> tuple[str, ...]:
        return ("mu", "sigma", *self._state_keys)

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume this learner bit-identically.

        A dict of JSON values (inf and NaN allowed) and numpy arrays, nothing
        else (no pickled objects; copies, so later steps do not change it):
        the class, the constructor parameters, the random generator's state,
        the batch count, a pending ask if any, the best reward so far and the
        algorithm's own state.
        """
        cls = type(self)
        return {
            "version": STATE_VERSION,
            "learner": self.name,
            "class": f"{cls.__module__}.{cls.__qualname__}",
            "params": {k: _copy(v) for k, v in self.get_params().items()},
            "rng": copy.deepcopy(self._rng.bit_generator.state),
            "batch": self._batch,
            "pending": None if self._pending is None else self._pending.copy(),
            "best_reward": self._best_reward,
            "best_theta": self._best_theta.copy(),
            "state": {
                k: self._export_state(k, getattr(self, "_" + k)) for k in self._all_state_keys()
            },
        }

    def _export_state(self, key: str, value: Any) -> Any:
        """``self._<key>`` as stored in :meth:`state_dict` (a copy; JSON values and arrays)."""
        return _copy(value)

    def _import_state(self, key: str, value: Any) -> Any:
        """The inverse of :meth:`_export_state`: the value to set as ``self._<key>``."""
        return _copy(value)

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore a :meth:`state_dict`, so the run continues exactly where it was.

        The learner must be of the same class with the same parameters (a
        different ``seed`` is allowed: the stored generator state replaces it);
        otherwise ``ValueError`` names what differs.
        """
        if not isinstance(state, dict):
            raise TypeError(f"state must be a dict from state_dict(), got {type(state).__name__}")
        missing = {"version", "class", "params", "rng", "batch", "pending", "state"} - set(state)
        if missing:
            raise ValueError(f"state is missing {sorted(missing)}; is it from state_dict()?")
        if state["version"] != STATE_VERSION:
            raise ValueError(f"state has version {state['version']}, expected {STATE_VERSION}")
        cls = type(self)
        here = f"{cls.__module__}.{cls.__qualname__}"
        if state["class"] != here:
            raise ValueError(f"state is of a {state['class']}, not of this {here}")
        mine = self.get_params()
        # a parameter added after the state was saved had its default then
        theirs = {**self._param_defaults(), **state["params"]}
        differ = sorted(
            k
            for k in set(mine) | set(theirs)
            if k != "seed" and not _same(mine.get(k), theirs.get(k))
        )
        if differ:
            raise ValueError(
                f"state was made with different parameters: {', '.join(differ)} "
                f"(state: {', '.join(f'{k}={theirs.get(k)!r}' for k in differ)})"
            )
        values = state["state"]
        keys = self._all_state_keys()
        if set(values) != set(keys):
            raise ValueError(f"state['state'] has keys {sorted(values)}, expected {sorted(keys)}")
        rng = np.random.default_rng()
        rng.bit_generator.state = copy.deepcopy(state["rng"])
        restored = {k: self._import_state(k, values[k]) for k in keys}
        # all checks passed: commit
        self._rng = rng
        for k in keys:
            setattr(self, "_" + k, restored[k])
        self._batch = int(state["batch"])
        pending = state["pending"]
        self._pending = None if pending is None else np.array(pending, dtype=float)
        self._best_reward = float(state.get("best_reward", -math.inf))
        self._best_theta = np.array(state.get("best_theta", self._mu), dtype=float)

    @classmethod
    def _param_defaults(cls) -> dict[str, Any]:
        sig = inspect.signature(cls.__init__)
        return {
            p.name: p.default
            for p in sig.parameters.values()
            if p.name != "self" and p.default is not inspect.Parameter.empty
        }

    @classmethod
    def from_state_dict(cls, state: dict[str, Any]) -> Learner:
        """A new learner made from the parameters in ``state``, then resumed."""
        obj = cls(**{k: _copy(v) for k, v in state["params"].items()})
        obj.load_state_dict(state)
        return obj
