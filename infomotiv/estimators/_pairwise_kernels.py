"""Jitted fast path of the "pairwise" estimator with the binned inner estimator.

The whole sum over sensor pairs runs in one call. Every column is binned
once; a pair's joint code is ``code_k * b + code_l``, the same mixed-radix code
:func:`~infomotiv.estimators._binned_kernels.joint_codes` forms for the two
columns, and each pair's value is computed by the same kernels as the binned
estimator, so the sum equals the loop over pairs with ``BinnedEstimator``.
Results are in nats.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._binned_kernels import (
    _CODE_LIMIT,
    _mi_of_dense_table,
    column_codes,
    column_ranges,
    dense_limit,
    entropy_of_codes,
    mi_of_codes,
)

__all__ = ["column_ranges", "pairwise_entropy", "pairwise_mi", "pairwise_pi"]


@njit(cache=True)
def _code_rows(X, lo, hi, b):
    """Bin index of every entry of X (n, d) by the binned estimator's
    :func:`~infomotiv.estimators._binned_kernels.column_codes` (``b`` bins per
    column, edges lo[j], hi[j]), as a (d, n) array: a pair reads two rows."""
    codes, _ = column_codes(X, lo, hi, np.full(X.shape[1], np.int64(b)))
    return np.ascontiguousarray(codes.T)


@njit(cache=True)
def _pair(C, k, l, b):
    return C[k] * b + C[l]


@njit(cache=True)
def pairwise_entropy(X, pairs, lo, hi, b):
    """sum over pairs (k, l) of the plug-in H(X_k, X_l), in nats."""
    C = _code_rows(X, lo, hi, b)
    bb = np.int64(b)
    s = 0.0
    for u in range(pairs.shape[0]):
        s += entropy_of_codes(_pair(C, pairs[u, 0], pairs[u, 1], bb), bb * bb)
    return s


@njit(cache=True)
def pairwise_mi(X, Y, pairs, xlo, xhi, bx, ylo, yhi, by):
    """sum over pairs of the plug-in I((X_k, X_l) ; (Y_k, Y_l)), in nats."""
    CX = _code_rows(X, xlo, xhi, bx)
    CY = _code_rows(Y, ylo, yhi, by)
    kx = np.int64(bx)
    ky = np.int64(by)
    s = 0.0
    for u in range(pairs.shape[0]):
        k = pairs[u, 0]
        l = pairs[u, 1]
        s += mi_of_codes(_pair(CX, k, l, kx), kx * kx, _pair(CY, k, l, ky), ky * ky)
    return s


@njit(cache=True)
def pairwise_pi(S, pairs, lo, hi, b, lag):
    """sum over pairs of the plug-in I((S_k, S_l)(t) ; (S_k, S_l)(t + lag)), in nats.

    Each pair's value is that of ``pi_kernel`` on the two columns: a dense
    K x K table of code pairs, or the sort-based count. Both sum the same
    n log n terms in code order, so they agree to the last bit, and the table
    is used up to a larger size than ``pi_kernel`` uses it, while zeroing and
    scanning its K^2 cells (~2 ns each) is cheaper than the three sorts of n
    codes a pair otherwise costs (~4 n log2 n).
    """
    T = S.shape[0]
    n = T - lag
    C = _code_rows(S, lo, hi, b)
    bb = np.int64(b)
    K = bb * bb
    lg = 0
    m = n
    while m > 0:
        m >>= 1
        lg += 1
    dense = K <= _CODE_LIMIT // K and K * K <= max(dense_limit(n), 4 * n * lg)
    joint = np.zeros(K * K if dense else 1, np.int64)
    s = 0.0
    for u in range(pairs.shape[0]):
        codes = _pair(C, pairs[u, 0], pairs[u, 1], bb)
        if dense:
            joint[:] = 0
            for t in range(n):
                joint[codes[t] * K + codes[t + lag]] += 1
            s += _mi_of_dense_table(joint, K, n)
        else:
            s += mi_of_codes(codes[:n], K, codes[lag:], K)
    return s
