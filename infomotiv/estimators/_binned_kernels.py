"""Jitted kernels of the binned (plug-in) estimator.

Plain functions on contiguous float64/int64 arrays; all validation happens in
:mod:`infomotiv.estimators.binned` before they are called. Results are in nats.

Binning rule (documented in the estimator): with ``w = bins / (hi - lo)``,
``k = floor((v - lo) * w)`` clipped to ``[0, bins - 1]``; so ``v == hi`` falls in
the last bin and values outside ``[lo, hi]`` in the edge bins. A column with
``hi == lo`` puts everything in bin 0.

Joint codes of several columns are mixed-radix numbers. When their alphabet
would overflow int64 the codes seen so far are re-ranked to 0..u-1 (u <= n),
which keeps counts exact without ever allocating ``prod(bins)`` cells.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._correction_kernels import entropy_of_counts

# Largest alphabet for which mixed-radix codes are formed without re-ranking.
_CODE_LIMIT = 1 << 62

# k log k for small counts: a table look-up is several times cheaper than a log,
# and counts are small in the tables of short episodes.
_XLOGX_N = 4096
_XLOGX = np.array([0.0] + [k * np.log(k) for k in range(1, _XLOGX_N)])


@njit(cache=True, inline="always")
def _xlogx(c):
    if c < _XLOGX_N:
        return _XLOGX[c]
    return c * np.log(c)


@njit(cache=True)
def dense_limit(n):
    """Largest alphabet counted with a dense array for n samples: O(n) memory."""
    return 4 * n + 4096


@njit(cache=True)
def column_ranges(X):
    """Per-column min and max of X (n, d)."""
    n, d = X.shape
    lo = X[0].copy()
    hi = X[0].copy()
    for i in range(1, n):
        for j in range(d):
            v = X[i, j]
            if v < lo[j]:
                lo[j] = v
            elif v > hi[j]:
                hi[j] = v
    return lo, hi


@njit(cache=True, inline="always")
def _bin_index(v, lo, w, bm):
    """floor((v - lo) * w) clipped to [0, bm]; branch-free so loops stay tight."""
    t = (v - lo) * w
    t = t if t > 0.0 else 0.0  # below the range, and w == 0 (constant column)
    t = t if t < bm else bm  # v >= hi; compared as float, before any int overflow
    return np.int64(t)


@njit(cache=True, inline="always")
def _not_finite(v):
    # v - v is 0.0 for every finite v and NaN for NaN and +-inf.
    return (v - v) != 0.0


@njit(cache=True)
def rerank(codes):
    """Map codes to dense ranks 0..u-1 preserving order; returns (ranks, u)."""
    n = codes.shape[0]
    order = np.argsort(codes, kind="mergesort")
    ranks = np.empty(n, np.int64)
    u = 0
    prev = codes[order[0]]
    for i in range(n):
        c = codes[order[i]]
        if c != prev:
            u += 1
            prev = c
        ranks[order[i]] = u
    return ranks, u + 1


@njit(cache=True)
def joint_codes(X, cols, lo, hi, bins):
    """Joint bin codes of the columns ``cols`` of X; returns (codes, alphabet).

    ``lo``, ``hi``, ``bins`` are indexed like ``cols`` (one entry per used column).
    The alphabet is prod(bins) unless re-ranking was needed, then the number of
    distinct codes (an upper bound on any count index either way). ``bad``
    counts non-finite entries (the caller reports them; codes are then junk).
    """
    n = X.shape[0]
    codes = np.zeros(n, np.int64)
    K = np.int64(1)
    bad = 0
    for m in range(cols.shape[0]):
        j = cols[m]
        b = np.int64(bins[m])
        if K > _CODE_LIMIT // b:
            codes, K = rerank(codes)
        span = hi[m] - lo[m]
        w = b / span if span > 0 else 0.0
        bm = b - 1.0
        l0 = lo[m]
        for i in range(n):
            v = X[i, j]
            bad += _not_finite(v)
            codes[i] = codes[i] * b + _bin_index(v, l0, w, bm)
        K *= b
    return codes, K, bad


@njit(cache=True, inline="always")
def _xlogx_sum_dense(counts):
    s = 0.0
    for c in counts:
        s += _xlogx(c)
    return s


@njit(cache=True)
def _xlogx_sum_sorted(codes):
    srt = np.sort(codes)
    s = 0.0
    run = 1
    for i in range(1, srt.shape[0]):
        if srt[i] == srt[i - 1]:
            run += 1
        else:
            s += _xlogx(run)
            run = 1
    s += _xlogx(run)
    return s


@njit(cache=True)
def count_xlogx(codes, K):
    """sum_c n_c log n_c over the code counts (dense O(n) or sort-based)."""
    n = codes.shape[0]
    if K <= dense_limit(n):
        counts = np.zeros(K, np.int64)
        for c in codes:
            counts[c] += 1
        return _xlogx_sum_dense(counts)
    return _xlogx_sum_sorted(codes)


@njit(cache=True)
def entropy_of_codes(codes, K):
    """Plug-in entropy H = log n - (1/n) sum_c n_c log n_c, in nats."""
    n = codes.shape[0]
    return _clamp0(np.log(n) - count_xlogx(codes, K) / n)


@njit(cache=True)
def pair_codes(a, Ka, b, Kb):
    """Joint codes of two code sequences; returns (codes, alphabet)."""
    if Ka > _CODE_LIMIT // Kb:
        a, Ka = rerank(a)
        b, Kb = rerank(b)
        if Ka > _CODE_LIMIT // Kb:  # pragma: no cover - needs n > 2**31
            raise ValueError("joint alphabet too large")
    return a * Kb + b, Ka * Kb


@njit(cache=True)
def mi_of_codes(a, Ka, b, Kb):
    """Plug-in I(A;B) = H(A) + H(B) - H(A,B) of two code sequences, in nats."""
    ab, Kab = pair_codes(a, Ka, b, Kb)
    n = a.shape[0]
    # H(A)+H(B)-H(AB) = log n + (s_ab - s_a - s_b)/n; one log n cancels.
    s = count_xlogx(ab, Kab) - count_xlogx(a, Ka) - count_xlogx(b, Kb)
    return _clamp0(np.log(n) + s / n)


@njit(cache=True, inline="always")
def _clamp0(v):
    # Plug-in MI is >= 0 exactly; only rounding in log n - ... can dip below.
    return v if v > 0.0 else 0.0


@njit(cache=True)
def entropy_kernel(X, cols, lo, hi, bins):
    """Plug-in H(X) in nats; NaN if X has a non-finite entry."""
    if X.shape[1] == 1:
        return _entropy_1d(X[:, 0], lo[0], hi[0], np.int64(bins[0]))
    codes, K, bad = joint_codes(X, cols, lo, hi, bins)
    if bad:
        return np.nan
    return entropy_of_codes(codes, K)


@njit(cache=True)
def _entropy_1d(x, lo, hi, b):
    n = x.shape[0]
    span = hi - lo
    w = b / span if span > 0 else 0.0
    bm = b - 1.0
    counts = np.zeros(b, np.int64)
    bad = 0
    for i in range(n):
        v = x[i]
        bad += _not_finite(v)
        counts[_bin_index(v, lo, w, bm)] += 1
    if bad:
        return np.nan
    return _clamp0(np.log(n) - _xlogx_sum_dense(counts) / n)


@njit(cache=True)
def mi_kernel(X, xcols, xlo, xhi, xbins, Y, ycols, ylo, yhi, ybins):
    """Plug-in I(X;Y) in nats; NaN if X or Y has a non-finite entry."""
    a, Ka, bad_a = joint_codes(X, xcols, xlo, xhi, xbins)
    b, Kb, bad_b = joint_codes(Y, ycols, ylo, yhi, ybins)
    if bad_a or bad_b:
        return np.nan
    return mi_of_codes(a, Ka, b, Kb)


@njit(cache=True)
def pi_kernel(S, lo, hi, bins, lag):
    """Plug-in I(S_t ; S_{t+lag}) in nats; NaN if S has a non-finite entry.

    When the joint alphabet of (S_t, S_{t+lag}) is small the pairs are counted
    in one dense table, whose row and column sums are the two marginals, so
    each sample costs one increment; a single column is binned in the same pass.
    """
    T, d = S.shape
    n = T - lag
    if d == 1:
        b = np.int64(bins[0])
        if b * b <= dense_limit(n):
            return _pi_1d_dense(S[:, 0], lo[0], hi[0], b, lag)
    cols = np.arange(d)
    codes, K, bad = joint_codes(S, cols, lo, hi, bins)
    if bad:
        return np.nan
    if K <= _CODE_LIMIT // K and K * K <= dense_limit(n):
        joint = np.zeros(K * K, np.int64)
        for t in range(n):
            joint[codes[t] * K + codes[t + lag]] += 1
        return _mi_of_dense_table(joint, K, n)
    return mi_of_codes(codes[:n], K, codes[lag:], K)


@njit(cache=True)
def _mi_of_dense_table(joint, K, n):
    """I(A;B) in nats from a dense K x K table of pair counts (row = A)."""
    return _mi_of_rect_table(joint, K, K, n)


@njit(cache=True)
def _pi_1d_lag1(s, lo, hi, b):
    """:func:`_pi_1d_dense` for lag 1 (compiled alone by the run loop's fast path)."""
    T = s.shape[0]
    span = hi - lo
    w = b / span if span > 0 else 0.0
    bm = b - 1.0
    joint = np.zeros(b * b, np.int64)
    bad = 0
    first = _bin_index(s[0], lo, w, bm)
    prev = first
    bad += _not_finite(s[0])
    for t in range(1, T):
        v = s[t]
        bad += _not_finite(v)
        c = _bin_index(v, lo, w, bm)
        joint[prev * b + c] += 1
        prev = c
    if bad:
        return np.nan
    return _mi_of_lag1_table(joint, b, T - 1, first, prev)


@njit(cache=True, inline="always")
def _mi_of_lag1_table(joint, b, n, first, last):
    """:func:`_mi_of_rect_table` of the lag-1 pair table of one series whose
    first and last samples fell in bins ``first`` and ``last``: the column
    sums (counts of s_1..s_n) are the row sums (counts of s_0..s_{n-1}) with
    the first sample taken out and the last put in, so the table is read once
    for its rows and cells only. The same integers summed in the same order:
    the same bits as _mi_of_rect_table."""
    s_ab = 0.0
    s_a = 0.0
    rows = np.empty(b, np.int64)
    for i in range(b):
        row = 0
        base = i * b
        for j in range(b):
            c = joint[base + j]
            row += c
            if c > 1:  # 0 log 0 = 1 log 1 = 0: adding them changes no bit of the sum
                s_ab += _xlogx(c)
        rows[i] = row
        if row > 1:
            s_a += _xlogx(row)
    s_b = 0.0
    for j in range(b):
        s_b += _xlogx(rows[j] - (j == first) + (j == last))
    return _clamp0(np.log(n) + (s_ab - s_a - s_b) / n)


@njit(cache=True)
def _pi_1d_dense(s, lo, hi, b, lag):
    if lag == 1:
        return _pi_1d_lag1(s, lo, hi, b)
    T = s.shape[0]
    n = T - lag
    span = hi - lo
    w = b / span if span > 0 else 0.0
    bm = b - 1.0
    joint = np.zeros(b * b, np.int64)
    bad = 0
    ring = np.empty(lag, np.int64)
    for t in range(lag):
        bad += _not_finite(s[t])
        ring[t] = _bin_index(s[t], lo, w, bm)
    for t in range(lag, T):
        v = s[t]
        bad += _not_finite(v)
        c = _bin_index(v, lo, w, bm)
        k = t % lag
        joint[ring[k] * b + c] += 1
        ring[k] = c
    if bad:
        return np.nan
    return _mi_of_dense_table(joint, b, n)


# -- counts, corrections, local values and surrogates (issue 7) ------------------------------
@njit(cache=True)
def dense_codes(codes, K):
    """Codes usable as indices of a dense count array: (codes, alphabet bound)."""
    if K <= dense_limit(codes.shape[0]):
        return codes, K
    return rerank(codes)


@njit(cache=True)
def nonzero_counts(codes, K):
    """The non-zero counts of the codes, in code order."""
    d, Kd = dense_codes(codes, K)
    counts = np.zeros(Kd, np.int64)
    for c in d:
        counts[c] += 1
    m = 0
    for c in counts:
        if c > 0:
            m += 1
    out = np.empty(m, np.int64)
    m = 0
    for c in counts:
        if c > 0:
            out[m] = c
            m += 1
    return out


@njit(cache=True)
def corrected_entropy_of_codes(codes, K, alphabet, method):
    """Entropy (nats) of codes with a bias correction; ``alphabet`` = true |X|."""
    return entropy_of_counts(nonzero_counts(codes, K), codes.shape[0], alphabet, method)


@njit(cache=True)
def corrected_mi_of_codes(a, Ka, b, Kb, alpha_a, alpha_b, method):
    """I(A;B) = H(A) + H(B) - H(A,B), each entropy with the same correction."""
    ab, Kab = pair_codes(a, Ka, b, Kb)
    return (
        corrected_entropy_of_codes(a, Ka, alpha_a, method)
        + corrected_entropy_of_codes(b, Kb, alpha_b, method)
        - corrected_entropy_of_codes(ab, Kab, alpha_a * alpha_b, method)
    )


@njit(cache=True)
def cmi_of_codes(a, Ka, b, Kb, c, Kc):
    """Plug-in I(A;B|C) = H(A,C) + H(B,C) - H(A,B,C) - H(C), in nats."""
    ac, Kac = pair_codes(a, Ka, c, Kc)
    bc, Kbc = pair_codes(b, Kb, c, Kc)
    abc, Kabc = pair_codes(a, Ka, bc, Kbc)
    n = a.shape[0]
    s = count_xlogx(abc, Kabc) + count_xlogx(c, Kc) - count_xlogx(ac, Kac) - count_xlogx(bc, Kbc)
    return _clamp0(s / n)


@njit(cache=True)
def corrected_cmi_of_codes(a, Ka, b, Kb, c, Kc, alpha_a, alpha_b, alpha_c, method):
    ac, Kac = pair_codes(a, Ka, c, Kc)
    bc, Kbc = pair_codes(b, Kb, c, Kc)
    abc, Kabc = pair_codes(a, Ka, bc, Kbc)
    return (
        corrected_entropy_of_codes(ac, Kac, alpha_a * alpha_c, method)
        + corrected_entropy_of_codes(bc, Kbc, alpha_b * alpha_c, method)
        - corrected_entropy_of_codes(abc, Kabc, alpha_a * alpha_b * alpha_c, method)
        - corrected_entropy_of_codes(c, Kc, alpha_c, method)
    )


@njit(cache=True)
def _counts_at(codes, K):
    """For each sample, the count of its code."""
    d, Kd = dense_codes(codes, K)
    counts = np.zeros(Kd, np.int64)
    for c in d:
        counts[c] += 1
    out = np.empty(codes.shape[0], np.int64)
    for i in range(codes.shape[0]):
        out[i] = counts[d[i]]
    return out


@njit(cache=True)
def local_entropy_of_codes(codes, K):
    """h(x_i) = -log p(x_i), nats; the mean is the plug-in entropy."""
    n = codes.shape[0]
    ca = _counts_at(codes, K)
    out = np.empty(n)
    for i in range(n):
        out[i] = np.log(n / ca[i])
    return out


@njit(cache=True)
def local_mi_of_codes(a, Ka, b, Kb):
    """i(x_i; y_i) = log p(x_i, y_i) / (p(x_i) p(y_i)), nats; mean = plug-in MI."""
    n = a.shape[0]
    ab, Kab = pair_codes(a, Ka, b, Kb)
    ca, cb, cab = _counts_at(a, Ka), _counts_at(b, Kb), _counts_at(ab, Kab)
    out = np.empty(n)
    for i in range(n):
        out[i] = np.log(n * cab[i] / (ca[i] * cb[i]))
    return out


@njit(cache=True)
def local_cmi_of_codes(a, Ka, b, Kb, c, Kc):
    """i(x;y|z) = log p(x,y,z) p(z) / (p(x,z) p(y,z)), nats; mean = plug-in CMI."""
    n = a.shape[0]
    ac, Kac = pair_codes(a, Ka, c, Kc)
    bc, Kbc = pair_codes(b, Kb, c, Kc)
    abc, Kabc = pair_codes(a, Ka, bc, Kbc)
    cc, cac, cbc, cabc = (
        _counts_at(c, Kc),
        _counts_at(ac, Kac),
        _counts_at(bc, Kbc),
        _counts_at(abc, Kabc),
    )
    out = np.empty(n)
    for i in range(n):
        out[i] = np.log(cabc[i] * cc[i] / (cac[i] * cbc[i]))
    return out


@njit(cache=True, parallel=True)
def mi_null(a, Ka, b, Kb, perms):
    """Plug-in I(A; B[perm]) for each row of ``perms``; rows run in parallel.

    With a small joint alphabet each surrogate is one pass into a dense table.
    """
    a, Ka = dense_codes(a, Ka)
    b, Kb = dense_codes(b, Kb)
    m, n = perms.shape
    out = np.empty(m)
    if Ka <= _CODE_LIMIT // Kb and Ka * Kb <= dense_limit(n):
        for r in prange(m):
            joint = np.zeros(Ka * Kb, np.int64)
            perm = perms[r]
            for i in range(n):
                joint[a[i] * Kb + b[perm[i]]] += 1
            out[r] = _mi_of_rect_table(joint, Ka, Kb, n)
        return out
    for r in prange(m):
        out[r] = mi_of_codes(a, Ka, b[perms[r]], Kb)
    return out


@njit(cache=True, inline="always")
def _mi_of_rect_table(joint, Ka, Kb, n):
    """I(A;B) in nats from a dense Ka x Kb table of pair counts (row = A)."""
    s_ab = 0.0
    s_a = 0.0
    col = np.zeros(Kb, np.int64)
    for i in range(Ka):
        row = 0
        base = i * Kb
        for j in range(Kb):
            c = joint[base + j]
            row += c
            col[j] += c
            if c > 1:  # 0 log 0 = 1 log 1 = 0: adding them changes no bit of the sum
                s_ab += _xlogx(c)
        if row > 1:
            s_a += _xlogx(row)
    return _clamp0(np.log(n) + (s_ab - s_a - _xlogx_sum_dense(col)) / n)


@njit(cache=True, parallel=True)
def cmi_null(a, Ka, b, Kb, c, Kc, perms):
    """Plug-in I(A; B[perm] | C) for each row of ``perms``, in parallel."""
    m = perms.shape[0]
    out = np.empty(m)
    for r in prange(m):
        out[r] = cmi_of_codes(a, Ka, b[perms[r]], Kb, c, Kc)
    return out


@njit(cache=True)
def column_codes(X, lo, hi, bins):
    """Per-column bin indices (n, d) of X and the count of non-finite entries."""
    n, d = X.shape
    out = np.empty((n, d), np.int64)
    bad = 0
    for j in range(d):
        b = np.int64(bins[j])
        span = hi[j] - lo[j]
        w = b / span if span > 0 else 0.0
        bm = b - 1.0
        for i in range(n):
            v = X[i, j]
            bad += _not_finite(v)
            out[i, j] = _bin_index(v, lo[j], w, bm)
    return out, bad


@njit(cache=True)
def embed_codes(C, bins, start, length, count):
    """Joint codes of the blocks C[start+t : start+t+length, :], t < count.

    The mixed-radix code runs over the block's rows (oldest first) and, within a
    row, over the columns; re-ranked whenever the alphabet would overflow.
    """
    d = C.shape[1]
    codes = np.zeros(count, np.int64)
    K = np.int64(1)
    for r in range(length):
        for j in range(d):
            b = np.int64(bins[j])
            if K > _CODE_LIMIT // b:
                codes, K = rerank(codes)
            for t in range(count):
                codes[t] = codes[t] * b + C[start + t + r, j]
            K *= b
    return codes, K


# -- many episodes in one call (the run loop's fast path, issue 24) ------------------------
# Each episode's columns are mapped affinely (v * scale + shift, as the run loop's
# numpy code does it) into a scratch (T, d) array that goes through the very kernel
# the public API uses for that input, so the numbers are the API's, bit for bit.
# The 1-D dense variants compile only the one-column code (a fraction of the
# general kernels' compile time); the caller picks them where pi_kernel and
# entropy_kernel would take that branch themselves.
@njit(cache=True)
def _episode_columns(S, p, cols, scale, shift, x):
    T = S.shape[0]
    for t in range(T):
        for j in range(cols.shape[0]):
            x[t, j] = S[t, p, cols[j]] * scale[j] + shift[j]


@njit(cache=True)
def pi_batch_1d(S, col, scale, shift, lo, hi, b, out):
    """:func:`_pi_1d_dense` at lag 1 of column ``col`` of each episode p of S
    (T, P, D); returns the number of NaN results (non-finite input)."""
    T, P = S.shape[0], S.shape[1]
    x = np.empty(T)
    bad = 0
    for p in range(P):
        for t in range(T):
            x[t] = S[t, p, col] * scale + shift
        v = _pi_1d_lag1(x, lo, hi, b)
        bad += v != v
        out[p] = v
    return bad


@njit(cache=True)
def entropy_batch_1d(S, col, scale, shift, lo, hi, b, out):
    """:func:`_entropy_1d` of column ``col`` of each episode p of S (T, P, D);
    returns the number of NaN results."""
    T, P = S.shape[0], S.shape[1]
    x = np.empty(T)
    bad = 0
    for p in range(P):
        for t in range(T):
            x[t] = S[t, p, col] * scale + shift
        v = _entropy_1d(x, lo, hi, b)
        bad += v != v
        out[p] = v
    return bad


@njit(cache=True)
def pi_batch(S, cols, scale, shift, lo, hi, bins, lag, out):
    """:func:`pi_kernel` of the columns ``cols`` of each episode of S (T, P, D);
    returns the number of NaN results."""
    x = np.empty((S.shape[0], cols.shape[0]))
    bad = 0
    for p in range(S.shape[1]):
        _episode_columns(S, p, cols, scale, shift, x)
        v = pi_kernel(x, lo, hi, bins, lag)
        bad += v != v
        out[p] = v
    return bad


@njit(cache=True)
def entropy_batch(S, cols, scale, shift, lo, hi, bins, out):
    """:func:`entropy_kernel` of the columns ``cols`` of each episode of S (T, P, D);
    returns the number of NaN results."""
    x = np.empty((S.shape[0], cols.shape[0]))
    idx = np.arange(cols.shape[0])
    bad = 0
    for p in range(S.shape[1]):
        _episode_columns(S, p, cols, scale, shift, x)
        v = entropy_kernel(x, idx, lo, hi, bins)
        bad += v != v
        out[p] = v
    return bad
