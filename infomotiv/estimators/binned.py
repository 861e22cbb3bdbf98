"""Binned (plug-in, maximum-likelihood) estimator of discrete information measures.

The data are discretised with uniform bins and the empirical frequencies
p_c = n_c / n are plugged into Shannon's formulas:

    H(X)   = -sum_c p_c log p_c                       (joint over X's columns)
    I(X;Y) = H(X) + H(Y) - H(X,Y)
    PI     = I(S_t ; S_{t+lag})                        (paper, Eq. 2, lag = 1)

This is how Zahedi, Martius & Ay (2013, sec. "Cart-Pole Swing-Up") compute the
intrinsic reward from the binned pole angle, normalised by its upper bound
I(S_{t+1};S_t) <= H(S_t) <= log|S| (``normalise=True``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._validation import check_base, check_choice, check_int, check_real, raise_not_finite
from . import _binned_kernels as K
from . import _correction_kernels as CK
from . import _embedding as emb
from .base import Estimator, UndersamplingWarning

_CORRECTION_CODES = {name: code for code, name in enumerate(CK.CORRECTIONS)}
# exp() of more than this overflows a float (James–Stein needs |X| itself)
_MAX_LOG_ALPHABET = 700.0

__all__ = ["BinnedEstimator"]

#: the dtype of plain float64 arrays (numpy keeps one instance of it)
_F64 = np.dtype(np.float64)
_ONE = 1


def _check_bins(bins: Any) -> tuple[int, ...] | int:
    if isinstance(bins, (list, tuple, np.ndarray)):
        if len(bins) == 0:
            raise ValueError("bins must be a positive integer or a non-empty sequence of them")
        out = tuple(check_int(b, f"bins[{i}]", minimum=1) for i, b in enumerate(bins))
        for i, b in enumerate(out):
            _check_max_bins(b, f"bins[{i}]")
        return out
    return _check_max_bins(check_int(bins, "bins", minimum=1), "bins")


#: more bins than this do not fit the int64 bin codes
_MAX_BINS = 2**62


def _check_max_bins(b: int, name: str) -> int:
    if b > _MAX_BINS:
        raise ValueError(f"{name} must be at most 2**62 = {_MAX_BINS}, got {b}")
    return b


def _check_pair(pair: Any, name: str) -> tuple[float, float]:
    try:
        lo, hi = pair
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (lo, hi), got {pair!r}") from None
    lo = check_real(lo, f"{name} lo")
    hi = check_real(hi, f"{name} hi")
    if not lo < hi:
        raise ValueError(f"{name} must have lo < hi, got lo={lo}, hi={hi}")
    return lo, hi


def _wide(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Columns with finite edges whose width hi - lo overflows a float."""
    with np.errstate(over="ignore", invalid="ignore"):
        return np.isinf(hi - lo) & np.isfinite(lo) & np.isfinite(hi)


def _check_circular(circular: Any) -> tuple[bool, ...] | bool:
    def one(v: Any, name: str) -> bool:
        if not isinstance(v, (bool, np.bool_)):
            raise TypeError(f"{name} must be True or False, got {v!r}")
        return bool(v)

    if isinstance(circular, (list, tuple, np.ndarray)):
        if len(circular) == 0:
            raise ValueError("circular must be True, False or a non-empty sequence of them")
        return tuple(one(v, f"circular[{i}]") for i, v in enumerate(circular))
    return one(circular, "circular")


#: integers beyond this lose their last digits as float64
_EXACT_INT = 2**53


def exact_integers(x: Any, name: str, fixed_range: bool) -> Any:
    """Integer input whose values float64 cannot hold, shifted to be exact.

    Binning with data-adaptive edges depends only on v - min, so each column
    is shifted by its minimum in integer arithmetic (uint64, which holds every
    difference of two int64 or uint64 values) before the float conversion; the
    bins are then exact whenever max - min < 2**53. Other input is returned
    unchanged (and is converted by the usual validation).
    """
    if type(x) is not np.ndarray or x.dtype.kind not in "iu" or x.ndim not in (1, 2) or not x.size:
        return x
    if x.max() <= _EXACT_INT and x.min() >= -_EXACT_INT:
        return x
    if fixed_range:
        raise ValueError(
            f"{name} holds integers beyond 2**53, which float64 cannot bin exactly against "
            "a fixed range; subtract an offset first or leave range=None"
        )
    low = x.min(axis=0)
    return (x.astype(np.uint64) - low.astype(np.uint64)).astype(np.float64)


