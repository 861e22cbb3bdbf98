"""Time-delay embeddings behind block PI and transfer entropy.

Index conventions (rows are time):

* predictive information with ``past`` p, ``future`` f and ``lag``: pairs
  (S_{t-p+1..t}, S_{t+lag..t+lag+f-1}) for every t where both exist, i.e.
  n = T - lag - p - f + 2 pairs; the past block starts at row 0, the future
  block at row p - 1 + lag.
* transfer entropy source Y -> target X (Schreiber 2000) with target history
  k, source history l and source delay ``lag`` (JIDT's u):
  TE = I(X_{t+1} ; Y_{t+1-lag-l+1 .. t+1-lag} | X_{t-k+1 .. t}), for
  t = t0 .. T-2 with t0 = max(k - 1, lag + l - 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PIBlocks", "TEBlocks", "pi_blocks", "te_blocks", "block"]


@dataclass(frozen=True)
class PIBlocks:
    n: int
    past_start: int
    future_start: int
    past: int
    future: int


@dataclass(frozen=True)
class TEBlocks:
    n: int
    future_start: int
    target_start: int
    source_start: int
    k: int
    l: int


def pi_blocks(T: int, lag: int, past: int, future: int) -> PIBlocks:
    return PIBlocks(T - lag - past - future + 2, 0, past - 1 + lag, past, future)


def te_blocks(T: int, k: int, l: int, lag: int) -> TEBlocks:
    t0 = max(k - 1, lag + l - 2)
    return TEBlocks(T - 1 - t0, t0 + 1, t0 - k + 1, t0 + 2 - lag - l, k, l)


def block(X: np.ndarray, start: int, length: int, count: int) -> np.ndarray:
    """Rows t = 0..count-1 hold X[start + t], ..., X[start + t + length - 1]."""
    if length == 1:
        return X[start : start + count]
    return np.ascontiguousarray(
        np.hstack([X[start + r : start + r + count] for r in range(length)])
    )
