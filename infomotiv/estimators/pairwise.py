"""The paper's pairwise approximation of information in many sensors.

Zahedi, Martius & Ay (2013), section "Hexapod locomotion", Eqs.
(locomotion:piu) and (locomotion:pi): for a d-dimensional sensor stream
S = (S_1, ..., S_d), d >= 2, and n distinct unordered sensor pairs (k, l),
k != l, each used at most once,

    PI_u = I(S_k(t+1), S_l(t+1) ; S_k(t), S_l(t))        H_u = H(S_k(t), S_l(t))

and the intrinsic rewards are the sums over the n pairs, R_PI = sum_u PI_u and
R_H = sum_u H_u (the paper uses n = 20 of the 66 pairs of 12 joint angles).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._validation import check_base, check_int
from . import _pairwise_kernels as PK
from .base import Estimator, is_trials
from .binned import BinnedEstimator, exact_integers, warn_undersampled

__all__ = ["PairwiseEstimator"]

# bin counts above this are left to the generic loop (joint codes could overflow)
_FAST_MAX_BINS = 1 << 20
#: inner parameters that, given per column, are per sensor (see the class notes)
_PER_SENSOR = ("bins", "range", "circular")


def _per_sensor(params: dict) -> dict[str, tuple]:
    """The inner parameters given per column: bins/circular as sequences, range as
    a sequence of (lo, hi) pairs."""
    out = {}
    for name in _PER_SENSOR:
        v = params.get(name)
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if not isinstance(v, (list, tuple)) or len(v) == 0:
            continue
        if name == "range" and not all(isinstance(r, (list, tuple, np.ndarray)) for r in v):
            continue  # one (lo, hi) for every sensor
        out[name] = tuple(tuple(r) if name == "range" else r for r in v)
    return out


def _check_pairs(pairs: Any) -> int | str | tuple[tuple[int, int], ...]:
    """``pairs`` as an int >= 1, "all", or a tuple of distinct unordered (k, l)."""
    if isinstance(pairs, str):
        if pairs != "all":
            raise ValueError(f"pairs must be an int, 'all' or a list of (k, l); got {pairs!r}")
        return pairs
    if isinstance(pairs, (list, tuple, np.ndarray)):
        out: list[tuple[int, int]] = []
        seen: set[frozenset] = set()
        if len(pairs) == 0:
            raise ValueError("pairs must not be an empty list")
        for i, p in enumerate(pairs):
            try:
                k, l = p
            except (TypeError, ValueError):
                raise ValueError(f"pairs[{i}] must be a pair (k, l), got {p!r}") from None
            k = check_int(k, f"pairs[{i}][0]", minimum=0)
            l = check_int(l, f"pairs[{i}][1]", minimum=0)
            if k == l:
                raise ValueError(f"pairs[{i}] pairs column {k} with itself; k != l is required")
            key = frozenset((k, l))
            if key in seen:
                raise ValueError(f"pairs[{i}] = ({k}, {l}) repeats a pair; each pair is used once")
            seen.add(key)
            out.append((k, l))
        return tuple(out)
    return check_int(pairs, "pairs", minimum=1)


class PairwiseEstimator(Estimator):
    """Sum of an inner estimator's values over sensor pairs (the hexapod IRF).

    Parameters
    ----------
    estimator : str, estimator class or instance, default "binned"
        The inner estimator, any registered one; made with ``**params``.
    pairs : int, "all" or sequence of (k, l), default 20
        n distinct unordered column pairs drawn with ``seed``; "all" uses all
        d(d-1)/2 of them; an explicit list is used as given (0-based column
        indices, k != l, no pair twice). An n above d(d-1)/2 is an error.
    seed : int, default 0
        Seed of the pair draw. The draw depends on the seed and d only, never
        on the data.
    redraw : bool, default False
        False: the same pairs (drawn from ``seed`` for the data's d) are used
        in every call. True: every call, e.g. every episode, draws new pairs;
        the c-th call of this instance (c = 0, 1, ...) draws from
        ``np.random.default_rng([seed, c])``, so a run is reproducible.
    base : 2, "e" or positive float, default 2
        Logarithm base of the summed result.
    **params
        Passed to the inner estimator (e.g. ``bins=10, range=(-1, 1)``). Given
        per column, the binned inner estimator's ``bins``, ``range`` and
        ``circular`` are **per sensor**: one entry per column of the data (a
        list of d entries; pair (k, l) uses entries k and l), or one entry for
        all. Any other length is an error.

    Attributes
    ----------
    pairs_ : list of (int, int)
        The pairs used by the latest call.

    Notes
    -----
    Data are (T, d) with d >= 2 sensors in columns; 1-D data raise a
    ``ValueError``. ``entropy(S)`` is sum_u H(S_k, S_l), ``predictive_information(S,
    lag)`` is sum_u I((S_k, S_l)(t) ; (S_k, S_l)(t + lag)), and
    ``mutual_information(x, y)`` is sum_u I((x_k, x_l) ; (y_k, y_l)) for x and y
    with the same d columns, so that PI is the mutual information of the
    lagged series, as for every estimator. With the binned inner estimator the
    whole sum runs in one jitted call when every column has the same ``bins``
    and ``range`` (and no bias correction); the value equals the loop over
    pairs. ``normalise=True`` divides the sum by the sum of the pairs' bounds
    (for PI and entropy sum_u log|S_k, S_l|, i.e. n log(bins^2) with uniform
    bins), so the normalised IRF lies in [0, 1] like the cart-pole's; it needs
    an inner estimator with a finite alphabet (binned), which itself computes
    un-normalised values.
    """

    name = "pairwise"
    min_columns = 2

    def __init__(
        self,
        estimator: str | type | Estimator = "binned",
        pairs: int | str | Sequence[tuple[int, int]] = 20,
        seed: int = 0,
        redraw: bool = False,
        base: float | str = 2,
        normalise: bool = False,
        **params: Any,
    ) -> None:
        from . import get  # the registry lives in the package: import late

        self.estimator = estimator
        self.pairs = pairs
        self.seed = seed
        self.redraw = redraw
        self.base = base
        self.normalise = normalise
        self.params = dict(params)
        if not isinstance(normalise, (bool, np.bool_)):
            raise TypeError(f"normalise must be True or False, got {normalise!r}")
        self._pairs = _check_pairs(pairs)
        self._seed = check_int(seed, "seed", minimum=0)
        if not isinstance(redraw, (bool, np.bool_)):
            raise TypeError(f"redraw must be True or False, got {redraw!r}")
        check_base(base)
        self._inner = get(estimator, **params)
        self._sensor_specs = _per_sensor(self.params)
        self._pair_inners: dict[tuple[int, int], Estimator] = {}
        if getattr(self._inner, "normalise", False):
            raise ValueError(
                "pairwise normalises the sum over pairs itself: pass normalise=True to "
                "pairwise, not to the inner estimator"
            )
        # the inner estimator holds every sensor's bins and range: probe with as many columns
        cols = max((len(v) for v in self._sensor_specs.values()), default=2)
        if normalise and self._inner._log_alphabet(np.empty((2, cols))) is None:
            raise ValueError(
                f"normalise=True needs an inner estimator with a finite alphabet; "
                f"{type(self._inner).__name__} has none"
            )
        self.discrete = self._inner.discrete
        self._calls = 0
        self._fixed: dict[int, np.ndarray] = {}
        self._pinned: np.ndarray | None = None
        self.pairs_: list[tuple[int, int]] = []

    def get_params(self) -> dict[str, Any]:
        """The constructor parameters, the inner estimator's included."""
        out = {
            "estimator": self.estimator,
            "pairs": self.pairs,
            "seed": self.seed,
            "redraw": self.redraw,
            "base": self.base,
            "normalise": self.normalise,
        }
        out.update(self.params)
        return out

    # -- pairs ----------------------------------------------------------------
    def draw_pairs(self, d: int) -> list[tuple[int, int]]:
        """The pairs this estimator uses for data with ``d`` columns (no data needed).

        For ``redraw=True`` these are the pairs of the next call; the draw
        itself does not advance the call counter.
        """
        d = check_int(d, "d", minimum=0)
        calls = self._calls
        try:
            return [(int(k), int(l)) for k, l in self._draw(d, "the data")]
        finally:
            if self.redraw:
                self._calls = calls

    def _draw(self, d: int, what: str) -> np.ndarray:
        if d < 2:
            raise ValueError(
                f"pairwise needs {what} with at least 2 columns (sensors), got {d}; "
                "for one column use the inner estimator directly"
            )
        spec = self._pairs
        total = d * (d - 1) // 2
        if self._pinned is not None:  # surrogates of a test reuse the tested pairs
            arr = self._pinned
        elif isinstance(spec, tuple):
            arr = np.array(spec, dtype=np.int64)
            if arr.max() >= d:
                raise ValueError(
                    f"pairs use column {int(arr.max())} but {what} has {d} columns (0..{d - 1})"
                )
        elif spec == "all":
            arr = np.array(list(itertools.combinations(range(d), 2)), dtype=np.int64)
        else:
            if spec > total:
                raise ValueError(
                    f"pairs={spec} is more than the {total} distinct pairs of {d} columns: "
                    f"the maximum is {total} (or pass pairs='all')"
                )
            if not self.redraw and d in self._fixed:
                arr = self._fixed[d]
            else:
                seed = [self._seed, self._calls] if self.redraw else self._seed
                self._calls += 1
                pick = np.sort(np.random.default_rng(seed).choice(total, size=spec, replace=False))
                every = np.array(list(itertools.combinations(range(d), 2)), dtype=np.int64)
                arr = np.ascontiguousarray(every[pick])
                if not self.redraw:
                    self._fixed[d] = arr
        self.pairs_ = [(int(k), int(l)) for k, l in arr]
        for name, v in self._sensor_specs.items():
            if len(v) not in (1, d):
                raise ValueError(
                    f"pairwise: {name} has {len(v)} entries but {what} has {d} sensors "
                    f"(columns): give one per sensor ({d}) or one for all"
                )
        return arr

    def _pair_inner(self, k: int, l: int) -> Estimator:
        """The inner estimator of pair (k, l): its sensors' bins/range/circular."""
        if not self._sensor_specs:
            return self._inner
        key = (int(k), int(l))
        est = self._pair_inners.get(key)
        if est is None:
            from . import get

            kw = dict(self.params)
            for name, v in self._sensor_specs.items():
                kw[name] = (v[0], v[0]) if len(v) == 1 else (v[k], v[l])
            est = self._pair_inners[key] = get(self.estimator, **kw)
        return est

    def _check(self, x: Any, name: str, min_samples: int = 2) -> np.ndarray:
        if isinstance(self._inner, BinnedEstimator):
            x = exact_integers(x, name, self._inner._range is not None)
        return super()._check(x, name, min_samples)

    def _warn(
        self, measure: str, n: int, per_pair_columns: int, b: int, stacklevel: int = 4
    ) -> None:
        warn_undersampled("pairwise", measure + " (per pair)", n, b**per_pair_columns, stacklevel)

    # -- fast path ------------------------------------------------------------
    def _uniform_spec(self, d: int, offset: int, total: int, what: str):
        """(bins, lo, hi) when the binned spec is one for every column, else None."""
        inner = self._inner
        # only the plain plug-in has a fast path; a bias correction, per-sensor
        # bins or ranges and circular columns take the loop
        if type(inner) is not BinnedEstimator or getattr(inner, "correction", "none") != "none":
            return None
        if self._sensor_specs:
            return None
        spec = inner._column_spec(2, offset, total, what)
        b, lo, hi = spec[:3]
        if b[0] != b[1] or b[0] > _FAST_MAX_BINS or spec[5] is not None:
            return None
        if lo is not None and (lo[0] != lo[1] or hi[0] != hi[1]):
            return None
        return int(b[0]), lo, hi

    @staticmethod
    def _edges(A: np.ndarray, lo, hi):
        """Per-column edges, or None where a span overflows (the loop halves it)."""
        if lo is None:
            lo, hi = PK.column_ranges(A)
        else:
            d = A.shape[1]
            lo, hi = np.full(d, lo[0]), np.full(d, hi[0])
        with np.errstate(over="ignore", invalid="ignore"):
            if np.isinf(hi - lo).any():
                return None
        return lo, hi

    def _loop(self, hook: str, pairs: np.ndarray, arrays: tuple, *args: Any):
        """sum over pairs of the inner ``hook`` on the pair's columns of ``arrays``."""
        total = 0.0
        for p in pairs:
            fn = getattr(self._pair_inner(p[0], p[1]), hook)
            total = total + fn(*(np.ascontiguousarray(A[:, p]) for A in arrays), *args)
        return total

    @staticmethod
    def _same_columns(X: np.ndarray, Y: np.ndarray) -> None:
        if X.shape[1] != Y.shape[1]:
            raise ValueError(
                "pairwise mutual information pairs column k of x with column k of y: "
                f"x and y need the same number of columns, got {X.shape[1]} and {Y.shape[1]}"
            )

    # -- hooks ----------------------------------------------------------------
    def _entropy(self, X: np.ndarray) -> float:
        pairs = self._draw(X.shape[1], "x")
        spec = self._uniform_spec(2, 0, 2, "x")
        edges = None if spec is None else self._edges(X, spec[1], spec[2])
        if edges is not None:
            self._warn("entropy", X.shape[0], 2, spec[0])
            return float(PK.pairwise_entropy(X, pairs, *edges, spec[0]))
        return float(self._loop("_entropy", pairs, (X,)))

    def _mutual_information(self, X: np.ndarray, Y: np.ndarray) -> float:
        self._same_columns(X, Y)
        pairs = self._draw(X.shape[1], "x")
        sx = self._uniform_spec(2, 0, 4, "x")
        sy = self._uniform_spec(2, 2, 4, "y")
        ex = None if sx is None else self._edges(X, sx[1], sx[2])
        ey = None if sy is None else self._edges(Y, sy[1], sy[2])
        if ex is not None and ey is not None:
            warn_undersampled(
                "pairwise", "mutual_information (per pair)", X.shape[0], (sx[0] * sy[0]) ** 2, 3
            )
            return float(PK.pairwise_mi(X, Y, pairs, *ex, sx[0], *ey, sy[0]))
        return float(self._loop("_mutual_information", pairs, (X, Y)))

    def _predictive_information(self, S: np.ndarray, lag: int) -> float:
        pairs = self._draw(S.shape[1], "s")
        spec = self._uniform_spec(2, 0, 2, "s")
        edges = None if spec is None else self._edges(S, spec[1], spec[2])
        if edges is not None:
            # one frame more than entropy's: predictive_information's super() call
            self._warn("predictive_information", S.shape[0] - lag, 4, spec[0], stacklevel=5)
            return float(PK.pairwise_pi(S, pairs, *edges, spec[0], lag))
        return float(self._loop("_predictive_information", pairs, (S,), lag))

    def _block_pi(self, S: np.ndarray, lag: int, past: int, future: int) -> float:
        # blocks are embedded per pair: the pairs are of sensors, not of lagged copies
        pairs = self._draw(S.shape[1], "s")
        return float(self._loop("_block_pi", pairs, (S,), lag, past, future))

    # -- local values: sums over pairs of the inner estimator's local values -------
    def _local_entropy(self, X: np.ndarray) -> np.ndarray:
        return self._loop("_local_entropy", self._draw(X.shape[1], "x"), (X,))

    def _local_mutual_information(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        self._same_columns(X, Y)
        return self._loop("_local_mutual_information", self._draw(X.shape[1], "x"), (X, Y))

    def _local_block_pi(self, S: np.ndarray, lag: int, past: int, future: int) -> np.ndarray:
        pairs = self._draw(S.shape[1], "s")
        return self._loop("_local_block_pi", pairs, (S,), lag, past, future)

    # -- lagged measures of trials, AIS: sums over pairs of the inner measure -------
    def _pair_sum(self, method: str, x: Any, local: bool, **kw: Any):
        """sum over pairs (k, l) of the inner ``method`` on columns (k, l) of x, in
        this estimator's unit (trials stay trials: each pair's measure pools them)."""
        lists, many = self._trial_list(x, "s")
        pairs = self._draw(lists[0].shape[1], "s")
        total: Any = 0.0
        for k, l in pairs:
            inner = self._pair_inner(k, l)
            sub = [np.ascontiguousarray(t[:, [k, l]]) for t in lists]
            v = getattr(inner, method)(sub if many else sub[0], **kw)
            if local and many:
                v = [a * inner._log_base for a in v]
                total = (
                    v
                    if isinstance(total, float)
                    else [a + b for a, b in zip(total, v, strict=True)]
                )
            else:
                total = total + np.asarray(v) * inner._log_base
        div = self._divisor(self._log_alphabet(lists[0])) if self.normalise else self._log_base
        if local:
            return [a / div for a in total] if many else total / div
        return float(total) / div

    def predictive_information(self, s: Any, lag: int = 1, past: int = 1, future: int = 1):
        if is_trials(s):
            kw = {"lag": lag, "past": past, "future": future}
            return self._pair_sum("predictive_information", s, False, **kw)
        return super().predictive_information(s, lag, past, future)

    def local_predictive_information(self, s: Any, lag: int = 1, past: int = 1, future: int = 1):
        if is_trials(s):
            kw = {"lag": lag, "past": past, "future": future}
            return self._pair_sum("local_predictive_information", s, True, **kw)
        return super().local_predictive_information(s, lag, past, future)

    def active_information_storage(self, x: Any, k: int = 1, tau: int = 1) -> float:
        """sum over the sensor pairs of the inner AIS of (S_k, S_l)."""
        return self._pair_sum("active_information_storage", x, False, k=k, tau=tau)

    def local_active_information_storage(self, x: Any, k: int = 1, tau: int = 1):
        return self._pair_sum("local_active_information_storage", x, True, k=k, tau=tau)

    def _lagged(self, variables, roles, alpha=None, label=""):
        raise NotImplementedError(
            "pairwise: significance of AIS, of conditional TE and of lagged measures of "
            "trials is not supported; test the pairs with the inner estimator"
        )

    def _set_measures(self, x, groups, which, local):
        raise NotImplementedError(
            "pairwise sums over sensor pairs; measures over sets of variables (total "
            "correlation, dual total correlation, O-information) need the inner estimator"
        )

    # -- significance -----------------------------------------------------------
    def _prepare_test(self, measure: str, data: tuple, kw: dict) -> tuple:
        if measure == "predictive_information" and (kw["past"], kw["future"]) != (1, 1):
            # the base class would embed all sensors into one block and pair its columns
            raise NotImplementedError(
                "pairwise significance supports the one-step PI only (past=1, future=1)"
            )
        return super()._prepare_test(measure, data, kw)

    def _null_distribution(self, A, B, C, perms: np.ndarray) -> np.ndarray:
        # every surrogate uses the pairs of the estimate, also with redraw=True
        self._pinned = np.array(self.pairs_, dtype=np.int64)
        try:
            return super()._null_distribution(A, B, C, perms)
        finally:
            self._pinned = None

    # -- normalisation (normalise=True) ----------------------------------------
    def _log_alphabet(self, X: np.ndarray) -> float | None:
        """Sum over the latest call's pairs of the inner log|S_k, S_l| (nats)."""
        pair = np.empty((2, 2))
        total = 0.0
        for k, l in self.pairs_:
            la = self._pair_inner(k, l)._log_alphabet(pair)
            if la is None:
                return None
            total += la
        return total