def _format_cells(cells: int) -> str:
    if cells < 10**15:
        return f"{cells:,}"
    e = math.log10(cells)  # exact ints of any size; float() would overflow
    return f"{10 ** (e - math.floor(e)):.2f}e+{math.floor(e)}"


def warn_undersampled(who: str, measure: str, n: int, cells: int, stacklevel: int) -> None:
    """One :class:`UndersamplingWarning` line when a joint table has more
    possible cells than samples."""
    if cells > n:
        warnings.warn(
            f"{who} {measure}: {n} samples for {_format_cells(cells)} possible joint cells; "
            "the plug-in estimate is biased (upwards for MI, PI and TE) and surrogate tests "
            "lose power: use fewer bins or more samples",
            UndersamplingWarning,
            stacklevel=stacklevel + 1,
        )


def _check_range(rng: Any) -> tuple | None:
    if rng is None:
        return None
    if isinstance(rng, np.ndarray):
        rng = rng.tolist()
    if not isinstance(rng, (list, tuple)) or len(rng) == 0:
        raise ValueError(f"range must be (lo, hi) or a sequence of (lo, hi) pairs, got {rng!r}")
    if all(isinstance(r, (list, tuple, np.ndarray)) for r in rng):
        return tuple(_check_pair(r, f"range[{i}]") for i, r in enumerate(rng))
    return _check_pair(rng, "range")


