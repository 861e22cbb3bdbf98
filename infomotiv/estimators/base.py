"""The estimator interface every registered estimator implements.

Subclasses store their parameters in ``__init__`` (scikit-learn style: the
constructor takes keyword parameters only, validates them once and stores them
under the same names) and implement the private hooks, which receive validated
C-contiguous float64 arrays of shape (n, d) and return values in **nats**:

* ``_entropy(X)`` -> H(X)
* ``_mutual_information(X, Y)`` -> I(X;Y)
* optionally ``_predictive_information(S, lag)``; by default
  I(S_t ; S_{t+lag}) = ``_mutual_information(S[:-lag], S[lag:])``.

The base class does the validation, the shape handling and the unit
conversion: ``base=2`` gives bits, ``base="e"`` nats, any other positive
number its own unit. An estimator with a finite alphabet may define
``_log_alphabet`` to support normalised values (see
:class:`~infomotiv.estimators.binned.BinnedEstimator`).
"""

from __future__ import annotations

import abc
import inspect
from typing import Any

import numpy as np

from .._validation import (
    check_int,
    check_same_length,
    check_samples,
    log_base,
    raise_not_finite,
    unit_name,
)

__all__ = ["Estimator"]


class Estimator(abc.ABC):
    """Abstract base class of information estimators.

    Public methods
    --------------
    entropy(x) : H(X), joint over the columns of x.
    mutual_information(x, y) : I(X;Y).
    predictive_information(s, lag=1) : I(S_t ; S_{t+lag}), the one-step
        predictive information of the paper's Eq. (one step pi) for lag=1.
    """

    #: short registry name, set by subclasses
    name: str = ""
    #: False for estimators of differential entropy (may be negative)
    discrete: bool = True

    base: Any = 2
    #: estimators with a finite alphabet may offer normalised values
    normalise: bool = False
    #: True where the kernels return NaN for non-finite input instead of the
    #: base class scanning for it first (saves a pass over the data)
    _kernel_flags_not_finite: bool = False

    # -- parameters (scikit-learn conventions) ---------------------------------
    @classmethod
    def _param_names(cls) -> list[str]:
        sig = inspect.signature(cls.__init__)
        return [
            p.name
            for p in sig.parameters.values()
            if p.name != "self" and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)
        ]

    def get_params(self) -> dict[str, Any]:
        """The constructor parameters, as given (for logging and hashing runs)."""
        return {name: getattr(self, name) for name in self._param_names()}

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    @property
    def unit(self) -> str:
        """Name of the unit results are reported in ("bits", "nats", ...)."""
        return unit_name(self.base)

    # -- hooks --------------------------------------------------------------
    @abc.abstractmethod
    def _entropy(self, X: np.ndarray) -> float:
        """H(X) in nats for validated X of shape (n, d)."""

    @abc.abstractmethod
    def _mutual_information(self, X: np.ndarray, Y: np.ndarray) -> float:
        """I(X;Y) in nats for validated X (n, dx), Y (n, dy)."""

    def _predictive_information(self, S: np.ndarray, lag: int) -> float:
        return self._mutual_information(S[:-lag], S[lag:])

    def _normalised(self, nats: float, log_alphabet: float | None) -> float:
        if log_alphabet is None:
            raise ValueError(f"{type(self).__name__} has no finite alphabet to normalise by")
        # A one-letter alphabet carries no information: define 0/0 as 0.
        return float(nats / log_alphabet) if log_alphabet > 0 else 0.0

    @property
    def _log_base(self) -> float:
        lb = self.__dict__.get("_cached_log_base")
        if lb is None or self.__dict__.get("_cached_base") is not self.base:
            lb = log_base(self.base)
            self.__dict__["_cached_log_base"] = lb
            self.__dict__["_cached_base"] = self.base
        return lb

    # -- public API ----------------------------------------------------------
    def entropy(self, x: Any) -> float:
        """Joint entropy H(X) of the columns of ``x`` ((n,) or (n, d))."""
        fin = not self._kernel_flags_not_finite
        X = check_samples(x, "x", finite=fin)
        h = self._entropy(X)
        if h != h:
            raise_not_finite((X, "x"))
        if self.normalise:
            return self._normalised(h, self._log_alphabet(X))
        return h / self._log_base

    def mutual_information(self, x: Any, y: Any) -> float:
        """Mutual information I(X;Y) = H(X) + H(Y) - H(X,Y).

        ``x`` is (n,) or (n, dx), ``y`` is (n,) or (n, dy), paired by row.
        """
        fin = not self._kernel_flags_not_finite
        X = check_samples(x, "x", finite=fin)
        Y = check_samples(y, "y", finite=fin)
        check_same_length(X, Y, "x", "y")
        i = self._mutual_information(X, Y)
        if i != i:
            raise_not_finite((X, "x"), (Y, "y"))
        if self.normalise:
            return self._normalised(i, self._log_alphabet_mi(X, Y))
        return i / self._log_base

    def predictive_information(self, s: Any, lag: int = 1) -> float:
        """Predictive information I(S_t ; S_{t+lag}) of a time series.

        ``s`` is (T,) or (T, d) with time in rows; uses the T - lag pairs
        (S_t, S_{t+lag}). lag=1 is the paper's one-step PI, Eq. (2).
        """
        if lag.__class__ is not int or lag < 1:
            lag = check_int(lag, "lag", minimum=1)
        S = check_samples(s, "s", min_samples=lag + 2, finite=not self._kernel_flags_not_finite)
        i = self._predictive_information(S, lag)
        if i != i:
            raise_not_finite((S, "s"))
        if self.normalise:
            return self._normalised(i, self._log_alphabet(S))
        return i / self._log_base

    # -- normalisation hooks (finite alphabets only) ----------------------------
    def _log_alphabet(self, X: np.ndarray) -> float | None:
        """log|X| in nats, or None if the estimator has no finite alphabet."""
        return None

    def _log_alphabet_mi(self, X: np.ndarray, Y: np.ndarray) -> float | None:
        lx, ly = self._log_alphabet(X), self._log_alphabet(Y)
        if lx is None or ly is None:
            return None
        return min(lx, ly)
