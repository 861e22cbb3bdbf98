"""The estimator interface every registered estimator implements.

Subclasses store their parameters in ``__init__`` (scikit-learn style: the
constructor takes keyword parameters only, validates them once and stores them
under the same names) and implement the private hooks, which receive validated
C-contiguous float64 arrays of shape (n, d) and return values in **nats**:

* ``_entropy(X)`` -> H(X)
* ``_mutual_information(X, Y)`` -> I(X;Y)
* optionally ``_predictive_information(S, lag)``; by default
  I(S_t ; S_{t+lag}) = ``_mutual_information(S[:-lag], S[lag:])``;
* optionally ``_conditional_mutual_information(X, Y, Z)`` (enables transfer
  entropy), ``_local_entropy``, ``_local_mutual_information``,
  ``_local_conditional_mutual_information`` (per-sample values in nats) and
  ``_block_pi`` / ``_transfer_entropy`` / ``_null_distribution`` fast paths.

The base class does the validation, the shape handling, the time-delay
embeddings (:mod:`._embedding`), the significance tests and the unit
conversion: ``base=2`` gives bits, ``base="e"`` nats, any other positive number
its own unit. An estimator with a finite alphabet may define ``_log_alphabet``
to support normalised values (see
:class:`~infomotiv.estimators.binned.BinnedEstimator`).
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._params import ParamsMixin
from .._validation import (
    check_choice,
    check_int,
    check_same_length,
    check_samples,
    log_base,
    raise_not_finite,
    unit_name,
)
from . import _embedding as emb

__all__ = ["Estimator", "SignificanceResult", "UndersamplingWarning"]


class UndersamplingWarning(UserWarning):
    """A binned estimate whose joint table has more possible cells than samples.

    The plug-in estimate is then biased (MI, PI and TE upwards) and surrogate
    tests lose their power; fewer bins or more samples help. Silence it with
    ``warnings.simplefilter("ignore", UndersamplingWarning)``.
    """


_MEASURE_ALIASES = {
    "mi": "mutual_information",
    "mutual_information": "mutual_information",
    "pi": "predictive_information",
    "predictive_information": "predictive_information",
    "cmi": "conditional_mutual_information",
    "conditional_mutual_information": "conditional_mutual_information",
    "te": "transfer_entropy",
    "transfer_entropy": "transfer_entropy",
}


@dataclass(frozen=True)
class SignificanceResult:
    """Outcome of a surrogate test (see :meth:`Estimator.significance`).

    Attributes
    ----------
    estimate : float
        The measure on the original data (same unit as the estimator).
    p_value : float
        (1 + #{null >= estimate}) / (n + 1): the probability, under the null of
        no dependence, of a surrogate at least as large (never exactly 0).
    null : ndarray, shape (n,)
        The measure on each surrogate.
    measure, method : str
        What was tested and how the surrogates were made.
    """

    estimate: float
    p_value: float
    null: np.ndarray
    measure: str
    method: str

    def __iter__(self):  # estimate, p, null = est.significance(...)
        return iter((self.estimate, self.p_value, self.null))


class Estimator(ParamsMixin, abc.ABC):
    """Abstract base class of information estimators.

    Public methods
    --------------
    entropy(x) : H(X), joint over the columns of x.
    mutual_information(x, y) : I(X;Y).
    conditional_mutual_information(x, y, z) : I(X;Y|Z).
    predictive_information(s, lag=1, past=1, future=1) : I(past block ; future
        block); the paper's one-step PI, Eq. (2), for the defaults.
    transfer_entropy(source, target, k=1, l=1, lag=1) : Schreiber's TE.
    local_* : the same measures per sample (their mean is the estimate).
    significance(measure, *data, n=1000, method="permutation") : surrogate test.
    """

    #: short registry name, set by subclasses
    name: str = ""
    #: False for estimators of differential entropy (may be negative)
    discrete: bool = True
    #: fewest data columns the estimator accepts (the pairwise one needs 2)
    min_columns: int = 1

    base: Any = 2
    #: estimators with a finite alphabet may offer normalised values
    normalise: bool = False
    #: True where the kernels return NaN for non-finite input instead of the
    #: base class scanning for it first (saves a pass over the data)
    _kernel_flags_not_finite: bool = False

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

    def _block_pi(self, S: np.ndarray, lag: int, past: int, future: int) -> float:
        b = emb.pi_blocks(S.shape[0], lag, past, future)
        P = emb.block(S, b.past_start, past, b.n)
        F = emb.block(S, b.future_start, future, b.n)
        return self._mutual_information(P, F)

    def _conditional_mutual_information(self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> float:
        raise NotImplementedError(
            f"{type(self).__name__} does not implement conditional mutual information"
        )

    def _transfer_entropy(
        self, src: np.ndarray, tgt: np.ndarray, k: int, l: int, lag: int
    ) -> float:
        fut, past, source = self._te_arrays(src, tgt, k, l, lag)
        return self._conditional_mutual_information(fut, source, past)

    def _te_arrays(self, src, tgt, k, l, lag):
        b = emb.te_blocks(tgt.shape[0], k, l, lag)
        return (
            emb.block(tgt, b.future_start, 1, b.n),
            emb.block(tgt, b.target_start, k, b.n),
            emb.block(src, b.source_start, l, b.n),
        )

    def _local_entropy(self, X: np.ndarray) -> np.ndarray:
        raise NotImplementedError(f"{type(self).__name__} does not implement local entropy")

    def _local_mutual_information(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        raise NotImplementedError(
            f"{type(self).__name__} does not implement local mutual information"
        )

    def _local_conditional_mutual_information(
        self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray
    ) -> np.ndarray:
        raise NotImplementedError(
            f"{type(self).__name__} does not implement local conditional mutual information"
        )

    def _local_block_pi(self, S: np.ndarray, lag: int, past: int, future: int) -> np.ndarray:
        b = emb.pi_blocks(S.shape[0], lag, past, future)
        P = emb.block(S, b.past_start, past, b.n)
        F = emb.block(S, b.future_start, future, b.n)
        return self._local_mutual_information(P, F)

    def _local_transfer_entropy(self, src, tgt, k, l, lag) -> np.ndarray:
        fut, past, source = self._te_arrays(src, tgt, k, l, lag)
        return self._local_conditional_mutual_information(fut, source, past)

    def _batch_irf(
        self, measure: str, S: np.ndarray, cols: np.ndarray, scale: np.ndarray, shift: np.ndarray
    ) -> np.ndarray | None:
        """Fast path of the run loop: the one-step PI (``measure="pi"``) or the
        entropy of each episode ``S[:, p, cols] * scale + shift`` of validated
        sensors S (T, P, D), as the public methods would give them; None where
        an estimator offers none (the run loop then calls the public method
        per episode). See :meth:`.BinnedEstimator._batch_irf`."""
        return None

    # -- significance hooks -----------------------------------------------------
    def _prepare_test(self, measure: str, data: tuple, kw: dict) -> tuple:
        """(A, B, C, n): the measure is I(A; B | C) (C None for MI), B is shuffled."""
        if measure == "mutual_information":
            X, Y = data
            return X, Y, None, X.shape[0]
        if measure == "predictive_information":
            (S,) = data
            b = emb.pi_blocks(S.shape[0], kw["lag"], kw["past"], kw["future"])
            P = emb.block(S, b.past_start, kw["past"], b.n)
            F = emb.block(S, b.future_start, kw["future"], b.n)
            return P, F, None, b.n
        if measure == "conditional_mutual_information":
            X, Y, Z = data
            return X, Y, Z, X.shape[0]
        src, tgt = data
        fut, past, source = self._te_arrays(src, tgt, kw["k"], kw["l"], kw["lag"])
        return fut, source, past, fut.shape[0]

    def _null_distribution(self, A, B, C, perms: np.ndarray) -> np.ndarray:
        """The measure (nats) with B's rows reordered by each row of ``perms``."""
        out = np.empty(perms.shape[0])
        for r, perm in enumerate(perms):
            Bp = np.ascontiguousarray(B[perm])
            out[r] = (
                self._mutual_information(A, Bp)
                if C is None
                else self._conditional_mutual_information(A, Bp, C)
            )
        return out

    # -- unit conversion ----------------------------------------------------
    def _divisor(self, log_alphabet: float | None) -> float:
        """What nats are divided by: log(base), or log|alphabet| when normalising.

        A one-letter alphabet carries no information: 0/0 is defined as 0, so
        the divisor is then +inf.
        """
        if self.normalise:
            if log_alphabet is None:
                raise ValueError(f"{type(self).__name__} has no finite alphabet to normalise by")
            return log_alphabet if log_alphabet > 0 else math.inf
        return self._log_base

    @property
    def _log_base(self) -> float:
        lb = self.__dict__.get("_cached_log_base")
        if lb is None or self.__dict__.get("_cached_base") is not self.base:
            lb = log_base(self.base)
            self.__dict__["_cached_log_base"] = lb
            self.__dict__["_cached_base"] = self.base
        return lb

    # -- validation ----------------------------------------------------------
    def _check(self, x: Any, name: str, min_samples: int = 2) -> np.ndarray:
        return check_samples(
            x, name, min_samples=min_samples, finite=not self._kernel_flags_not_finite
        )

    @staticmethod
    def _check_done(value: float, *named: tuple[np.ndarray, str]) -> None:
        if value != value:
            raise_not_finite(*named)

    @staticmethod
    def _check_local_done(values: np.ndarray, *named: tuple[np.ndarray, str]) -> None:
        if values.size and np.isnan(values).any():
            raise_not_finite(*named)

    def _check_series_params(self, lag: Any, past: Any, future: Any) -> tuple[int, int, int]:
        if lag.__class__ is not int or lag < 1:
            lag = check_int(lag, "lag", minimum=1)
        if past.__class__ is not int or past < 1:
            past = check_int(past, "past", minimum=1)
        if future.__class__ is not int or future < 1:
            future = check_int(future, "future", minimum=1)
        return lag, past, future

    def _check_te(self, source, target, k, l, lag):
        k = check_int(k, "k", minimum=1)
        l = check_int(l, "l", minimum=1)
        lag = check_int(lag, "lag", minimum=1)
        need = max(k - 1, lag + l - 2) + 3
        src = self._check(source, "source", min_samples=need)
        tgt = self._check(target, "target", min_samples=need)
        check_same_length(src, tgt, "source", "target")
        return src, tgt, k, l, lag

    # -- public API ----------------------------------------------------------
    def entropy(self, x: Any) -> float:
        """Joint entropy H(X) of the columns of ``x`` ((n,) or (n, d))."""
        X = self._check(x, "x")
        h = self._entropy(X)
        self._check_done(h, (X, "x"))
        if self.normalise:
            return h / self._divisor(self._log_alphabet(X))
        return h / self._log_base

    def mutual_information(self, x: Any, y: Any) -> float:
        """Mutual information I(X;Y) = H(X) + H(Y) - H(X,Y).

        ``x`` is (n,) or (n, dx), ``y`` is (n,) or (n, dy), paired by row.
        """
        X = self._check(x, "x")
        Y = self._check(y, "y")
        check_same_length(X, Y, "x", "y")
        i = self._mutual_information(X, Y)
        self._check_done(i, (X, "x"), (Y, "y"))
        if self.normalise:
            return i / self._divisor(self._log_alphabet_mi(X, Y))
        return i / self._log_base

    def predictive_information(self, s: Any, lag: int = 1, past: int = 1, future: int = 1) -> float:
        """Predictive information between a past and a future block of a series.

        I(S_{t-past+1..t} ; S_{t+lag..t+lag+future-1}) (Bialek et al. 2001);
        with the defaults the paper's one-step PI I(S_t ; S_{t+1}), Eq. (2).
        ``s`` is (T,) or (T, d) with time in rows; uses the
        T - lag - past - future + 2 block pairs. Normalised values divide by
        min(past, future) * log|S|.
        """
        if past == 1 and future == 1:
            if lag.__class__ is not int or lag < 1:
                lag = check_int(lag, "lag", minimum=1)
            S = self._check(s, "s", min_samples=lag + 2)
            i = self._predictive_information(S, lag)
        else:
            lag, past, future = self._check_series_params(lag, past, future)
            S = self._check(s, "s", min_samples=lag + past + future)
            i = self._block_pi(S, lag, past, future)
        self._check_done(i, (S, "s"))
        if self.normalise:
            return i / self._divisor(min(past, future) * self._log_alphabet(S))
        return i / self._log_base

    def conditional_mutual_information(self, x: Any, y: Any, z: Any) -> float:
        """I(X;Y|Z) = H(X,Z) + H(Y,Z) - H(X,Y,Z) - H(Z); rows paired."""
        X, Y, Z = self._check_xyz(x, y, z)
        i = self._conditional_mutual_information(X, Y, Z)
        self._check_done(i, (X, "x"), (Y, "y"), (Z, "z"))
        if self.normalise:
            return i / self._divisor(self._log_alphabet_mi(X, Y))
        return i / self._log_base

    def _check_xyz(self, x, y, z):
        X = self._check(x, "x")
        Y = self._check(y, "y")
        Z = self._check(z, "z")
        check_same_length(X, Y, "x", "y")
        check_same_length(X, Z, "x", "z")
        return X, Y, Z

    def transfer_entropy(
        self, source: Any, target: Any, k: int = 1, l: int = 1, lag: int = 1
    ) -> float:
        """Transfer entropy from ``source`` to ``target`` (Schreiber 2000).

        TE = I(X_{t+1} ; Y_{t+1-lag-l+1..t+1-lag} | X_{t-k+1..t}) with X the
        target, Y the source, k/l their history lengths and ``lag`` the source
        delay (``lag=1``: Y_t). Normalised values divide by log|X|.
        """
        src, tgt, k, l, lag = self._check_te(source, target, k, l, lag)
        i = self._transfer_entropy(src, tgt, k, l, lag)
        self._check_done(i, (src, "source"), (tgt, "target"))
        if self.normalise:
            return i / self._divisor(self._log_alphabet(tgt))
        return i / self._log_base

    # -- local values --------------------------------------------------------
    def local_entropy(self, x: Any) -> np.ndarray:
        """h(x_i) = -log p(x_i) per sample; the mean is :meth:`entropy`."""
        X = self._check(x, "x")
        v = self._local_entropy(X)
        self._check_local_done(v, (X, "x"))
        return v / (self._divisor(self._log_alphabet(X)) if self.normalise else self._log_base)

    def local_mutual_information(self, x: Any, y: Any) -> np.ndarray:
        """i(x_i; y_i) per sample; the mean is :meth:`mutual_information`."""
        X = self._check(x, "x")
        Y = self._check(y, "y")
        check_same_length(X, Y, "x", "y")
        v = self._local_mutual_information(X, Y)
        self._check_local_done(v, (X, "x"), (Y, "y"))
        div = self._divisor(self._log_alphabet_mi(X, Y)) if self.normalise else self._log_base
        return v / div

    def local_predictive_information(
        self, s: Any, lag: int = 1, past: int = 1, future: int = 1
    ) -> np.ndarray:
        """Local PI per block pair (T - lag - past - future + 2 values), indexed by
        the first row of the past block; the mean is :meth:`predictive_information`."""
        lag, past, future = self._check_series_params(lag, past, future)
        S = self._check(s, "s", min_samples=lag + past + future)
        v = self._local_block_pi(S, lag, past, future)
        self._check_local_done(v, (S, "s"))
        if self.normalise:
            return v / self._divisor(min(past, future) * self._log_alphabet(S))
        return v / self._log_base

    def local_conditional_mutual_information(self, x: Any, y: Any, z: Any) -> np.ndarray:
        """i(x_i; y_i | z_i) per sample; the mean is the CMI."""
        X, Y, Z = self._check_xyz(x, y, z)
        v = self._local_conditional_mutual_information(X, Y, Z)
        self._check_local_done(v, (X, "x"), (Y, "y"), (Z, "z"))
        div = self._divisor(self._log_alphabet_mi(X, Y)) if self.normalise else self._log_base
        return v / div

    def local_transfer_entropy(
        self, source: Any, target: Any, k: int = 1, l: int = 1, lag: int = 1
    ) -> np.ndarray:
        """Local TE per time step t = t0..T-2 (see :meth:`transfer_entropy`)."""
        src, tgt, k, l, lag = self._check_te(source, target, k, l, lag)
        v = self._local_transfer_entropy(src, tgt, k, l, lag)
        self._check_local_done(v, (src, "source"), (tgt, "target"))
        return v / (self._divisor(self._log_alphabet(tgt)) if self.normalise else self._log_base)

    # -- significance ----------------------------------------------------------
    def significance(
        self,
        measure: str,
        *data: Any,
        n: int = 1000,
        method: str = "permutation",
        seed: int | None = 0,
        block_size: int | None = None,
        **kwargs: Any,
    ) -> SignificanceResult:
        """Surrogate test of a dependence measure against "no dependence".

        Parameters
        ----------
        measure : "mi", "pi", "cmi" or "te" (or the full method names)
            Tested on ``data``: (x, y), (s,), (x, y, z) or (source, target).
            ``kwargs`` go to the measure (``lag``, ``past``, ``future``, ``k``,
            ``l``).
        n : int, default 1000
            Number of surrogates.
        method : "permutation" or "block"
            "permutation" shuffles the rows of the second variable (y; the
            future block for PI; the source history for TE), destroying its
            relation to the others. "block" shuffles blocks of ``block_size``
            consecutive rows instead, which keeps a time series'
            autocorrelation inside blocks (default size ceil(sqrt(rows))).
        seed : int or None
            Seed of the numpy Generator that draws the surrogates.

        Returns
        -------
        SignificanceResult
            estimate, p_value = (1 + #{null >= estimate}) / (n + 1), null.
        """
        key = _MEASURE_ALIASES.get(measure) if isinstance(measure, str) else None
        if key is None:
            raise ValueError(
                f"measure must be one of {sorted(set(_MEASURE_ALIASES))}, got {measure!r} "
                "(entropy has no null of independence to test against)"
            )
        n = check_int(n, "n", minimum=1)
        check_choice(method, "method", ("permutation", "block"))
        arity = {
            "mutual_information": 2,
            "predictive_information": 1,
            "conditional_mutual_information": 3,
            "transfer_entropy": 2,
        }[key]
        if len(data) != arity:
            raise TypeError(f"significance of {key} takes {arity} data array(s), got {len(data)}")
        allowed = {
            "predictive_information": {"lag", "past", "future"},
            "transfer_entropy": {"k", "l", "lag"},
        }.get(key, set())
        unknown = set(kwargs) - allowed
        if unknown:
            raise TypeError(f"unexpected argument(s) {sorted(unknown)} for {key}")
        estimate = getattr(self, key)(*data, **kwargs)
        if key == "predictive_information":
            lag, past, future = self._check_series_params(
                kwargs.get("lag", 1), kwargs.get("past", 1), kwargs.get("future", 1)
            )
            arrays = (self._check(data[0], "s", min_samples=lag + past + future),)
            kw = {"lag": lag, "past": past, "future": future}
            alpha = min(past, future) * (self._log_alphabet(arrays[0]) or 0.0)
        elif key == "transfer_entropy":
            src, tgt, k, l, lag = self._check_te(
                data[0], data[1], kwargs.get("k", 1), kwargs.get("l", 1), kwargs.get("lag", 1)
            )
            arrays, kw = (src, tgt), {"k": k, "l": l, "lag": lag}
            alpha = self._log_alphabet(tgt)
        else:
            names = ("x", "y", "z")[:arity]
            arrays = tuple(self._check(a, nm) for a, nm in zip(data, names, strict=True))
            kw = {}
            alpha = self._log_alphabet_mi(arrays[0], arrays[1])
        A, B, C, rows = self._prepare_test(key, arrays, kw)
        perms = _surrogate_orders(rows, n, method, block_size, seed)
        null = self._null_distribution(A, B, C, perms)
        null = null / (self._divisor(alpha) if self.normalise else self._log_base)
        tol = 1e-12 * max(1.0, abs(estimate))
        p = (1 + int(np.count_nonzero(null >= estimate - tol))) / (n + 1)
        return SignificanceResult(float(estimate), p, null, key, method)

    # -- normalisation hooks (finite alphabets only) ----------------------------
    def _log_alphabet(self, X: np.ndarray) -> float | None:
        """log|X| in nats, or None if the estimator has no finite alphabet."""
        return None

    def _log_alphabet_mi(self, X: np.ndarray, Y: np.ndarray) -> float | None:
        lx, ly = self._log_alphabet(X), self._log_alphabet(Y)
        if lx is None or ly is None:
            return None
        return min(lx, ly)


def _surrogate_orders(
    rows: int, n: int, method: str, block_size: int | None, seed: int | None
) -> np.ndarray:
    """(n, rows) int64 row orders: permutations, or shuffles of whole blocks."""
    rng = np.random.default_rng(seed)
    if method == "permutation":
        return rng.permuted(np.tile(np.arange(rows, dtype=np.int64), (n, 1)), axis=1)
    size = math.ceil(math.sqrt(rows)) if block_size is None else block_size
    size = check_int(size, "block_size", minimum=1)
    if size > rows:
        raise ValueError(f"block_size must be <= the number of rows ({rows}), got {size}")
    starts = np.arange(0, rows, size)
    blocks = [np.arange(s, min(s + size, rows), dtype=np.int64) for s in starts]
    orders = rng.permuted(np.tile(np.arange(len(blocks)), (n, 1)), axis=1)
    return np.stack([np.concatenate([blocks[j] for j in order]) for order in orders])
