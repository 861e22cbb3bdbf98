"""Coupled linear-Gaussian AR(1) processes with a closed-form transfer entropy.

Shared by ``tests/test_ksg_depth.py`` and ``benchmarks/bench_ksg_depth.py``
(plain numpy / scipy, independent of the estimators under test).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_discrete_lyapunov

BURN_IN = 200


def coupled_ar(T: int, a: float, b: float, c: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(source Y, target X) of X_{t+1} = a X_t + c Y_t + e, Y_{t+1} = b Y_t + e'
    with independent unit Gaussian noises, after a burn-in of BURN_IN steps."""
    rng = np.random.default_rng(seed)
    e = rng.normal(size=(T + BURN_IN, 2))
    x = np.zeros(T + BURN_IN)
    y = np.zeros(T + BURN_IN)
    for t in range(T + BURN_IN - 1):
        x[t + 1] = a * x[t] + c * y[t] + e[t, 0]
        y[t + 1] = b * y[t] + e[t, 1]
    return y[BURN_IN:], x[BURN_IN:]


def ar_transfer_entropy(a: float, b: float, c: float) -> float:
    """TE_{Y->X} (k = l = 1, lag 1) in nats: 1/2 log(Var(X'|X) / Var(X'|X, Y)).

    S, the stationary covariance of (X, Y), solves S = M S M^T + I; then
    Var(X') = (M S M^T)_00 + 1, Cov(X', X) = (M S)_00 and Var(X'|X, Y) = 1.
    """
    M = np.array([[a, c], [0.0, b]])
    S = solve_discrete_lyapunov(M, np.eye(2))
    var_next = (M @ S @ M.T)[0, 0] + 1.0
    return 0.5 * float(np.log(var_next - (M @ S)[0, 0] ** 2 / S[0, 0]))
