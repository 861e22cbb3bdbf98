"""Embedding selection for AIS and TE: JIDT's two auto-embedding methods.

* ``"ragwitz"`` (Ragwitz & Kantz 2002, Phys. Rev. E 65, 056201): for each
  candidate (k, tau) the next value x_{t+1} is predicted as the mean of the
  next values of the ``n_neighbours`` nearest embedded pasts
  X_t^(k, tau) = (x_{t-(k-1)tau}, ..., x_t) (max-norm, the point itself
  excluded); the (k, tau) with the smallest mean squared prediction error wins.
* ``"max-ais"``: the (k, tau) with the largest active information storage
  I(X_t^(k, tau) ; X_{t+1}) under ``estimator`` (default ``ksg``, whose bias
  keeps AIS from growing with k; the plug-in and Gaussian AIS never decrease
  with k, so they always pick the largest).

Trials pool their embedded rows (pairs never cross a trial boundary).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from .._validation import check_choice, check_int
from .base import Estimator, is_trials

__all__ = ["EmbeddingChoice", "embedding"]


@dataclass(frozen=True)
class EmbeddingChoice:
    """The chosen embedding and the table it was chosen from.

    Attributes
    ----------
    k, tau : int
        The chosen history length and delay.
    criterion : str
        "ragwitz" (table: mean squared prediction error, smaller is better) or
        "max-ais" (table: AIS in the estimator's unit, larger is better).
    ks, taus : tuple of int
        The candidates; ``table[i, j]`` belongs to (ks[i], taus[j]).
    table : ndarray, shape (len(ks), len(taus))
    """

    k: int
    tau: int
    criterion: str
    ks: tuple[int, ...]
    taus: tuple[int, ...]
    table: np.ndarray

    def __iter__(self):  # k, tau, table = embedding(...)
        return iter((self.k, self.tau, self.table))


def _candidates(values: Any, name: str) -> tuple[int, ...]:
    if isinstance(values, (int, np.integer)):
        values = [values]
    out = tuple(check_int(v, f"{name} entry", minimum=1) for v in values)
    if not out:
        raise ValueError(f"{name} must hold at least one candidate")
    return out


def _ragwitz(trials: list[np.ndarray], k: int, tau: int, nn: int) -> float:
    pasts, nexts = [], []
    span = (k - 1) * tau
    for x in trials:
        n = x.shape[0] - 1 - span
        if n < 1:
            continue
        pasts.append(np.hstack([x[j * tau : j * tau + n] for j in range(k)]))
        nexts.append(x[span + 1 : span + 1 + n])
    if not pasts:
        raise ValueError(f"no trial is long enough for k={k}, tau={tau}")
    P, F = np.concatenate(pasts), np.concatenate(nexts)
    if P.shape[0] <= nn:
        raise ValueError(
            f"k={k}, tau={tau} leaves {P.shape[0]} embedded points, need more than "
            f"n_neighbours={nn}"
        )
    _, idx = cKDTree(P).query(P, k=nn + 1, p=np.inf)
    # drop the point itself (the first hit, or wherever a duplicate put it)
    rows = np.arange(P.shape[0])[:, None]
    keep = idx != rows
    keep[keep.sum(axis=1) > nn, -1] = False
    neigh = idx[keep].reshape(P.shape[0], nn)
    pred = F[neigh].mean(axis=1)
    return float(((pred - F) ** 2).sum(axis=1).mean())


def embedding(
    x: Any,
    ks: Sequence[int] = (1, 2, 3, 4, 5),
    taus: Sequence[int] = (1,),
    criterion: str = "ragwitz",
    estimator: str | Estimator = "ksg",
    n_neighbours: int = 4,
) -> EmbeddingChoice:
    """Choose the history length k and delay tau of a series' embedding.

    Parameters
    ----------
    x : array (T,) or (T, d), or trials
        The series (time in rows).
    ks, taus : sequences of int
        Candidate history lengths and delays.
    criterion : "ragwitz" or "max-ais"
        Ragwitz & Kantz's prediction error, or the largest AIS (see module doc).
    estimator : str or Estimator, default "ksg"
        AIS estimator of "max-ais" (a registered name or an instance).
    n_neighbours : int, default 4
        Neighbours of the Ragwitz prediction.

    Returns
    -------
    EmbeddingChoice
        ``k``, ``tau`` and the ``table`` they were chosen from.
    """
    check_choice(criterion, "criterion", ("ragwitz", "max-ais"))
    K = _candidates(ks, "ks")
    U = _candidates(taus, "taus")
    table = np.empty((len(K), len(U)))
    if criterion == "max-ais":
        if isinstance(estimator, str):
            from . import get

            estimator = get(estimator)
        for i, k in enumerate(K):
            for j, tau in enumerate(U):
                table[i, j] = estimator.active_information_storage(x, k=k, tau=tau)
        i, j = np.unravel_index(int(np.argmax(table)), table.shape)
    else:
        nn = check_int(n_neighbours, "n_neighbours", minimum=1)
        checker = _Checker()
        trials, _ = checker._trial_list(x, "x") if is_trials(x) else ([checker._check(x, "x")], 0)
        for i, k in enumerate(K):
            for j, tau in enumerate(U):
                table[i, j] = _ragwitz(trials, k, tau, nn)
        i, j = np.unravel_index(int(np.argmin(table)), table.shape)
    return EmbeddingChoice(int(K[i]), int(U[j]), criterion, K, U, table)


class _Checker(Estimator):
    """The shared input validation, without an estimator behind it."""

    def _entropy(self, X):  # pragma: no cover - never measures
        raise NotImplementedError

    def _mutual_information(self, X, Y):  # pragma: no cover
        raise NotImplementedError
