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
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._validation import check_base, check_int, check_real
from . import _binned_kernels as K
from .base import Estimator

__all__ = ["BinnedEstimator"]


def _check_bins(bins: Any) -> tuple[int, ...] | int:
    if isinstance(bins, (list, tuple, np.ndarray)):
        if len(bins) == 0:
            raise ValueError("bins must be a positive integer or a non-empty sequence of them")
        return tuple(check_int(b, f"bins[{i}]", minimum=1) for i, b in enumerate(bins))
    return check_int(bins, "bins", minimum=1)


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
        H(X) by log|X|, I(X;Y) by log min(|X|, |Y|), PI by log|S|, where |X| is
        the number of joint bins of X's columns (prod of their ``bins``). The
        ratio is unit-free: ``base`` does not change it.

    Notes
    -----
    Bin index of v in a column: ``k = floor((v - lo) * (bins / (hi - lo)))``,
    clipped to [0, bins - 1]. Joint entropies use mixed-radix joint bin codes;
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
    ) -> None:
        self.bins = bins
        self.range = range
        self.base = base
        self.normalise = normalise
        self._bins = _check_bins(bins)
        self._range = _check_range(range)
        check_base(base)
        if not isinstance(normalise, (bool, np.bool_)):
            raise TypeError(f"normalise must be True or False, got {normalise!r}")
        self._spec_cache: dict[tuple[int, int], tuple] = {}

    # -- per-column specification ---------------------------------------------
    def _column_spec(self, d: int, offset: int, total: int, what: str):
        """(bins, lo, hi) arrays for ``d`` columns starting at ``offset`` of a
        per-column specification meant for ``total`` columns (lo/hi None when
        data-adaptive)."""
        key = (d, offset, total)
        hit = self._spec_cache.get(key)
        if hit is not None:
            return hit
        bins = self._bins
        if isinstance(bins, tuple):
            if len(bins) == total:
                b = bins[offset : offset + d]
            elif len(bins) == d:
                b = bins
            else:
                raise ValueError(
                    f"bins has {len(bins)} entries but {what} has {d} column(s)"
                    + (f" ({total} in all)" if total != d else "")
                )
        else:
            b = (bins,) * d
        rng = self._range
        if rng is None:
            lo = hi = None
        elif isinstance(rng[0], tuple):
            if len(rng) == total:
                r = rng[offset : offset + d]
            elif len(rng) == d:
                r = rng
            else:
                raise ValueError(
                    f"range has {len(rng)} pairs but {what} has {d} column(s)"
                    + (f" ({total} in all)" if total != d else "")
                )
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
        )
        self._spec_cache[key] = spec
        return spec

    def _edges(self, X: np.ndarray, spec) -> tuple[np.ndarray, np.ndarray]:
        if spec[1] is not None:
            return spec[1], spec[2]
        return K.column_ranges(X)

    # -- hooks ----------------------------------------------------------------
    def _entropy(self, X: np.ndarray) -> float:
        d = X.shape[1]
        spec = self._column_spec(d, 0, d, "x")
        lo, hi = self._edges(X, spec)
        return K.entropy_kernel(X, spec[3], lo, hi, spec[0])

    def _mi_specs(self, X: np.ndarray, Y: np.ndarray):
        dx, dy = X.shape[1], Y.shape[1]
        return (
            self._column_spec(dx, 0, dx + dy, "x"),
            self._column_spec(dy, dx, dx + dy, "y"),
        )

    def _mutual_information(self, X: np.ndarray, Y: np.ndarray) -> float:
        sx, sy = self._mi_specs(X, Y)
        xlo, xhi = self._edges(X, sx)
        ylo, yhi = self._edges(Y, sy)
        return K.mi_kernel(X, sx[3], xlo, xhi, sx[0], Y, sy[3], ylo, yhi, sy[0])

    def _predictive_information(self, S: np.ndarray, lag: int) -> float:
        d = S.shape[1]
        spec = self._column_spec(d, 0, d, "s")
        lo, hi = self._edges(S, spec)
        return K.pi_kernel(S, lo, hi, spec[0], lag)

    # -- normalisation ------------------------------------------------------
    def _log_alphabet(self, X: np.ndarray) -> float:
        d = X.shape[1]
        return self._column_spec(d, 0, d, "x")[4]

    def _log_alphabet_mi(self, X: np.ndarray, Y: np.ndarray) -> float:
        sx, sy = self._mi_specs(X, Y)
        return min(sx[4], sy[4])
