"""Jitted kernels of the built-in learners.

Plain functions on contiguous float64 arrays; validation happens in
:mod:`infomotiv.learners.base` before they are called. A batch of PGPE or
random search is a few hundred flops, so numpy's per-call overhead (dozens of
small array operations) would dominate; one compiled call per tell keeps the
learner's cost well below an episode's. No fastmath: NaN/inf from overflowing
rewards must survive to the base class's finiteness check.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def symmetric_pairs(mu, eps):
    """Rows mu + eps[0], mu - eps[0], mu + eps[1], ... for eps of shape (k, n)."""
    k, n = eps.shape
    out = np.empty((2 * k, n))
    for j in range(k):
        for i in range(n):
            out[2 * j, i] = mu[i] + eps[j, i]
            out[2 * j + 1, i] = mu[i] - eps[j, i]
    return out


@njit(cache=True)
def pgpe_update(mu, sigma, eps, rewards, m, b, first, alpha, alpha_sigma, delta, floor):
    """One PGPE batch (see :class:`~infomotiv.learners.pgpe.PGPE` for the equations).

    ``rewards`` are ordered (+1, -1, +2, -2, ...) like the rows built from
    ``eps``. Returns (new_mu, new_sigma, new_m, new_b); inputs are not changed.
    """
    k, n = eps.shape
    # (1) maximal reward, this batch included
    for r in rewards:
        if r > m:
            m = r
    mean_pair = 0.0
    for j in range(k):
        mean_pair += 0.5 * (rewards[2 * j] + rewards[2 * j + 1])
    mean_pair /= k
    # (2) baseline from the first batch
    if first:
        b = mean_pair
    # (3) per-pair coefficients; a vanishing denominator gives a zero step
    c_mu = np.zeros(k)
    c_sigma = np.zeros(k)
    m_b = m - b
    for j in range(k):
        rp = rewards[2 * j]
        rm = rewards[2 * j + 1]
        den = (m - rp) + (m - rm)  # = 2m - r+ - r-, a sum of non-negative terms
        if den != 0.0:
            c_mu[j] = (rp - rm) / den
        if m_b != 0.0:
            c_sigma[j] = (0.5 * (rp + rm) - b) / m_b
    new_mu = np.empty(n)
    new_sigma = np.empty(n)
    for i in range(n):
        s = sigma[i]
        d_mu = 0.0
        d_sigma = 0.0
        for j in range(k):
            e = eps[j, i]
            d_mu += c_mu[j] * e
            d_sigma += c_sigma[j] * (e * e - s * s)
        new_mu[i] = mu[i] + alpha * d_mu / k
        v = s + alpha_sigma * d_sigma / (k * s)
        # like np.maximum: a NaN stays NaN so the caller's finiteness check sees it
        new_sigma[i] = v if (v > floor or v != v) else floor
    # (4) baseline update
    new_b = (1.0 - delta) * b + delta * mean_pair
    return new_mu, new_sigma, m, new_b


@njit(cache=True)
def ars_update(mu, delta, rewards, alpha, top, scale_by_std):
    """One ARS V1 / V1-t step (see :class:`~infomotiv.learners.random_search.RandomSearch`).

    Keeps the ``top`` directions with the largest max(r+, r-) (a stable sort:
    ties keep the sampling order) and returns the new mean; a zero reward
    std with ``scale_by_std`` gives no step.
    """
    k, n = delta.shape
    if top < k:
        score = np.empty(k)
        for j in range(k):
            score[j] = max(rewards[2 * j], rewards[2 * j + 1])
        keep = np.argsort(-score, kind="mergesort")[:top]
    else:
        keep = np.arange(k)
    scale = alpha / top
    if scale_by_std:
        mean = 0.0
        for j in keep:
            mean += rewards[2 * j] + rewards[2 * j + 1]
        mean /= 2 * top
        var = 0.0
        for j in keep:
            var += (rewards[2 * j] - mean) ** 2 + (rewards[2 * j + 1] - mean) ** 2
        std = np.sqrt(var / (2 * top))
        if std == 0.0:
            return mu.copy()
        scale /= std
    step = np.zeros(n)
    for j in keep:
        diff = rewards[2 * j] - rewards[2 * j + 1]
        for i in range(n):
            step[i] += diff * delta[j, i]
    new_mu = np.empty(n)
    for i in range(n):
        new_mu[i] = mu[i] + scale * step[i]
    return new_mu
