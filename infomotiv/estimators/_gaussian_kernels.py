"""Jitted kernels of the linear-Gaussian estimator: surrogate cross-covariances.

A surrogate reorders the rows of one variable B; every covariance block that
does not involve B is unchanged, so a surrogate costs one cross-moment of the
reordered B with the other (centred) columns, O(N d_B d_M).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

__all__ = ["permuted_cross"]


@njit(cache=True, parallel=True)
def permuted_cross(B, M, perms):
    """(n, d_B, d_M): (1/N) sum_t B[perm[t]]^T M[t] for each row ``perm`` of perms.

    B (N, d_B) and M (N, d_M) are centred; perms (n, N) int64 row orders.
    """
    n, N = perms.shape
    dB = B.shape[1]
    dM = M.shape[1]
    out = np.zeros((n, dB, dM))
    for r in prange(n):
        acc = np.zeros((dB, dM))
        for t in range(N):
            p = perms[r, t]
            for i in range(dB):
                b = B[p, i]
                for j in range(dM):
                    acc[i, j] += b * M[t, j]
        for i in range(dB):
            for j in range(dM):
                out[r, i, j] = acc[i, j] / N
    return out
