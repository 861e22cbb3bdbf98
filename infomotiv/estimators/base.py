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

__all__ = ["Estimator", "SignificanceResult", "UndersamplingWarning", "is_trials"]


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
    "ais": "active_information_storage",
    "active_information_storage": "active_information_storage",
}

#: significance methods: surrogates of the second variable, or a closed-form null
_METHODS = ("permutation", "block", "shift", "analytic")


def is_trials(x: Any) -> bool:
    """True for trials: a 3-D array (trials, T, d) or a non-empty list/tuple of arrays.

    A list of plain numbers or of lists is one series, as numpy reads it.
    """
    if type(x) is np.ndarray:
        return x.ndim == 3
    return isinstance(x, (list, tuple)) and len(x) > 0 and all(isinstance(t, np.ndarray) for t in x)


def _split(values: np.ndarray, lengths: list[int]) -> list[np.ndarray]:
    """Pooled per-row values back into one array per trial."""
    return np.split(values, np.cumsum(lengths)[:-1])


@dataclass
class _Lagged:
    """Pooled embedding of a lagged measure: I(A; B | C) (C None for MI)."""

    est: Any  # the estimator that measures the embedded arrays
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray | None
    lengths: list[int]  # rows per trial
    trials: bool  # the input was trials (local values come back per trial)
    named: tuple  # (trials, name) pairs for error messages
    alpha: Any = None  # log alphabet for normalised values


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
        """Joint entropy H(X) of the columns of ``x`` ((n,) or (n, d); trials pooled)."""
        if is_trials(x):
            (X,), _, _ = self._pool((x, "x"))
        else:
            X = self._check(x, "x")
        h = self._entropy(X)
        self._check_done(h, (X, "x"))
        if self.normalise:
            return h / self._divisor(self._log_alphabet(X))
        return h / self._log_base

    def mutual_information(self, x: Any, y: Any) -> float:
        """Mutual information I(X;Y) = H(X) + H(Y) - H(X,Y).

        ``x`` is (n,) or (n, dx), ``y`` is (n,) or (n, dy), paired by row; or
        both trials (pooled).
        """
        if is_trials(x) or is_trials(y):
            (X, Y), _, _ = self._pool((x, "x"), (y, "y"))
        else:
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
        min(past, future) * log|S|. Trials: the pairs of every trial, pooled.
        """
        if is_trials(s):
            return self._lagged_value(self._pi_lagged(s, lag, past, future))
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
        if is_trials(x) or is_trials(y) or is_trials(z):
            return tuple(self._pool((x, "x"), (y, "y"), (z, "z"))[0])
        X = self._check(x, "x")
        Y = self._check(y, "y")
        Z = self._check(z, "z")
        check_same_length(X, Y, "x", "y")
        check_same_length(X, Z, "x", "z")
        return X, Y, Z

    def transfer_entropy(
        self,
        source: Any,
        target: Any,
        k: int = 1,
        l: int = 1,
        lag: int = 1,
        condition: Any = None,
        condition_lag: int = 1,
        condition_history: int = 1,
    ) -> float:
        """Transfer entropy from ``source`` to ``target`` (Schreiber 2000).

        TE = I(X_{t+1} ; Y_{t+1-lag-l+1..t+1-lag} | X_{t-k+1..t}) with X the
        target, Y the source, k/l their history lengths and ``lag`` the source
        delay (``lag=1``: Y_t). Normalised values divide by log|X|.

        ``condition`` Z (one array whose columns are processes, or a list of
        them; trials like the source for trials) gives the conditional TE
        I(X_{t+1} ; Y.. | X_{t-k+1..t}, Z_{t+1-cl-m+1..t+1-cl}) with
        cl = ``condition_lag`` (1: Z_t) and m = ``condition_history`` per column
        (Lizier et al. 2008's complete TE when Z holds every other process).
        """
        if condition is not None or is_trials(source) or is_trials(target):
            L = self._te_lagged(
                source, target, k, l, lag, condition, condition_lag, condition_history
            )
            return self._lagged_value(L)
        src, tgt, k, l, lag = self._check_te(source, target, k, l, lag)
        i = self._transfer_entropy(src, tgt, k, l, lag)
        self._check_done(i, (src, "source"), (tgt, "target"))
        if self.normalise:
            return i / self._divisor(self._log_alphabet(tgt))
        return i / self._log_base

    # -- local values --------------------------------------------------------
    def local_entropy(self, x: Any) -> np.ndarray:
        """h(x_i) = -log p(x_i) per sample; the mean is :meth:`entropy`.

        For trials: a list with one array per trial."""
        (X,), lengths, many = self._pool((x, "x"))
        v = self._local_entropy(X)
        self._check_local_done(v, (X, "x"))
        v = v / (self._divisor(self._log_alphabet(X)) if self.normalise else self._log_base)
        return _split(v, lengths) if many else v

    def local_mutual_information(self, x: Any, y: Any) -> np.ndarray:
        """i(x_i; y_i) per sample; the mean is :meth:`mutual_information`."""
        (X, Y), lengths, many = self._pool((x, "x"), (y, "y"))
        v = self._local_mutual_information(X, Y)
        self._check_local_done(v, (X, "x"), (Y, "y"))
        div = self._divisor(self._log_alphabet_mi(X, Y)) if self.normalise else self._log_base
        return _split(v / div, lengths) if many else v / div

    def local_predictive_information(
        self, s: Any, lag: int = 1, past: int = 1, future: int = 1
    ) -> np.ndarray:
        """Local PI per block pair (T - lag - past - future + 2 values), indexed by
        the first row of the past block; the mean is :meth:`predictive_information`."""
        if is_trials(s):
            return self._lagged_value(self._pi_lagged(s, lag, past, future), local=True)
        lag, past, future = self._check_series_params(lag, past, future)
        S = self._check(s, "s", min_samples=lag + past + future)
        v = self._local_block_pi(S, lag, past, future)
        self._check_local_done(v, (S, "s"))
        if self.normalise:
            return v / self._divisor(min(past, future) * self._log_alphabet(S))
        return v / self._log_base

    def local_conditional_mutual_information(self, x: Any, y: Any, z: Any) -> np.ndarray:
        """i(x_i; y_i | z_i) per sample; the mean is the CMI."""
        (X, Y, Z), lengths, many = self._pool((x, "x"), (y, "y"), (z, "z"))
        v = self._local_conditional_mutual_information(X, Y, Z)
        self._check_local_done(v, (X, "x"), (Y, "y"), (Z, "z"))
        div = self._divisor(self._log_alphabet_mi(X, Y)) if self.normalise else self._log_base
        return _split(v / div, lengths) if many else v / div

    def local_transfer_entropy(
        self,
        source: Any,
        target: Any,
        k: int = 1,
        l: int = 1,
        lag: int = 1,
        condition: Any = None,
        condition_lag: int = 1,
        condition_history: int = 1,
    ) -> np.ndarray:
        """Local TE per time step t = t0..T-2 (see :meth:`transfer_entropy`)."""
        if condition is not None or is_trials(source) or is_trials(target):
            L = self._te_lagged(
                source, target, k, l, lag, condition, condition_lag, condition_history
            )
            return self._lagged_value(L, local=True)
        src, tgt, k, l, lag = self._check_te(source, target, k, l, lag)
        v = self._local_transfer_entropy(src, tgt, k, l, lag)
        self._check_local_done(v, (src, "source"), (tgt, "target"))
        return v / (self._divisor(self._log_alphabet(tgt)) if self.normalise else self._log_base)

    # -- trials and lagged measures -------------------------------------------
    def _trial_list(self, x: Any, name: str, min_samples: int = 2) -> tuple[list, bool]:
        """``x`` as a list of validated (T_i, d) arrays, and whether it was trials."""
        if not is_trials(x):
            return [self._check(x, name, min_samples)], False
        items = [x[i] for i in range(x.shape[0])] if type(x) is np.ndarray else list(x)
        out = [self._check(t, f"{name} trial {i}", min_samples) for i, t in enumerate(items)]
        d = out[0].shape[1]
        for i, t in enumerate(out):
            if t.shape[1] != d:
                raise ValueError(
                    f"{name}: trial {i} has {t.shape[1]} column(s) but trial 0 has {d}; "
                    "every trial needs the same columns"
                )
        return out, True

    def _trial_lists(self, named: tuple, min_samples: int = 2) -> tuple[list, bool]:
        """Trial lists of several arguments that pair row by row, trial by trial."""
        lists, flags = [], []
        for x, name in named:
            tr, many = self._trial_list(x, name, min_samples)
            lists.append(tr)
            flags.append(many)
        many = any(flags)
        (_, n0), t0 = named[0], lists[0]
        for (_, name), tr, flag in zip(named[1:], lists[1:], flags[1:], strict=True):
            if many and not (flag and flags[0]):
                raise ValueError(
                    f"{n0} and {name} must both be trials (a list of arrays or a 3-D array) "
                    "or both one array"
                )
            if len(tr) != len(t0):
                raise ValueError(f"{n0} has {len(t0)} trials but {name} has {len(tr)}")
            for i, (a, b) in enumerate(zip(t0, tr, strict=True)):
                if a.shape[0] != b.shape[0]:
                    where = f" in trial {i}" if many else ""
                    raise ValueError(
                        f"{n0} and {name} must have the same number of samples (rows){where}, "
                        f"got {a.shape[0]} and {b.shape[0]}"
                    )
        return lists, many

    def _pool(self, *named: tuple) -> tuple[list[np.ndarray], list[int], bool]:
        """Pooled (concatenated) trials of each argument, rows per trial, trials?"""
        lists, many = self._trial_lists(named)
        lengths = [t.shape[0] for t in lists[0]]
        pooled = [
            tr[0] if len(tr) == 1 else np.ascontiguousarray(np.concatenate(tr)) for tr in lists
        ]
        return pooled, lengths, many

    def _series_trials(self, trials: list, name: str, stream: int) -> tuple[list, list]:
        """The trials of one series as the estimator measures them, and one entry of
        metadata per column (binned: its bin count, from edges over all trials)."""
        return trials, [None] * trials[0].shape[1]

    def _embedded(self, metas: list) -> Estimator:
        """The estimator of arrays embedded from ``_series_trials`` output; ``metas``
        holds the per-column metadata of each argument (x, y[, z])."""
        return self

    def _lagged(
        self, variables: tuple, roles: tuple, alpha: Any = None, label: str = ""
    ) -> _Lagged:
        """Embed lagged blocks inside each trial and pool them over trials.

        ``variables`` are (data, name, jitter stream); ``roles`` (A, B[, C]) are
        lists of (variable, offset): row r of a role in a trial of length T holds
        the variables at times offset + r, for r < T - max(offset).
        """
        span = max(off for role in roles for _, off in role)
        lists, many = self._trial_lists(tuple(v[:2] for v in variables), span + 2)
        series, metas = [], []
        for (_, name, stream), tr in zip(variables, lists, strict=True):
            s, m = self._series_trials(tr, name, stream)
            series.append(s)
            metas.append(m)
        lengths = [t.shape[0] - span for t in lists[0]]

        def build(role):
            parts = []
            for i, n in enumerate(lengths):
                cols = [series[v][i][off : off + n] for v, off in role]
                parts.append(cols[0] if len(cols) == 1 else np.hstack(cols))
            return np.ascontiguousarray(parts[0] if len(parts) == 1 else np.concatenate(parts))

        arrays = [build(role) for role in roles]
        est = self._embedded([[m for v, _ in role for m in metas[v]] for role in roles])
        if est is not self:  # warnings of the embedded estimator name this measure
            est.__dict__["_warn_label"] = label
        named = tuple((tr, name) for tr, (_, name, _) in zip(lists, variables, strict=True))
        C = arrays[2] if len(arrays) > 2 else None
        a = alpha(lists) if alpha is not None else None
        return _Lagged(est, arrays[0], arrays[1], C, lengths, many, named, a)

    def _lagged_value(self, L: _Lagged, local: bool = False):
        """The measure of a pooled embedding, in the estimator's unit."""
        est = L.est
        if L.C is None:
            v = (est._local_mutual_information if local else est._mutual_information)(L.A, L.B)
        else:
            fn = (
                est._local_conditional_mutual_information
                if local
                else est._conditional_mutual_information
            )
            v = fn(L.A, L.B, L.C)
        bad = np.isnan(v).any() if local else v != v
        if bad:  # name the input that holds NaN or inf (the trials, pooled)
            raise_not_finite(*((np.concatenate(tr), name) for tr, name in L.named))
        div = self._divisor(L.alpha) if self.normalise else self._log_base
        if not local:
            return float(v) / div
        v = np.asarray(v) / div
        return _split(v, L.lengths) if L.trials else v

    def _pi_lagged(self, s: Any, lag: Any, past: Any, future: Any) -> _Lagged:
        lag, past, future = self._check_series_params(lag, past, future)
        roles = (
            [(0, j) for j in range(past)],
            [(0, past - 1 + lag + j) for j in range(future)],
        )
        alpha = None
        if self.normalise:

            def alpha(lists):
                return min(past, future) * self._log_alphabet(lists[0][0])

        return self._lagged(((s, "s", 0),), roles, alpha, "predictive_information")

    def _ais_lagged(self, x: Any, k: Any, tau: Any) -> _Lagged:
        k = check_int(k, "k", minimum=1)
        tau = check_int(tau, "tau", minimum=1)
        roles = ([(0, j * tau) for j in range(k)], [(0, (k - 1) * tau + 1)])
        alpha = (lambda lists: self._log_alphabet(lists[0][0])) if self.normalise else None
        return self._lagged(((x, "x", 0),), roles, alpha, "active_information_storage")

    def _te_lagged(
        self, source, target, k, l, lag, condition, condition_lag, condition_history
    ) -> _Lagged:
        k = check_int(k, "k", minimum=1)
        l = check_int(l, "l", minimum=1)
        lag = check_int(lag, "lag", minimum=1)
        variables = [(source, "source", 1), (target, "target", 0)]
        t0 = max(k - 1, lag + l - 2)
        if condition is not None:
            cl = check_int(condition_lag, "condition_lag", minimum=0)
            m = check_int(condition_history, "condition_history", minimum=1)
            t0 = max(t0, cl + m - 2)
            if not is_trials(target) and type(condition) is not np.ndarray and is_trials(condition):
                # one series: a list of condition processes, each its own column(s)
                cols = [self._check(c, f"condition[{i}]") for i, c in enumerate(condition)]
                if len({c.shape[0] for c in cols}) > 1:
                    raise ValueError(
                        "every condition process needs the same number of samples, got "
                        f"{[c.shape[0] for c in cols]}"
                    )
                condition = np.hstack(cols)
            variables.append((condition, "condition", 2))
        roles = [
            [(1, t0 + 1)],
            [(0, t0 + 2 - lag - l + j) for j in range(l)],
            [(1, t0 - k + 1 + j) for j in range(k)],
        ]
        if condition is not None:
            roles[2] += [(2, t0 + 2 - cl - m + j) for j in range(m)]
        alpha = (lambda lists: self._log_alphabet(lists[1][0])) if self.normalise else None
        return self._lagged(tuple(variables), tuple(roles), alpha, "transfer_entropy")

    def active_information_storage(self, x: Any, k: int = 1, tau: int = 1) -> float:
        """Active information storage A = I(X_t^(k, tau) ; X_{t+1}) (Lizier et al. 2012).

        X_t^(k, tau) = (X_{t-(k-1)tau}, ..., X_{t-tau}, X_t), the embedded past;
        T - 1 - (k - 1) tau pairs per trial. ``k=past, tau=1`` is the block PI
        with ``future=1``. Normalised values divide by log|X|.
        """
        return self._lagged_value(self._ais_lagged(x, k, tau))

    def local_active_information_storage(self, x: Any, k: int = 1, tau: int = 1):
        """Local AIS per time step t = (k-1)tau .. T-2 (a list per trial for trials)."""
        return self._lagged_value(self._ais_lagged(x, k, tau), local=True)

    # -- higher-order measures over a set of variables ---------------------------
    def _groups_of(self, x: Any, groups: Any):
        (X,), lengths, many = self._pool((x, "x"))
        d = X.shape[1]
        if groups is None:
            G = [[j] for j in range(d)]
        else:
            if not isinstance(groups, (list, tuple)) or not groups:
                raise ValueError(f"groups must be a non-empty list of column lists, got {groups!r}")
            G, seen = [], set()
            for i, g in enumerate(groups):
                cols = list(g) if isinstance(g, (list, tuple, np.ndarray)) else [g]
                if not cols:
                    raise ValueError(f"groups[{i}] is empty")
                out = []
                for c in cols:
                    c = check_int(c, f"groups[{i}] entry", minimum=-d)
                    c = c % d if -d <= c < d else c
                    if c >= d:
                        raise ValueError(f"groups[{i}] uses column {c}; x has {d} columns")
                    if c in seen:
                        raise ValueError(f"column {c} is in more than one group")
                    seen.add(c)
                    out.append(c)
                G.append(out)
        if len(G) < 2:
            raise ValueError(f"a measure over a set of variables needs at least 2, got {len(G)}")
        if self.normalise:
            raise ValueError("normalise=True is not defined for measures over sets of variables")
        (Xs,), meta = self._series_trials([X], "x", 0)
        return Xs, meta, G, lengths, many, X

    def _set_mi(self, Xs, meta, a: list, b: list, local: bool):
        est = self._embedded([[meta[c] for c in a], [meta[c] for c in b]])
        if est is not self:
            est.__dict__["_warn_label"] = "mutual_information (of a set of variables)"
        A, B = np.ascontiguousarray(Xs[:, a]), np.ascontiguousarray(Xs[:, b])
        return (est._local_mutual_information if local else est._mutual_information)(A, B)

    def _set_measures(self, x, groups, which: str, local: bool):
        """TC by the chain rule sum_i I(X_1..X_{i-1}; X_i); DTC = sum_i I(X_i; X_-i) - TC."""
        Xs, meta, G, lengths, many, X = self._groups_of(x, groups)
        tc = 0.0
        for i in range(1, len(G)):
            tc = tc + self._set_mi(Xs, meta, [c for g in G[:i] for c in g], G[i], local)
        if which == "tc":
            v = tc
        else:
            every = [c for g in G for c in g]
            s = 0.0
            for g in G:
                rest = [c for c in every if c not in g]
                s = s + self._set_mi(Xs, meta, g, rest, local)
            v = s - tc if which == "dtc" else 2 * tc - s
        if local:
            v = np.asarray(v, dtype=float)
            self._check_local_done(v, (X, "x"))
            v = v / self._log_base
            return _split(v, lengths) if many else v
        self._check_done(v, (X, "x"))
        return float(v) / self._log_base

    def total_correlation(self, x: Any, groups: Any = None) -> float:
        """Total correlation (multi-information) TC = sum_i H(X_i) - H(X_1, ..., X_m).

        The variables X_i are the columns of ``x`` or, with ``groups`` (a list of
        column lists), groups of columns (Watanabe 1960). Computed by the chain
        rule TC = sum_{i>=2} I(X_1..X_{i-1} ; X_i) with the estimator's MI.
        """
        return self._set_measures(x, groups, "tc", False)

    def dual_total_correlation(self, x: Any, groups: Any = None) -> float:
        """Dual total correlation DTC = H(X) - sum_i H(X_i | X_-i) (Han 1978).

        Computed as DTC = sum_i I(X_i ; X_-i) - TC.
        """
        return self._set_measures(x, groups, "dtc", False)

    def o_information(self, x: Any, groups: Any = None) -> float:
        """O-information O = TC - DTC (Rosas et al. 2019, Phys. Rev. E 100, 032305).

        O > 0: redundancy dominates; O < 0: synergy dominates.
        """
        return self._set_measures(x, groups, "o", False)

    def local_total_correlation(self, x: Any, groups: Any = None):
        """Local TC per sample (its mean is the TC)."""
        return self._set_measures(x, groups, "tc", True)

    def local_dual_total_correlation(self, x: Any, groups: Any = None):
        """Local DTC per sample (its mean is the DTC)."""
        return self._set_measures(x, groups, "dtc", True)

    def local_o_information(self, x: Any, groups: Any = None):
        """Local O-information per sample (its mean is the O-information)."""
        return self._set_measures(x, groups, "o", True)

    # -- analytic null -----------------------------------------------------------
    def _analytic_p_value(self, A, B, C, rows: int, estimate_nats: float) -> float:
        raise NotImplementedError(
            f"{type(self).__name__} has no analytic null distribution: use "
            "method='permutation', 'block' or 'shift'"
        )

    # -- significance ----------------------------------------------------------
    def significance(
        self,
        measure: str,
        *data: Any,
        n: int = 1000,
        method: str = "permutation",
        seed: int | None = 0,
        block_size: int | None = None,
        min_shift: int | None = None,
        surrogates: str = "within",
        **kwargs: Any,
    ) -> SignificanceResult:
        """Surrogate (or analytic) test of a dependence measure against "no dependence".

        Parameters
        ----------
        measure : "mi", "pi", "cmi", "te" or "ais" (or the full method names)
            Tested on ``data``: (x, y), (s,), (x, y, z), (source, target) or (x,).
            ``kwargs`` go to the measure (``lag``, ``past``, ``future``, ``k``,
            ``l``, ``tau``, ``condition``, ``condition_lag``,
            ``condition_history``).
        n : int, default 1000
            Number of surrogates.
        method : "permutation", "block", "shift" or "analytic"
            "permutation" shuffles the rows of the second variable (y; the
            future block for PI and AIS; the source history for TE), destroying
            its relation to the others. "block" shuffles blocks of
            ``block_size`` consecutive rows instead, which keeps a time series'
            autocorrelation inside blocks (default size ceil(sqrt(rows))).
            "shift" rotates the second variable circularly by a random offset
            in [min_shift, rows - min_shift] (JIDT's rotated surrogates;
            default ``min_shift`` rows // 10). "analytic" uses the estimator's
            closed-form null where it has one (``gaussian``: 2 N I in nats is
            chi-square with dim(X) dim(Y) degrees of freedom; ``binned``: the
            G-test, (|X| - 1)(|Y| - 1)|Z| degrees of freedom); ``null`` is
            then empty.
        seed : int or None
            Seed of the numpy Generator that draws the surrogates.
        surrogates : "within" or "trials"
            For trials: "within" (default) reorders rows inside each trial;
            "trials" pairs each trial of the other variables with the second
            variable of another trial (IDTxl's replication surrogates; needs
            trials with equal row counts).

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
        check_choice(method, "method", _METHODS)
        check_choice(surrogates, "surrogates", ("within", "trials"))
        arity = {
            "mutual_information": 2,
            "predictive_information": 1,
            "conditional_mutual_information": 3,
            "transfer_entropy": 2,
            "active_information_storage": 1,
        }[key]
        if len(data) != arity:
            raise TypeError(f"significance of {key} takes {arity} data array(s), got {len(data)}")
        allowed = {
            "predictive_information": {"lag", "past", "future"},
            "transfer_entropy": {
                "k", "l", "lag", "condition", "condition_lag", "condition_history"
            },
            "active_information_storage": {"k", "tau"},
        }.get(key, set())  # fmt: skip
        unknown = set(kwargs) - allowed
        if unknown:
            raise TypeError(f"unexpected argument(s) {sorted(unknown)} for {key}")
        estimate = getattr(self, key)(*data, **kwargs)
        est, segments = self, None
        lagged = (
            key == "active_information_storage"
            or (key == "predictive_information" and is_trials(data[0]))
            or (
                key == "transfer_entropy"
                and (kwargs.get("condition") is not None or any(map(is_trials, data)))
            )
        )
        if lagged:
            if key == "active_information_storage":
                L = self._ais_lagged(data[0], kwargs.get("k", 1), kwargs.get("tau", 1))
            elif key == "predictive_information":
                L = self._pi_lagged(
                    data[0], kwargs.get("lag", 1), kwargs.get("past", 1), kwargs.get("future", 1)
                )
            else:
                L = self._te_lagged(
                    data[0], data[1], kwargs.get("k", 1), kwargs.get("l", 1),
                    kwargs.get("lag", 1), kwargs.get("condition"),
                    kwargs.get("condition_lag", 1), kwargs.get("condition_history", 1),
                )  # fmt: skip
            est, segments, alpha = L.est, L.lengths, L.alpha
            if L.C is None:
                A, B, C, rows = est._prepare_test("mutual_information", (L.A, L.B), {})
            else:
                A, B, C, rows = est._prepare_test(
                    "conditional_mutual_information", (L.A, L.B, L.C), {}
                )
        elif any(map(is_trials, data)):
            names = ("x", "y", "z")[:arity]
            arrays, segments, _ = self._pool(*zip(data, names, strict=True))
            alpha = self._log_alphabet_mi(arrays[0], arrays[1])
            A, B, C, rows = self._prepare_test(key, tuple(arrays), {})
        else:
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
        div = self._divisor(alpha) if self.normalise else self._log_base
        if method == "analytic":
            p = est._analytic_p_value(A, B, C, rows, estimate * div)
            return SignificanceResult(float(estimate), float(p), np.empty(0), key, method)
        if surrogates == "trials" and (segments is None or len(segments) < 2):
            raise ValueError("surrogates='trials' needs data given as at least 2 trials")
        perms = _surrogate_orders(
            rows, n, method, block_size, seed, segments, min_shift, surrogates
        )
        null = est._null_distribution(A, B, C, perms)
        null = null / div
        tol = 1e-12 * max(1.0, abs(estimate))
        p = (1 + int(np.count_nonzero(null >= estimate - tol))) / (n + 1)
        label = "trials" if surrogates == "trials" else method
        return SignificanceResult(float(estimate), p, null, key, label)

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
    rows: int,
    n: int,
    method: str,
    block_size: int | None,
    seed: int | None,
    segments: list[int] | None = None,
    min_shift: int | None = None,
    surrogates: str = "within",
) -> np.ndarray:
    """(n, rows) int64 row orders: permutations, shuffles of whole blocks or
    circular shifts, inside each segment (trial); or whole trials exchanged."""
    rng = np.random.default_rng(seed)
    if segments is None:
        segments = [rows]
    if surrogates == "trials":
        size = segments[0]
        if any(m != size for m in segments):
            raise ValueError(
                "surrogates='trials' needs trials with the same number of rows, got "
                f"{sorted(set(segments))}"
            )
        m = len(segments)
        base = np.arange(size, dtype=np.int64)
        out = np.empty((n, rows), dtype=np.int64)
        for r in range(n):
            order = rng.permutation(m)
            while np.array_equal(order, np.arange(m)):  # the data itself is no surrogate
                order = rng.permutation(m)
            out[r] = (order[:, None] * size + base[None, :]).ravel()
        return out
    if method in ("permutation", "block") and len(segments) == 1:
        return _segment_orders(rng, rows, n, method, block_size)
    out = np.empty((n, rows), dtype=np.int64)
    start = 0
    for size in segments:
        if method == "shift":
            lo = max(1, size // 10) if min_shift is None else min_shift
            lo = check_int(lo, "min_shift", minimum=1)
            if lo > size - lo:
                raise ValueError(
                    f"min_shift={lo} leaves no shift of a trial of {size} rows: "
                    f"it must be <= {size // 2}"
                )
            offs = rng.integers(lo, size - lo + 1, size=n)
            out[:, start : start + size] = start + (
                (np.arange(size)[None, :] + offs[:, None]) % size
            )
        else:
            out[:, start : start + size] = start + _segment_orders(rng, size, n, method, block_size)
        start += size
    return out


def _segment_orders(rng, rows: int, n: int, method: str, block_size: int | None) -> np.ndarray:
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
