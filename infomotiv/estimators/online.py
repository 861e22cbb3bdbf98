"""Streaming binned estimator: entropy, MI and one-step PI updated per sample.

The plug-in estimate of a sliding window of the last W samples (or of
exponentially decaying counts) is kept up to date by count bookkeeping: each
new sample adds one count to its cell (and to its pair cell) and the sample that
leaves the window removes one, and the entropies follow from

    H = log n - (1/n) sum_c n_c log n_c,

whose sum changes by two terms per count, so an update costs O(1) whatever the
window. The value after each update is the batch :class:`~.binned.BinnedEstimator`
on the same window (same ``bins``, ``range``, ``base``, ``circular`` and
``correction``), and the local value of the newest sample is the last entry of
the batch estimator's local values on that window:

* ``"entropy"``: h(s_t) = -log p(s_t);
* ``"mi"`` (a sample is a pair (x, y)): i(x_t; y_t) = log p(x_t, y_t) / (p(x_t) p(y_t));
* ``"pi"``: i(s_{t-lag}; s_t) of the newest pair (Zahedi et al. 2013, Eq. 2,
  lag = 1), the window's W samples giving W - lag pairs.

This is the paper's intrinsic reward, made dense: one value per time step.

>>> import numpy as np
>>> from infomotiv.estimators import BinnedEstimator, OnlineBinned
>>> est = OnlineBinned("pi", window=200, bins=10, range=(-1, 1))
>>> local = est.update_many(np.sin(np.arange(500) / 5.0))   # per-step local PI
>>> round(est.value, 6) == round(
...     BinnedEstimator(bins=10, range=(-1, 1)).predictive_information(
...         np.sin(np.arange(300, 500) / 5.0)), 6)
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._validation import check_base, check_choice, check_int, check_real
from . import _online_kernels as K
from .binned import BinnedEstimator, _check_bins, _check_circular, _check_range

__all__ = ["OnlineBinned", "MEASURES", "CORRECTIONS"]

MEASURES = ("entropy", "mi", "pi")
#: corrections the streaming estimator keeps exactly (others need every count)
CORRECTIONS = ("none", "miller-madow")
_CODES = {"entropy": K.ENTROPY, "mi": K.MI, "pi": K.PI}
#: largest count table allocated (cells of the joint alphabet)
MAX_CELLS = 2**26
DEFAULT_WINDOW = 1000


class OnlineBinned:
    """Incremental binned entropy, MI or PI over a sliding window or decaying counts.

    Parameters
    ----------
    measure : {"entropy", "mi", "pi"}
        H(S), I(X;Y) of paired samples (x, y), or I(S_{t-lag}; S_t).
    window : int, optional
        Number of most recent samples the estimate covers (default 1000 unless
        ``half_life`` is given); for ``"pi"`` the window's samples give
        ``window - lag`` pairs.
    half_life : float, optional
        Instead of a window: every count decays by 2**(-1/half_life) per new
        sample (pair), so a sample half_life steps old weighs half as much as
        the newest. Only with ``correction="none"``.
    bins, range, circular :
        As :class:`~.binned.BinnedEstimator`; ``range`` is required (a stream
        has no data-adaptive edges).
    base : 2, "e" or positive float, default 2
        Logarithm base of values and local values.
    normalise : bool, default False
        Divide by the log of the alphabet size as the batch estimator does.
    correction : {"none", "miller-madow"}
        Bias correction of ``value`` (local values are always plug-in).
    lag : int, default 1
        Distance of the PI pair (``"pi"`` only).

    Notes
    -----
    The dimension of a sample is fixed by the first update (a number or a 1-D
    array of d sensors; for ``"mi"`` a pair (x, y) of such). Counts are kept
    densely: the joint alphabet prod(bins) (squared for PI, |X||Y| for MI) must
    not exceed ``MAX_CELLS``. Each entropy's sum of n log n is kept with a
    compensation term, so ``value`` stays within ~1e-14 of the batch estimate
    after any number of updates.
    """

    def __init__(
        self,
        measure: str = "pi",
        window: int | None = None,
        half_life: float | None = None,
        bins: int | Sequence[int] = 30,
        range: tuple[float, float] | Sequence[tuple[float, float]] | None = None,  # noqa: A002
        base: float | str = 2,
        normalise: bool = False,
        correction: str = "none",
        circular: bool | Sequence[bool] = False,
        lag: int = 1,
    ) -> None:
        self.measure = check_choice(measure, "measure", MEASURES)
        self.correction = check_choice(correction, "correction", CORRECTIONS)
        if half_life is not None:
            if window is not None:
                raise ValueError("give window or half_life, not both")
            self.half_life = check_real(half_life, "half_life", minimum=0.0, strict_min=True)
            if correction != "none":
                raise ValueError(
                    "correction='miller-madow' needs whole counts: use a window, not half_life"
                )
            self.window = None
        else:
            self.half_life = None
            w = DEFAULT_WINDOW if window is None else window
            self.window = check_int(w, "window", minimum=2)
        self.lag = check_int(lag, "lag", minimum=1)
        if measure == "pi" and self.window is not None and self.lag >= self.window:
            raise ValueError(f"lag must be < window for 'pi', got lag={lag}, window={self.window}")
        if range is None:
            raise ValueError(
                "range is required: a stream has no data-adaptive edges; give (lo, hi) "
                "or one (lo, hi) per column"
            )
        self.bins, self.range, self.base, self.circular = bins, range, base, circular
        self.normalise = normalise
        self._bins = _check_bins(bins)
        self._range = _check_range(range)
        self._circular = _check_circular(circular)
        pairs = self._range if isinstance(self._range[0], tuple) else (self._range,)
        if any(math.isinf(hi - lo) for lo, hi in pairs):
            raise ValueError("range width hi - lo overflows a float; use a narrower range")
        self._log_base = math.log(check_base(base))
        if not isinstance(normalise, (bool, np.bool_)):
            raise TypeError(f"normalise must be True or False, got {normalise!r}")
        self._dims: tuple[int, int] | None = None
        self._x: np.ndarray | None = None

    # -- set-up at the first sample ------------------------------------------------
    def _batch(self) -> BinnedEstimator:
        return BinnedEstimator(
            bins=self.bins, range=self.range, base=self.base, normalise=self.normalise,
            correction=self.correction, circular=self.circular,
        )  # fmt: skip

    def _setup(self, da: int, db: int) -> None:
        batch = self._batch()
        total = da + db
        if self.measure == "mi":
            sa, sb = batch._mi_specs(np.empty((1, da)), np.empty((1, db)))
            specs = (sa, sb)
        else:
            specs = (batch._column_spec(da, 0, da, "sample"),)
        bins = np.concatenate([s[0] for s in specs]).astype(np.int64)
        lo = np.concatenate([s[1] for s in specs])
        hi = np.concatenate([s[2] for s in specs])
        circ = np.concatenate(
            [s[5] if s[5] is not None else np.zeros(len(s[0]), bool) for s in specs]
        )
        # a circular column is folded onto [0, P) and binned from 0 over one period P
        period = np.where(circ, hi - lo, 0.0)
        spec = np.empty((total, 4))
        spec[:, 0] = lo
        spec[:, 1] = bins / (hi - lo)
        spec[:, 2] = bins - 1.0
        spec[:, 3] = period
        ka = math.prod(int(b) for b in bins[:da])
        kb = math.prod(int(b) for b in bins[da:]) if self.measure == "mi" else ka
        if self.measure == "entropy":
            kb = 1
        cells = ka + (kb + ka * kb if self.measure != "entropy" else 0)
        if cells > MAX_CELLS:
            raise ValueError(
                f"OnlineBinned {self.measure!r}: {cells:,} count cells for these bins and "
                f"{total} column(s); at most {MAX_CELLS:,} (use fewer bins or columns)"
            )
        self._spec = spec
        self._bins_arr = bins
        self._ka, self._kb = ka, kb
        self._log_alpha = min(sa[4], sb[4]) if self.measure == "mi" else specs[0][4]
        self._dims = (da, db)
        self._x = np.empty(total)
        self._scalar = total == 1
        self._tab = np.zeros(cells)
        self._ring = np.zeros((self.window or self.lag) + 1, np.int64)
        self._ist = np.zeros(K.N_INT, np.int64)
        self._fst = np.zeros(K.N_FLOAT)
        self._reset_state()
        self._div = self._divisor()

    def _reset_state(self) -> None:
        ist, fst = self._ist, self._fst
        ist[:] = 0
        fst[:] = 0.0
        ist[K.I_MEASURE] = _CODES[self.measure]
        ist[K.I_LAG] = self.lag
        # a decaying PI keeps only the last lag codes (for the pairs): window = lag
        ist[K.I_WINDOW] = self.window if self.window is not None else self.lag
        ist[K.I_DA] = self._dims[0]
        ist[K.I_KA] = self._ka
        ist[K.I_KB] = self._kb
        ist[K.I_DECAY] = 0 if self.half_life is None else 1
        fst[K.F_INC] = 1.0
        fst[K.F_GROW] = 1.0 if self.half_life is None else 2.0 ** (1.0 / self.half_life)
        self._tab[:] = 0.0

    def reset(self) -> None:
        """Empty the window (the sample dimension is kept)."""
        if self._dims is not None:
            self._reset_state()

    # -- samples -----------------------------------------------------------------
    def _dims_of(self, sample: Any) -> tuple[int, int]:
        if self.measure == "mi":
            try:
                x, y = sample
            except (TypeError, ValueError):
                raise ValueError(f"an 'mi' sample is a pair (x, y), got {sample!r}") from None
            return np.size(x), np.size(y)
        return np.size(sample), 0

    def _fill(self, sample: Any) -> np.ndarray:
        x = self._x
        try:
            # sizes checked: numpy would broadcast one number over every column
            if self.measure == "mi":
                xs, ys = sample
                da = self._dims[0]
                if np.size(xs) != da or np.size(ys) != x.shape[0] - da:
                    raise ValueError
                x[:da] = xs
                x[da:] = ys
            else:
                if np.size(sample) != x.shape[0]:
                    raise ValueError
                x[:] = sample
        except (TypeError, ValueError):
            raise ValueError(self._shape_message(sample)) from None
        return x

    def _shape_message(self, sample: Any) -> str:
        da, db = self._dims
        want = (
            f"a pair (x, y) of {da} and {db} number(s)"
            if self.measure == "mi"
            else (f"{da} number(s)")
        )
        return (
            f"OnlineBinned {self.measure!r}: a sample is {want} (set by the first), got {sample!r}"
        )

    def update(self, sample: Any) -> float:
        """Add one sample; return the local value of the newest sample (pair).

        For ``"pi"`` the first ``lag`` samples complete no pair and return NaN.
        """
        x = self._x
        if x is None:
            self._setup(*self._dims_of(sample))
            x = self._x
        if self._scalar and (sample.__class__ is float or sample.__class__ is np.float64):
            x[0] = sample  # the common case of one sensor, without the generic fill
        else:
            self._fill(sample)
        r = K.update_one(x, self._spec, self._bins_arr, self._ist, self._fst, self._ring, self._tab)
        if r == -math.inf:
            raise ValueError(f"OnlineBinned: sample {sample!r} holds NaN or infinity")
        return r / self._div

    def update_many(self, samples: Any, *, running: bool = False) -> np.ndarray:
        """Add the samples in order; return each one's local value.

        ``samples`` is (n,) or (n, d) (for ``"mi"``: a pair (xs, ys) of such).
        With ``running=True`` each entry is instead the estimate (``value``)
        right after that sample.
        """
        X = self._block(samples)
        if X.shape[0] == 0:
            return np.empty(0)
        out, bad = K.update_many(
            X, self._spec, self._bins_arr, self._ist, self._fst, self._ring, self._tab,
            self.correction == "miller-madow", bool(running),
        )  # fmt: skip
        if bad >= 0:
            raise ValueError(
                f"OnlineBinned: sample {bad} of the block holds NaN or infinity "
                f"(the {bad} samples before it were taken)"
            )
        return out / self._div

    def _block(self, samples: Any) -> np.ndarray:
        if self.measure == "mi":
            try:
                xs, ys = samples
            except (TypeError, ValueError):
                raise ValueError("'mi' samples are a pair (xs, ys) of arrays") from None
            xs, ys = _as_block(xs, "xs"), _as_block(ys, "ys")
            if xs.shape[0] != ys.shape[0]:
                raise ValueError(f"xs and ys differ in length: {xs.shape[0]} != {ys.shape[0]}")
            dims = (xs.shape[1], ys.shape[1])
            X = np.ascontiguousarray(np.hstack([xs, ys]))
        else:
            X = _as_block(samples, "samples")
            dims = (X.shape[1], 0)
        if self._dims is None:
            self._setup(*dims)
        elif dims != self._dims:
            raise ValueError(
                f"OnlineBinned: samples of {dims[0]}"
                + (f" + {dims[1]}" if self.measure == "mi" else "")
                + f" column(s), but the stream has {self._dims[0]}"
                + (f" + {self._dims[1]}" if self.measure == "mi" else "")
            )
        return X

    # -- results -------------------------------------------------------------------
    def _divisor(self) -> float:
        if self.normalise:
            la = self._log_alpha
            return la if la > 0 else math.inf
        return self._log_base

    @property
    def value(self) -> float:
        """The estimate of the current window (NaN before any sample or pair)."""
        if self._dims is None:
            return math.nan
        v = K.value(self._ist, self._fst, self.correction == "miller-madow")
        return v / self._div

    @property
    def n(self) -> float:
        """Samples (pairs, for PI) in the window; with a half-life the total weight,
        sum over ages a of 2^(-a / half_life), the newest sample weighing 1 (the kernel
        keeps the counts in units of its growing increment)."""
        if self._dims is None:
            return 0.0
        return float(self._fst[K.F_U] / self._fst[K.F_INC])

    def __repr__(self) -> str:
        span = f"window={self.window}" if self.half_life is None else f"half_life={self.half_life}"
        return f"OnlineBinned({self.measure!r}, {span}, bins={self.bins!r}, range={self.range!r})"


def _as_block(a: Any, name: str) -> np.ndarray:
    try:
        X = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers, (n,) or (n, d)") from None
    if X.ndim == 1:
        X = X[:, None]
    if X.ndim != 2:
        raise ValueError(f"{name} must be (n,) or (n, d), got shape {X.shape}")
    return np.ascontiguousarray(X)
