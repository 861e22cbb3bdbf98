"""Jitted count bookkeeping of the streaming binned estimator (:mod:`.online`).

The state lives in a handful of plain arrays so one call crosses the
Python/numba boundary cheaply:

* ``spec`` float64 (d, 4): per column lo, w = bins / (hi - lo), bins - 1 and the
  period of a circular column (0.0 for a linear one); ``bins`` int64 (d,);
  the first ``da`` columns form variable A (the sample, the past of a PI pair,
  or X of an MI sample), the rest variable B (Y of an MI sample).
* ``ist`` int64: the integer state, indices below (``I_*``).
* ``fst`` float64: the float state, indices below (``F_*``); each sum
  S = sum_c w_c log w_c of a table is kept with a Neumaier compensation term so
  that millions of O(1) updates do not drift.
* ``ring`` int64 (window + 1,): codes of the samples in the window.
* ``tab`` float64: the count tables A (Ka), B (Kb) and AB (Ka * Kb) end to end.

Counts are exact integers (as floats) in window mode; with a half-life each new
sample (pair) adds ``inc``, which grows by 2**(1 / half_life) per sample, so
older samples weigh less; the tables are rescaled before ``inc`` overflows.
Entropies are scale-free: H = log U - S / U with U the total weight.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._binned_kernels import _XLOGX, _XLOGX_N

ENTROPY, MI, PI = 0, 1, 2

# integer state
I_T, I_MEASURE, I_LAG, I_WINDOW, I_DA, I_KA, I_KB, I_MA, I_MB, I_MAB, I_DECAY = range(11)
N_INT = 11
# float state: (sum, compensation) for A, B, AB; total weight; increment; growth
F_SA, F_CA, F_SB, F_CB, F_SAB, F_CAB, F_U, F_INC, F_GROW = range(9)
N_FLOAT = 9

#: rescale the decaying tables when the increment passes this
_RESCALE = 1e100


@njit(cache=True, inline="always")
def _xlogx(c, decay):
    if decay:
        return c * math.log(c) if c > 0.0 else 0.0
    k = np.int64(c)
    if k < _XLOGX_N:
        return _XLOGX[k]
    return c * math.log(c)


@njit(cache=True, inline="always")
def _acc(fst, i, v):
    """Neumaier-compensated fst[i] += v (fst[i + 1] holds the compensation)."""
    s = fst[i]
    t = s + v
    if abs(s) >= abs(v):
        fst[i + 1] += (s - t) + v
    else:
        fst[i + 1] += (v - t) + s
    fst[i] = t


@njit(cache=True, inline="always")
def _bump(tab, k, dw, fst, si, ist, mi, decay):
    old = tab[k]
    new = old + dw
    if not decay and new < 0.5:
        new = 0.0  # exact zero for an emptied cell
    _acc(fst, si, _xlogx(new, decay) - _xlogx(old, decay))
    tab[k] = new
    if old == 0.0 and new > 0.0:
        ist[mi] += 1
    elif new == 0.0 and old > 0.0:
        ist[mi] -= 1


@njit(cache=True)
def code_of(x, spec, bins, start, stop):
    """Mixed-radix joint bin code of x[start:stop]; -1 if a value is not finite.

    The same bin rule as the batch estimator: k = floor((v - lo) w) clipped to
    [0, bins - 1]; a circular column is first folded onto [0, P) with its wrap
    point mid-bin, as :meth:`BinnedEstimator._prepare` does.
    """
    code = np.int64(0)
    for j in range(start, stop):
        v = x[j]
        if (v - v) != 0.0:
            return np.int64(-1)
        period = spec[j, 3]
        if period > 0.0:
            r = np.mod(v - spec[j, 0] + period / (2 * bins[j]), period)
            if r >= period:
                r = 0.0
            t = r * spec[j, 1]
        else:
            t = (v - spec[j, 0]) * spec[j, 1]
        t = t if t > 0.0 else 0.0
        bm = spec[j, 2]
        t = t if t < bm else bm
        code = code * bins[j] + np.int64(t)
    return code


@njit(cache=True)
def _add(tab, ist, fst, a, b, w):
    """Add weight w (negative: remove) to the cells a of A, b of B and (a, b) of AB."""
    decay = ist[I_DECAY] != 0
    ka = ist[I_KA]
    _bump(tab, a, w, fst, F_SA, ist, I_MA, decay)
    if ist[I_MEASURE] != ENTROPY:
        kb = ist[I_KB]
        _bump(tab, ka + b, w, fst, F_SB, ist, I_MB, decay)
        _bump(tab, ka + kb + a * kb + b, w, fst, F_SAB, ist, I_MAB, decay)
    fst[F_U] += w


@njit(cache=True)
def _rescale(tab, ist, fst):
    """Divide every decaying count by the increment and re-sum S from scratch."""
    inc = fst[F_INC]
    ka = ist[I_KA]
    kb = ist[I_KB] if ist[I_MEASURE] != ENTROPY else 0  # entropy has table A only
    bounds = (0, ka, ka + kb, tab.shape[0])
    fst[F_U] = 0.0
    for t in range(3):
        s = 0.0
        m = 0
        for k in range(bounds[t], bounds[t + 1]):
            v = tab[k] / inc
            if v < 1e-300:
                v = 0.0
            tab[k] = v
            if v > 0.0:
                s += v * math.log(v)
                m += 1
                if t == 0:
                    fst[F_U] += v
        fst[2 * t] = s
        fst[2 * t + 1] = 0.0
        ist[I_MA + t] = m
    fst[F_INC] = 1.0


@njit(cache=True)
def update_one(x, spec, bins, ist, fst, ring, tab):
    """Take one sample x (its A columns, then B's); return the newest local value.

    Returns the local value in nats (NaN while the first PI pair is incomplete),
    or -inf if x holds a non-finite value (nothing is changed then).
    """
    da = ist[I_DA]
    a = code_of(x, spec, bins, 0, da)
    if a < 0:
        return -np.inf
    b = np.int64(0)
    measure = ist[I_MEASURE]
    if measure == MI:
        b = code_of(x, spec, bins, da, x.shape[0])
        if b < 0:
            return -np.inf
    t = ist[I_T]
    window = ist[I_WINDOW]
    size = ring.shape[0]
    decay = ist[I_DECAY] != 0
    w = 1.0
    if decay:
        w = fst[F_INC]
        if w > _RESCALE:
            _rescale(tab, ist, fst)
        fst[F_INC] *= fst[F_GROW]
        w = fst[F_INC]
    lag = ist[I_LAG]
    if measure == PI:
        if t >= lag:
            p = ring[(t - lag) % size]
            _add(tab, ist, fst, p, a, w)
            if not decay and t >= window:
                o = t - window
                _add(tab, ist, fst, ring[o % size], ring[(o + lag) % size], -1.0)
    else:
        _add(tab, ist, fst, a, b, w)
        if not decay and t >= window:
            o = ring[(t - window) % size]
            if measure == MI:
                # the oldest MI sample's B code is kept beside its A code
                _add(tab, ist, fst, o // ist[I_KB], o % ist[I_KB], -1.0)
            else:
                _add(tab, ist, fst, o, 0, -1.0)
    ring[t % size] = a * ist[I_KB] + b if measure == MI else a
    ist[I_T] = t + 1
    return local_newest(ist, fst, tab, a, b, ring)


@njit(cache=True)
def local_newest(ist, fst, tab, a, b, ring):
    """Local value (nats) of the newest sample (pair) against the current tables."""
    u = fst[F_U]
    measure = ist[I_MEASURE]
    if measure == ENTROPY:
        return math.log(u / tab[a])
    ka, kb = ist[I_KA], ist[I_KB]
    if measure == PI:
        t = ist[I_T] - 1
        if t < ist[I_LAG]:
            return np.nan
        p = ring[(t - ist[I_LAG]) % ring.shape[0]]
        return math.log(u * tab[ka + kb + p * kb + a] / (tab[p] * tab[ka + a]))
    return math.log(u * tab[ka + kb + a * kb + b] / (tab[a] * tab[ka + b]))


@njit(cache=True, inline="always")
def _h(s, comp, u, m, mm):
    h = math.log(u) - (s + comp) / u
    if mm:
        h += (m - 1) / (2.0 * u)
    return h


@njit(cache=True)
def value(ist, fst, mm):
    """The window's estimate in nats (Miller-Madow if ``mm``); NaN if empty."""
    u = fst[F_U]
    if u <= 0.0:
        return np.nan
    ha = _h(fst[F_SA], fst[F_CA], u, ist[I_MA], mm)
    if ist[I_MEASURE] == ENTROPY:
        return ha if mm or ha > 0.0 else 0.0
    hb = _h(fst[F_SB], fst[F_CB], u, ist[I_MB], mm)
    hab = _h(fst[F_SAB], fst[F_CAB], u, ist[I_MAB], mm)
    i = ha + hb - hab
    return i if mm or i > 0.0 else 0.0


@njit(cache=True)
def update_many(X, spec, bins, ist, fst, ring, tab, mm, running):
    """Take the rows of X in order; per row its local value, or with ``running``
    the estimate after it. Stops at a non-finite row: returns (out, index of
    that row), index -1 when every row was taken."""
    n = X.shape[0]
    out = np.empty(n)
    for i in range(n):
        r = update_one(X[i], spec, bins, ist, fst, ring, tab)
        if r == -np.inf:
            return out, i
        out[i] = value(ist, fst, mm) if running else r
    return out, -1
