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


#: ``shaping`` codes of :func:`pgpe_coefficients`
SHAPING_MAX_REWARD = 0
SHAPING_CENTERED_RANKS = 1


@njit(cache=True)
def centered_ranks(rewards):
    """Centred ranks (Salimans et al. 2017): rank / (n - 1) - 1/2, in [-1/2, 1/2].

    Rank 0 is the lowest reward. Tied rewards share the mean of their ranks
    (Salimans et al. break ties by sort order, which would make equal rewards
    look different and move the mean along noise); without ties this is their
    ``compute_centered_ranks``. A single reward gets 0.
    """
    n = rewards.size
    out = np.zeros(n)
    if n < 2:
        return out
    order = np.argsort(rewards, kind="mergesort")
    i = 0
    while i < n:
        j = i
        while j + 1 < n and rewards[order[j + 1]] == rewards[order[i]]:
            j += 1
        r = 0.5 * (i + j) / (n - 1) - 0.5
        for q in range(i, j + 1):
            out[order[q]] = r
        i = j + 1
    return out


@njit(cache=True)
def pgpe_coefficients(rewards, m, b, first, shaping):
    """Per-pair weights of the PGPE mu and sigma steps, and the updated m, b.

    ``rewards`` are ordered (+1, -1, +2, -2, ...). Returns
    (c_mu, c_sigma, m, b, mean_pair): with the paper's max-reward
    normalisation (``shaping`` 0) ``c_mu = (r+ - r-) / (2m - r+ - r-)`` and
    ``c_sigma = ((r+ + r-)/2 - b) / (m - b)`` with m and b of steps (1) and (2)
    of :class:`~infomotiv.learners.pgpe.PGPE`; with centred ranks u
    (``shaping`` 1) ``c_mu = (u+ - u-)/2`` and ``c_sigma = (u+ + u-)/2`` (the
    ranks have mean 0, so the baseline is 0). m and b are tracked either way.
    """
    if shaping == SHAPING_CENTERED_RANKS:
        k = rewards.size // 2
        m, b, mean_pair = _max_and_baseline(rewards, m, b, first)
        c_mu = np.zeros(k)
        c_sigma = np.zeros(k)
        u = centered_ranks(rewards)
        for j in range(k):
            c_mu[j] = 0.5 * (u[2 * j] - u[2 * j + 1])
            c_sigma[j] = 0.5 * (u[2 * j] + u[2 * j + 1])
        return c_mu, c_sigma, m, b, mean_pair
    return max_reward_coefficients(rewards, m, b, first)


@njit(cache=True, inline="always")
def _max_and_baseline(rewards, m, b, first):
    """Steps (1) and (2): the maximal reward, this batch included, and the
    baseline from the first batch; with the batch's mean pair reward."""
    k = rewards.size // 2
    for r in rewards:
        if r > m:
            m = r
    mean_pair = 0.0
    for j in range(k):
        mean_pair += 0.5 * (rewards[2 * j] + rewards[2 * j + 1])
    mean_pair /= k
    if first:
        b = mean_pair
    return m, b, mean_pair


@njit(cache=True, inline="always")
def max_reward_coefficients(rewards, m, b, first):
    """:func:`pgpe_coefficients` with the paper's max-reward normalisation
    (without the centred ranks' code, which the paper's form never compiles)."""
    k = rewards.size // 2
    m, b, mean_pair = _max_and_baseline(rewards, m, b, first)
    c_mu = np.zeros(k)
    c_sigma = np.zeros(k)
    # (3) per-pair coefficients; a vanishing denominator gives a zero step
    m_b = m - b
    for j in range(k):
        rp = rewards[2 * j]
        rm = rewards[2 * j + 1]
        den = (m - rp) + (m - rm)  # = 2m - r+ - r-, a sum of non-negative terms
        if den != 0.0:
            c_mu[j] = (rp - rm) / den
        if m_b != 0.0:
            c_sigma[j] = (0.5 * (rp + rm) - b) / m_b
    return c_mu, c_sigma, m, b, mean_pair


@njit(cache=True, inline="always")
def pgpe_sums(sigma, eps, c_mu, c_sigma):
    """Pair sums d_mu_i = sum_k c_mu_k eps_ki and d_sigma_i = sum_k c_sigma_k (eps_ki^2 - s_i^2)."""
    k, n = eps.shape
    d_mu = np.zeros(n)
    d_sigma = np.zeros(n)
    for i in range(n):
        s = sigma[i]
        dm = 0.0
        ds = 0.0
        for j in range(k):
            e = eps[j, i]
            dm += c_mu[j] * e
            ds += c_sigma[j] * (e * e - s * s)
        d_mu[i] = dm
        d_sigma[i] = ds
    return d_mu, d_sigma