class BinnedEstimator(Estimator):
    """Plug-in estimator on uniform bins, numba-jitted.

    Parameters
    ----------
    bins : int or sequence of int, default 30
        Number of bins per column; one int for every column or one per column.
    range : (lo, hi) or sequence of (lo, hi), optional
        Bin edges span [lo, hi] for every column, or one pair per column.
        Values equal to ``hi`` fall in the last bin; values outside are clipped
        into the edge bins, so the result never depends on the data's extremes.
        Without ``range`` each column uses its own min and max over all samples
        (for ``predictive_information``: over the whole series, so past and
        future share the edges); a constant column falls into one bin.
    base : 2, "e" or positive float, default 2
        Logarithm base: bits, nats or another unit.
    normalise : bool, default False
        Divide by the log of the alphabet size, so values lie in [0, 1]:
        H(X) by log|X|, I(X;Y) and I(X;Y|Z) by log min(|X|, |Y|), PI by log|S|
        (block PI by min(past, future) log|S|), TE by log|target|, where |X| is
        the number of joint bins of X's columns (prod of their ``bins``). The
        ratio is unit-free: ``base`` does not change it.
    correction : str, default "none"
        Bias correction of every entropy, and so of the MI, CMI, PI and TE built
        from them: "none" (plug-in), "miller-madow", "grassberger" (1988 form),
        "chao-shen" or "james-stein" (shrinkage towards uniform over all
        prod(bins) cells); formulas in :mod:`._correction_kernels`. Local values
        are always the plug-in ones (their mean is the plug-in estimate).
    circular : bool or sequence of bool, default False
        Treat a column as an angle whose ``range`` (lo, hi) is one period
        P = hi - lo (needs an explicit ``range``): bin k covers
        [lo + (k - 1/2) P / bins, lo + (k + 1/2) P / bins) modulo P, so the wrap
        point lo == hi lies in the middle of bin 0, whose two halves are one
        symbol. One bool for every column or one per column.

    Notes
    -----
    Bin index of v in a column: ``k = floor((v - lo) * (bins / (hi - lo)))``,
    clipped to [0, bins - 1]; in a circular column
    ``k = floor(mod(v - lo + P / (2 bins), P) * (bins / P))``. A range wider than
    the largest float (hi - lo overflows) is binned as if computed exactly
    (data and edges are halved first, which changes no bin). Integer input
    beyond 2**53 with data-adaptive edges is binned exactly (see
    :func:`exact_integers`). When the joint table of a measure has more possible
    cells than there are samples an :class:`UndersamplingWarning` says so.
    Block PI and transfer entropy bin the whole series once (data-adaptive
    edges from all its samples) and embed the codes.
    Joint entropies use mixed-radix joint bin codes;
    alphabets up to 4n + 4096 are counted densely in O(n), larger ones by
    sorting, so ``bins**d`` is never allocated. For ``mutual_information`` a
    per-column ``bins``/``range`` lists x's columns then y's (length dx + dy),
    or, when dx == dy, may have length dx and applies to both.
    """

    name = "binned"
    discrete = True
    _kernel_flags_not_finite = True

    def __init__(
        self,
        bins: int | Sequence[int] = 30,
        range: tuple[float, float] | Sequence[tuple[float, float]] | None = None,  # noqa: A002
        base: float | str = 2,
        normalise: bool = False,
        correction: str = "none",
        circular: bool | Sequence[bool] = False,
    ) -> None:
        self.bins = bins
        self.range = range
        self.base = base
        self.normalise = normalise
        self.correction = correction
        self.circular = circular
        check_choice(correction, "correction", CK.CORRECTIONS)
        self._bins = _check_bins(bins)
        self._range = _check_range(range)
        self._circular = _check_circular(circular)
        if self._circular is not False and any(np.atleast_1d(self._circular)):
            if self._range is None:
                raise ValueError(
                    "circular columns need range=(lo, hi): its width hi - lo is the period"
                )
            pairs = self._range if isinstance(self._range[0], tuple) else (self._range,)
            if any(math.isinf(hi - lo) for lo, hi in pairs):
                raise ValueError("a circular column's range width hi - lo overflows a float")
        check_base(base)
        if not isinstance(normalise, (bool, np.bool_)):
            raise TypeError(f"normalise must be True or False, got {normalise!r}")
        self._spec_cache: dict[tuple[int, int], tuple] = {}
        self._batch_plans: dict[tuple, Any] = {}

    # -- per-column specification ---------------------------------------------
    def _column_spec(self, d: int, offset: int, total: int, what: str):
        """(bins, lo, hi) arrays for ``d`` columns starting at ``offset`` of a
        per-column specification meant for ``total`` columns (lo/hi None when
        data-adaptive)."""
        key = (d, offset, total)
        hit = self._spec_cache.get(key)
        if hit is not None:
            return hit
        b = self._per_column(self._bins, "bins", "entries", d, offset, total, what)
        circ = self._per_column(self._circular, "circular", "entries", d, offset, total, what)
        rng = self._range
        if rng is None:
            lo = hi = None
        elif isinstance(rng[0], tuple):
            r = self._per_column(rng, "range", "pairs", d, offset, total, what)
            lo = np.array([p[0] for p in r], dtype=np.float64)
            hi = np.array([p[1] for p in r], dtype=np.float64)
        else:
            lo = np.full(d, rng[0])
            hi = np.full(d, rng[1])
        spec = (
            np.array(b, dtype=np.int64),
            lo,
            hi,
            np.arange(d, dtype=np.int64),
            float(sum(math.log(v) for v in b)),
            np.array(circ, dtype=bool) if any(circ) else None,
            math.prod(b),
            # fixed edges: is any (non-circular) column's hi - lo beyond a float?
            None if lo is None else bool(_wide(lo, hi).any()),
        )
        self._spec_cache[key] = spec
        return spec

    @staticmethod
    def _per_column(spec: Any, name: str, unit: str, d: int, offset: int, total: int, what: str):
        """The ``d`` entries of a scalar or per-column parameter for these columns."""
        if not isinstance(spec, tuple):
            return (spec,) * d
        if len(spec) == total:
            return spec[offset : offset + d]
        if d % len(spec) == 0:  # one spec per column, repeated over blocks
            return spec * (d // len(spec))
        raise ValueError(
            f"{name} has {len(spec)} {unit} but {what} has {d} column(s)"
            + (f" ({total} in all)" if total != d else "")
        )

    # -- one fixed-range column: the public methods without the general machinery --
    def __setattr__(self, name: str, value: Any) -> None:
        # The one-column plan caches what public attributes decide (correction,
        # normalise, base): assigning any attribute drops it.
        self.__dict__.pop("_one_column_plan", None)
        object.__setattr__(self, name, value)

    def _one_column(self) -> tuple[float, float, int, float, float] | None:
        """(lo, hi, bins, log|S|, unit) where one column's H and PI can go straight
        to the 1-D kernels (plug-in, fixed finite-width edges, not circular), else
        None; ``unit`` is what the nats are divided by (:meth:`_unit` of log|S|)."""
        plan = self.__dict__.get("_one_column_plan", False)
        if plan is False:
            plan = None
            if self._method == CK.NONE and self._range is not None:
                try:
                    spec = self._column_spec(1, 0, 1, "x")
                except ValueError:  # a per-column spec for more columns
                    spec = None
                if spec is not None and spec[5] is None and not spec[7]:
                    log_s = spec[4]
                    lo, hi, b = float(spec[1][0]), float(spec[2][0]), int(spec[0][0])
                    plan = (lo, hi, b, log_s, self._unit(log_s))
            self.__dict__["_one_column_plan"] = plan
        return plan

    def _unit(self, log_alphabet: float) -> float:
        return self._divisor(log_alphabet) if self.normalise else self._log_base

    def entropy(self, x: Any) -> float:
        """Joint entropy H(X) of the columns of ``x`` ((n,) or (n, d))."""
        # The one-column fast path: the checks of _plain_column written out (a
        # C-contiguous float64 ndarray, (n,) or (n, 1), n >= 2), then the
        # undersampling warning and the kernel, which flags non-finite input
        # by a NaN (the general path then names the problem).
        plan = self.__dict__.get("_one_column_plan", False)
        if plan is False:
            plan = self._one_column()
        if plan is not None and type(x) is np.ndarray and x.dtype is _F64:
            nd = x.ndim
            col = x if nd == 1 else (x[:, 0] if nd == 2 and x.shape[1] == 1 else None)
            if col is not None and x.flags.c_contiguous:
                n = len(col)
                if n >= 2:
                    lo, hi, b, _, unit = plan
                    if b > n:
                        self._warn_cells("entropy", n, b, stacklevel=3)
                    h = K._entropy_1d(col, lo, hi, b)
                    if h == h:
                        return h / unit
        return super().entropy(x)

    def predictive_information(self, s: Any, lag: int = 1, past: int = 1, future: int = 1) -> float:
        """Predictive information between a past and a future block of a series.

        I(S_{t-past+1..t} ; S_{t+lag..t+lag+future-1}) (Bialek et al. 2001);
        with the defaults the paper's one-step PI I(S_t ; S_{t+1}), Eq. (2).
        ``s`` is (T,) or (T, d) with time in rows; uses the
        T - lag - past - future + 2 block pairs. Normalised values divide by
        min(past, future) * log|S|.
        """
        # the one-column fast path of entropy, for lag = past = future = 1 (ints)
        plan = self.__dict__.get("_one_column_plan", False)
        if plan is False:
            plan = self._one_column()
        # (``x is _ONE``: the int 1 itself, as CPython keeps one object for it;
        # 1.0, True or np.int64(1) take the general path, as before)
        if (
            plan is not None
            and type(s) is np.ndarray
            and s.dtype is _F64
            and lag is _ONE
            and past is _ONE
            and future is _ONE
        ):
            nd = s.ndim
            col = s if nd == 1 else (s[:, 0] if nd == 2 and s.shape[1] == 1 else None)
            if col is not None and s.flags.c_contiguous:
                n = len(col) - 1
                lo, hi, b, _, unit = plan
                cells = b * b
                if n >= 2 and cells <= 4 * n + 4096:  # pi_kernel's dense 1-D branch
                    if cells > n:
                        self._warn_cells("predictive_information", n, cells, stacklevel=3)
                    i = K._pi_1d_lag1(col, lo, hi, b)
                    if i == i:
                        return i / unit
        return super().predictive_information(s, lag, past, future)

    def _check(self, x: Any, name: str, min_samples: int = 2) -> np.ndarray:
        x = exact_integers(x, name, self._range is not None)
        return super()._check(x, name, min_samples)

    def _prepare(self, X: np.ndarray, spec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(X, lo, hi) for the kernels: circular columns folded onto [0, P) with
        the wrap point mid-bin, columns whose hi - lo overflows halved."""
        if spec[1] is not None:
            lo, hi = spec[1], spec[2]
            if spec[5] is None and not spec[7]:  # fixed finite-width edges: nothing to do
                return X, lo, hi
        else:
            lo, hi = K.column_ranges(X)
            if spec[5] is None and lo.shape[0] == 1:
                # one column: its width checked with floats, not four ufuncs
                l0, h0 = float(lo[0]), float(hi[0])  # Python floats: no overflow warning
                if not math.isinf(h0 - l0) or math.isinf(l0) or math.isinf(h0):
                    return X, lo, hi
        circ = spec[5]
        if circ is not None:
            X, lo, hi = X.copy(), lo.copy(), hi.copy()
            for j in np.flatnonzero(circ):
                period = hi[j] - lo[j]
                r = np.mod(X[:, j] - lo[j] + period / (2 * spec[0][j]), period)
                r[r >= period] = 0.0  # a tiny negative can round up to P
                X[:, j], lo[j], hi[j] = r, 0.0, period
        wide = _wide(lo, hi)
        if wide.any():
            # halving is exact, so floor((v - lo) * bins / (hi - lo)) is unchanged
            X, lo, hi = X.copy(), lo.copy(), hi.copy()
            X[:, wide] *= 0.5
            lo[wide] *= 0.5
            hi[wide] *= 0.5
        return X, lo, hi

    def _warn_cells(self, measure: str, n: int, cells: int, stacklevel: int = 4) -> None:
        label = self.__dict__.get("_warn_label") or measure  # set for embedded codes
        warn_undersampled(self.name, label, n, cells, stacklevel)

    def _codes(self, X: np.ndarray, spec, name: str) -> tuple[np.ndarray, int]:
        """Joint bin codes of all columns of X and their alphabet bound."""
        X, lo, hi = self._prepare(X, spec)
        codes, alphabet, bad = K.joint_codes(X, spec[3], lo, hi, spec[0])
        if bad:
            raise_not_finite((X, name))
        return codes, alphabet

    def _series_codes(self, S: np.ndarray, name: str):
        """Per-column codes of a whole series (edges from all its samples)."""
        d = S.shape[1]
        spec = self._column_spec(d, 0, d, name)
        P, lo, hi = self._prepare(S, spec)
        C, bad = K.column_codes(P, lo, hi, spec[0])
        if bad:
            raise_not_finite((S, name))
        return C, spec[0], spec[4], spec[6]

    @property
    def _method(self) -> int:
        return _CORRECTION_CODES[self.correction]

    # -- hooks ----------------------------------------------------------------
    def _entropy(self, X: np.ndarray) -> float:
        d = X.shape[1]
        spec = self._column_spec(d, 0, d, "x")
        self._warn_cells("entropy", X.shape[0], spec[6])
        if self._method == CK.NONE:
            P, lo, hi = self._prepare(X, spec)
            return K.entropy_kernel(P, spec[3], lo, hi, spec[0])
        codes, alphabet = self._codes(X, spec, "x")
        return K.corrected_entropy_of_codes(codes, alphabet, self._alphabet(spec[4]), self._method)

    def _mi_specs(self, X: np.ndarray, Y: np.ndarray):
        dx, dy = X.shape[1], Y.shape[1]
        return (
            self._column_spec(dx, 0, dx + dy, "x"),
            self._column_spec(dy, dx, dx + dy, "y"),
        )

    def _mutual_information(self, X: np.ndarray, Y: np.ndarray) -> float:
        sx, sy = self._mi_specs(X, Y)
        self._warn_cells("mutual_information", X.shape[0], sx[6] * sy[6])
        if self._method == CK.NONE:
            PX, xlo, xhi = self._prepare(X, sx)
            PY, ylo, yhi = self._prepare(Y, sy)
            return K.mi_kernel(PX, sx[3], xlo, xhi, sx[0], PY, sy[3], ylo, yhi, sy[0])
        a, Ka = self._codes(X, sx, "x")
        b, Kb = self._codes(Y, sy, "y")
        return self._mi_codes(a, Ka, b, Kb, sx[4], sy[4])

    def _mi_codes(self, a, Ka, b, Kb, log_a, log_b) -> float:
        if self._method == CK.NONE:
            return K.mi_of_codes(a, Ka, b, Kb)
        return K.corrected_mi_of_codes(
            a, Ka, b, Kb, self._alphabet(log_a), self._alphabet(log_b), self._method
        )

    def _cmi_codes(self, a, Ka, b, Kb, c, Kc, log_a, log_b, log_c) -> float:
        if self._method == CK.NONE:
            return K.cmi_of_codes(a, Ka, b, Kb, c, Kc)
        al = self._alphabet
        return K.corrected_cmi_of_codes(
            a, Ka, b, Kb, c, Kc, al(log_a), al(log_b), al(log_c), self._method
        )

    def _predictive_information(self, S: np.ndarray, lag: int) -> float:
        if self._method != CK.NONE:
            return self._block_pi(S, lag, 1, 1)
        d = S.shape[1]
        spec = self._column_spec(d, 0, d, "s")
        self._warn_cells("predictive_information", S.shape[0] - lag, spec[6] ** 2)
        P, lo, hi = self._prepare(S, spec)
        return K.pi_kernel(P, lo, hi, spec[0], lag)

    def _pi_codes(self, S, lag, past, future, warn=True):
        C, bins, log_s, cells = self._series_codes(S, "s")
        b = emb.pi_blocks(S.shape[0], lag, past, future)
        if warn:
            self._warn_cells("predictive_information", b.n, cells ** (past + future), 5)
        p, Kp = K.embed_codes(C, bins, b.past_start, past, b.n)
        f, Kf = K.embed_codes(C, bins, b.future_start, future, b.n)
        return p, Kp, f, Kf, past * log_s, future * log_s

    def _block_pi(self, S: np.ndarray, lag: int, past: int, future: int) -> float:
        return self._mi_codes(*self._pi_codes(S, lag, past, future))

    def _cmi_specs(self, X, Y, Z):
        dx, dy, dz = X.shape[1], Y.shape[1], Z.shape[1]
        tot = dx + dy + dz
        return (
            self._column_spec(dx, 0, tot, "x"),
            self._column_spec(dy, dx, tot, "y"),
            self._column_spec(dz, dx + dy, tot, "z"),
        )

    def _cmi_all_codes(self, X, Y, Z, warn=True):
        sx, sy, sz = self._cmi_specs(X, Y, Z)
        if warn:
            cells = sx[6] * sy[6] * sz[6]
            self._warn_cells("conditional_mutual_information", X.shape[0], cells, 5)
        a, Ka = self._codes(X, sx, "x")
        b, Kb = self._codes(Y, sy, "y")
        c, Kc = self._codes(Z, sz, "z")
        return a, Ka, b, Kb, c, Kc, sx[4], sy[4], sz[4]

    def _conditional_mutual_information(self, X, Y, Z) -> float:
        return self._cmi_codes(*self._cmi_all_codes(X, Y, Z))

    def _te_codes(self, src, tgt, k, l, lag, warn=True):
        """Codes of (target future, source history, target history)."""
        Cs, bs, log_s, cells_s = self._series_codes(src, "source")
        Ct, bt, log_t, cells_t = self._series_codes(tgt, "target")
        b = emb.te_blocks(tgt.shape[0], k, l, lag)
        if warn:
            self._warn_cells("transfer_entropy", b.n, cells_t ** (k + 1) * cells_s**l, 5)
        f, Kf = K.embed_codes(Ct, bt, b.future_start, 1, b.n)
        y, Ky = K.embed_codes(Cs, bs, b.source_start, l, b.n)
        x, Kx = K.embed_codes(Ct, bt, b.target_start, k, b.n)
        return f, Kf, y, Ky, x, Kx, log_t, l * log_s, k * log_t

    def _transfer_entropy(self, src, tgt, k, l, lag) -> float:
        return self._cmi_codes(*self._te_codes(src, tgt, k, l, lag))

    # -- local values (plug-in) -----------------------------------------------
    def _local_entropy(self, X: np.ndarray) -> np.ndarray:
        d = X.shape[1]
        spec = self._column_spec(d, 0, d, "x")
        self._warn_cells("entropy", X.shape[0], spec[6])
        codes, alphabet = self._codes(X, spec, "x")
        return K.local_entropy_of_codes(codes, alphabet)

    def _local_mutual_information(self, X, Y) -> np.ndarray:
        sx, sy = self._mi_specs(X, Y)
        self._warn_cells("mutual_information", X.shape[0], sx[6] * sy[6])
        a, Ka = self._codes(X, sx, "x")
        b, Kb = self._codes(Y, sy, "y")
        return K.local_mi_of_codes(a, Ka, b, Kb)

    def _local_block_pi(self, S, lag, past, future) -> np.ndarray:
        p, Kp, f, Kf, _, _ = self._pi_codes(S, lag, past, future)
        return K.local_mi_of_codes(p, Kp, f, Kf)

    def _local_conditional_mutual_information(self, X, Y, Z) -> np.ndarray:
        a, Ka, b, Kb, c, Kc, *_ = self._cmi_all_codes(X, Y, Z)
        return K.local_cmi_of_codes(a, Ka, b, Kb, c, Kc)

    def _local_transfer_entropy(self, src, tgt, k, l, lag) -> np.ndarray:
        f, Kf, y, Ky, x, Kx, *_ = self._te_codes(src, tgt, k, l, lag)
        return K.local_cmi_of_codes(f, Kf, y, Ky, x, Kx)

    # -- significance: codes once, surrogates in one parallel jitted call --------
    def _prepare_test(self, measure, data, kw):
        if measure == "mutual_information":
            X, Y = data
            sx, sy = self._mi_specs(X, Y)
            a, Ka = self._codes(X, sx, "x")
            b, Kb = self._codes(Y, sy, "y")
            return (a, Ka, sx[4]), (b, Kb, sy[4]), None, X.shape[0]
        if measure == "predictive_information":
            p, Kp, f, Kf, lp, lf = self._pi_codes(
                data[0], kw["lag"], kw["past"], kw["future"], warn=False
            )
            return (p, Kp, lp), (f, Kf, lf), None, p.shape[0]
        if measure == "conditional_mutual_information":
            a, Ka, b, Kb, c, Kc, la, lb, lc = self._cmi_all_codes(*data, warn=False)
        else:
            a, Ka, b, Kb, c, Kc, la, lb, lc = self._te_codes(
                *data, kw["k"], kw["l"], kw["lag"], warn=False
            )
        return (a, Ka, la), (b, Kb, lb), (c, Kc, lc), a.shape[0]

    def _null_distribution(self, A, B, C, perms):
        (a, Ka, la), (b, Kb, lb) = A, B
        if self._method == CK.NONE:
            if C is None:
                return K.mi_null(a, Ka, b, Kb, perms)
            return K.cmi_null(a, Ka, b, Kb, C[0], C[1], perms)
        out = np.empty(perms.shape[0])
        for r, perm in enumerate(perms):
            if C is None:
                out[r] = self._mi_codes(a, Ka, b[perm], Kb, la, lb)
            else:
                out[r] = self._cmi_codes(a, Ka, b[perm], Kb, C[0], C[1], la, lb, C[2])
        return out

    # -- trials, AIS, conditional TE, sets of variables: bin once, embed codes ---
    def _series_trials(self, trials, name, stream):
        """Per-column bin indices of every trial (edges from all trials together), as
        floats, and each column's bin count."""
        S = trials[0] if len(trials) == 1 else np.concatenate(trials)
        C, bins, _, _ = self._series_codes(S, name)
        if int(bins.max()) > _EXACT_INT:
            raise ValueError(
                f"bins above 2**53 = {_EXACT_INT} are supported for the classic measures only"
            )
        Cf = C.astype(np.float64)
        split = np.cumsum([t.shape[0] for t in trials])[:-1]
        return np.split(Cf, split), [int(b) for b in bins]

    def _embedded(self, metas):
        """A binned estimator whose bins are the codes themselves: bin c of a column
        with b bins is [c - 1/2, c + 1/2), so the embedded codes keep their symbols."""
        bins = tuple(b for m in metas for b in m)
        cache = self.__dict__.setdefault("_code_estimators", {})
        est = cache.get(bins)
        if est is None:
            est = cache[bins] = BinnedEstimator(
                bins=list(bins),
                range=[(-0.5, b - 0.5) for b in bins],
                base=self.base,
                normalise=self.normalise,
                correction=self.correction,
            )
        return est

    def _analytic_p_value(self, A, B, C, rows, estimate_nats):
        """G-test: 2 N I (nats) ~ chi-square with (|A| - 1)(|B| - 1)|C| degrees of
        freedom, |.| the alphabet sizes prod(bins) (JIDT's discrete calculators)."""
        if self._method != CK.NONE:
            raise ValueError("method='analytic' tests the plug-in estimate: use correction='none'")
        from scipy import stats

        df = (math.exp(A[2]) - 1.0) * (math.exp(B[2]) - 1.0)
        if C is not None:
            df *= math.exp(C[2])
        if not df > 0:
            return 1.0
        return float(stats.chi2.sf(2.0 * rows * estimate_nats, df))

    # -- normalisation ------------------------------------------------------
    def _alphabet(self, log_alphabet: float) -> float:
        """|X| as a float, for James–Stein's uniform target."""
        if self.correction == "james-stein" and log_alphabet > _MAX_LOG_ALPHABET:
            raise ValueError(
                "correction='james-stein' needs a countable alphabet: prod(bins) is "
                f"e^{log_alphabet:.0f}; use fewer bins or columns"
            )
        return math.exp(log_alphabet)

    def _log_alphabet(self, X: np.ndarray) -> float:
        d = X.shape[1]
        return self._column_spec(d, 0, d, "x")[4]

    def _log_alphabet_mi(self, X: np.ndarray, Y: np.ndarray) -> float:
        sx, sy = self._mi_specs(X, Y)
        return min(sx[4], sy[4])

    # -- many episodes at once (the run loop's fast path) -------------------------
    def _batch_irf(
        self, measure: str, S: np.ndarray, cols: np.ndarray, scale: np.ndarray, shift: np.ndarray
    ) -> np.ndarray | None:
        """``predictive_information(s, lag=1)`` (``measure="pi"``) or ``entropy(s)``
        of each episode's ``s = S[:, p, cols] * scale + shift``, in one jitted call.

        ``S`` (T, P, D) float64 C-contiguous holds P episodes' sensors, ``cols``
        (int64), ``scale`` and ``shift`` (float64) one entry per used column: the
        caller (:func:`infomotiv.experiments.run`) validated them once. The
        values are those of the public methods bit for bit (the same kernels on
        the same numbers), and the undersampling warning is the same. Returns
        None where this fast path does not apply (a bias correction, circular
        columns, data-adaptive edges, a range wider than a float, or a non-finite
        value, which the public method then reports): the caller then uses the
        public method per episode.
        """
        T, P = S.shape[0], S.shape[1]
        key = (measure, cols.shape[0], T)
        plan = self._batch_plans.get(key)
        if plan is None:
            plan = self._batch_plans[key] = self._batch_plan(measure, cols.shape[0], T)
        if plan is False:
            return None
        kernel, one_d, args, div = plan
        out = np.empty(P)
        if one_d:
            bad = kernel(S, int(cols[0]), float(scale[0]), float(shift[0]), *args, out)
        else:
            bad = kernel(S, cols, scale, shift, *args, out)
        return None if bad else out / div

    def _batch_plan(self, measure: str, d: int, T: int) -> tuple | bool:
        """(kernel, 1-D?, its arguments, divisor) of :meth:`_batch_irf`, or False.

        Made once per (measure, columns, T); warns of undersampling then (a run
        warns once, not once per batch).
        """
        if self._method != CK.NONE or self._range is None or T < 3:
            return False
        spec = self._column_spec(d, 0, d, "s" if measure == "pi" else "x")
        bins, lo, hi = spec[0], spec[1], spec[2]
        if spec[5] is not None or not np.isfinite(hi - lo).all():
            return False
        div = self._divisor(spec[4]) if self.normalise else self._log_base
        b = int(bins[0])
        if measure == "pi":
            self._warn_cells("predictive_information", T - 1, spec[6] ** 2, stacklevel=4)
            if d == 1 and b * b <= 4 * (T - 1) + 4096:  # pi_kernel's dense 1-D branch
                return K.pi_batch_1d, True, (float(lo[0]), float(hi[0]), b), div
            return K.pi_batch, False, (lo, hi, bins, 1), div
        self._warn_cells("entropy", T, spec[6], stacklevel=4)
        if d == 1:  # entropy_kernel's 1-D branch
            return K.entropy_batch_1d, True, (float(lo[0]), float(hi[0]), b), div
        return K.entropy_batch, False, (lo, hi, bins), div
