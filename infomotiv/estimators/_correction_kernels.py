"""Jitted entropy functionals of bin counts: plug-in and bias-corrected.

Each takes the *non-zero* counts ``c`` (int64), the sample size ``n`` and the
alphabet size ``K`` (number of possible bins, needed by James–Stein only) and
returns an entropy in nats. Formulas (p_i = c_i / n, m = number of non-zero
bins):

* ``NONE``: plug-in, H = -sum p_i log p_i.
* ``MILLER_MADOW`` (Miller 1955): H_ML + (m - 1) / (2n).
* ``GRASSBERGER`` (Grassberger 1988, the form infomeasure implements):
  H = log n - (1/n) sum c_i (psi(c_i) + (-1)^c_i / (c_i + 1)).
* ``CHAO_SHEN`` (Chao & Shen 2003): coverage C = 1 - f1/n (f1 singletons,
  f1 = n - 1 when every count is 1), pa_i = C p_i,
  H = -sum pa_i log pa_i / (1 - (1 - pa_i)^n).
* ``JAMES_STEIN`` (Hausser & Strimmer 2009): shrink p towards the uniform
  t = 1/K over the whole alphabet, p_i^S = lam t + (1 - lam) p_i with
  lam = clip(sum p_i (1 - p_i) / ((n - 1) sum_k (t - p_k)^2), 0, 1), the sum
  over all K bins (empty ones included, in closed form), then plug-in.
"""

from __future__ import annotations

import math

from numba import njit

NONE, MILLER_MADOW, GRASSBERGER, CHAO_SHEN, JAMES_STEIN = 0, 1, 2, 3, 4

#: public names of the corrections, index = kernel code
CORRECTIONS = ("none", "miller-madow", "grassberger", "chao-shen", "james-stein")

_EULER = 0.5772156649015329


@njit(cache=True)
def digamma(x):
    """psi(x) for x > 0: recurrence up to x >= 10, then the asymptotic series."""
    r = 0.0
    while x < 10.0:
        r -= 1.0 / x
        x += 1.0
    f = 1.0 / (x * x)
    return (
        r
        + math.log(x)
        - 0.5 / x
        - f * (1.0 / 12 - f * (1.0 / 120 - f * (1.0 / 252 - f * (1.0 / 240 - f / 132))))
    )


@njit(cache=True)
def entropy_of_counts(c, n, K, method):
    """Entropy in nats of the non-zero counts ``c`` (sum n) on an alphabet of K."""
    if method == NONE or method == MILLER_MADOW:
        s = 0.0
        for v in c:
            s += v * math.log(v)
        h = math.log(n) - s / n
        if method == MILLER_MADOW:
            h += (c.shape[0] - 1) / (2.0 * n)
        return h
    if method == GRASSBERGER:
        s = 0.0
        for v in c:
            sign = 1.0 if v % 2 == 0 else -1.0
            s += v * (digamma(float(v)) + sign / (v + 1.0))
        return math.log(n) - s / n
    if method == CHAO_SHEN:
        f1 = 0
        for v in c:
            if v == 1:
                f1 += 1
        if f1 == n:
            f1 = n - 1
        cov = 1.0 - f1 / n
        h = 0.0
        for v in c:
            pa = cov * v / n
            h -= pa * math.log(pa) / (1.0 - (1.0 - pa) ** n)
        return h
    # JAMES_STEIN
    t = 1.0 / K
    m = c.shape[0]
    var = 0.0
    msp = (K - m) * t * t  # the empty bins
    for v in c:
        p = v / n
        var += p * (1.0 - p)
        msp += (t - p) ** 2
    if n <= 1:
        lam = 1.0
    elif msp == 0.0:
        lam = 1.0
    else:
        lam = var / ((n - 1) * msp)
        lam = min(max(lam, 0.0), 1.0)
    h = 0.0
    for v in c:
        p = lam * t + (1.0 - lam) * v / n
        h -= p * math.log(p)
    if lam > 0.0 and K > m:
        q = lam * t
        h -= (K - m) * q * math.log(q)
    return h