@njit(cache=True, inline="always")
def pgpe_sigma_step(sigma, d_sigma, k, alpha_sigma, floor, max_change):
    """sigma_i + alpha_sigma d_sigma_i / (k sigma_i), within a factor 1 +- max_change, >= floor."""
    n = sigma.size
    out = np.empty(n)
    for i in range(n):
        s = sigma[i]
        v = s + alpha_sigma * d_sigma[i] / (k * s)
        if max_change < np.inf:  # EvoTorch's stdev_max_change; a NaN passes through
            lo = s * (1.0 - max_change)
            hi = s * (1.0 + max_change)
            if v < lo:
                v = lo
            elif v > hi:
                v = hi
        # like np.maximum: a NaN stays NaN so the caller's finiteness check sees it
        out[i] = v if (v > floor or v != v) else floor
    return out


@njit(cache=True, inline="always")
def sgd_step(mu, d_mu, k, alpha):
    """mu + alpha d_mu / k: the paper's plain gradient step."""
    n = mu.size
    out = np.empty(n)
    for i in range(n):
        out[i] = mu[i] + alpha * d_mu[i] / k
    return out


@njit(cache=True)
def adam_step(mu, d_mu, k, alpha, m1, v, t, beta1, beta2, eps):
    """Adam (Kingma & Ba 2015, Algorithm 1) ascending g = d_mu / k at step t >= 1.

    Returns (new_mu, new_m1, new_v): m1 = beta1 m1 + (1 - beta1) g,
    v = beta2 v + (1 - beta2) g^2, mu + alpha m1_hat / (sqrt(v_hat) + eps) with
    the bias corrections m1_hat = m1 / (1 - beta1^t), v_hat = v / (1 - beta2^t).
    """
    n = mu.size
    new_mu = np.empty(n)
    new_m1 = np.empty(n)
    new_v = np.empty(n)
    c1 = 1.0 - beta1**t
    c2 = 1.0 - beta2**t
    for i in range(n):
        g = d_mu[i] / k
        a = beta1 * m1[i] + (1.0 - beta1) * g
        b = beta2 * v[i] + (1.0 - beta2) * g * g
        new_m1[i] = a
        new_v[i] = b
        new_mu[i] = mu[i] + alpha * (a / c1) / (np.sqrt(b / c2) + eps)
    return new_mu, new_m1, new_v


@njit(cache=True)
def clipup_step(mu, d_mu, k, alpha, velocity, momentum, max_speed):
    """ClipUp (Toklu et al. 2020, Algorithm 1) ascending g = d_mu / k.

    Returns (new_mu, new_velocity): v = momentum v + alpha g / |g|, scaled
    down to length max_speed if longer, then mu + v. A zero gradient adds
    nothing to v (the normalised direction is undefined).
    """
    n = mu.size
    norm = 0.0
    for i in range(n):
        g = d_mu[i] / k
        norm += g * g
    norm = np.sqrt(norm)
    vel = np.empty(n)
    for i in range(n):
        vel[i] = momentum * velocity[i]
        if norm > 0.0:
            vel[i] += alpha * (d_mu[i] / k) / norm
    speed = 0.0
    for i in range(n):
        speed += vel[i] * vel[i]
    speed = np.sqrt(speed)
    if speed > max_speed:
        for i in range(n):
            vel[i] *= max_speed / speed
    new_mu = np.empty(n)
    for i in range(n):
        new_mu[i] = mu[i] + vel[i]
    return new_mu, vel


@njit(cache=True)
def pgpe_update(mu, sigma, eps, rewards, m, b, first, alpha, alpha_sigma, delta, floor):
    """One batch of the paper's PGPE (see :class:`~infomotiv.learners.pgpe.PGPE`).

    ``rewards`` are ordered (+1, -1, +2, -2, ...) like the rows built from
    ``eps``. Returns (new_mu, new_sigma, new_m, new_b); inputs are not changed.
    """
    k = eps.shape[0]
    c_mu, c_sigma, m, b, mean_pair = max_reward_coefficients(rewards, m, b, first)
    d_mu, d_sigma = pgpe_sums(sigma, eps, c_mu, c_sigma)
    new_mu = sgd_step(mu, d_mu, k, alpha)
    new_sigma = pgpe_sigma_step(sigma, d_sigma, k, alpha_sigma, floor, np.inf)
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
