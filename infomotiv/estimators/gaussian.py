r"""Linear-Gaussian estimator: information measures of a Gaussian fit, in closed form.

The data are modelled as jointly Gaussian with the maximum-likelihood
covariance Sigma = (1/N) sum_i (x_i - mean)(x_i - mean)^T (Cover & Thomas 2006,
Thm. 8.4.1):

    H(X)     = 1/2 log((2 pi e)^d det Sigma_X)
    I(X;Y)   = 1/2 log(det Sigma_X det Sigma_Y / det Sigma_XY)
    I(X;Y|Z) = 1/2 log(det Sigma_XZ det Sigma_YZ / (det Sigma_XYZ det Sigma_Z))

and PI, TE (conditional too), AIS and the measures over sets of variables
follow from these (Barnett, Barrett & Seth 2009: Gaussian TE is Granger
causality / 2). Cost O(N d^2) for the covariance, O(d^3) for the
determinants. For Gaussian data these are consistent estimators; for others
they measure the linear (correlation) part of the dependence only, as JIDT's
``*CalculatorGaussian`` do.

Analytic null (``significance(..., method="analytic")``): under independence
2 N I(X;Y|Z) in nats is asymptotically chi-square distributed with
dim(X) dim(Y) degrees of freedom (Geweke 1982; Barnett & Bossomaier 2012;
JIDT's ``computeSignificance()`` of the Gaussian calculators), N the number
of samples (embedded rows for PI, TE and AIS).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

from .._validation import check_base
from . import _gaussian_kernels as GK
from .base import Estimator

__all__ = ["GaussianEstimator"]

_LOG_2PI = math.log(2.0 * math.pi)


def _logdet(C: np.ndarray, name: str) -> float:
    """log det of a covariance; ValueError when it is singular."""
    try:
        L = np.linalg.cholesky(C)
    except np.linalg.LinAlgError:
        L = None
    d = np.diag(L) if L is not None else None
    if d is None or not np.all(d > 0.0):
        raise ValueError(
            f"{name} has a constant column or linearly dependent columns: its covariance "
            "is singular and the Gaussian entropy is -inf"
        )
    return 2.0 * float(np.log(d).sum())


class _Fit:
    """Centred data and ML covariance of the columns of one joint array."""

    def __init__(self, *arrays: np.ndarray) -> None:
        W = arrays[0] if len(arrays) == 1 else np.hstack(arrays)
        self.n = W.shape[0]
        self.D = W - W.mean(axis=0)
        self.C = (self.D.T @ self.D) / self.n
        self.C = 0.5 * (self.C + self.C.T)
        edges = np.cumsum([0] + [a.shape[1] for a in arrays])
        self.cols = [np.arange(edges[i], edges[i + 1]) for i in range(len(arrays))]

    def idx(self, *which: int) -> np.ndarray:
        return np.concatenate([self.cols[w] for w in which])

    def logdet(self, idx: np.ndarray, name: str) -> float:
        return _logdet(self.C[np.ix_(idx, idx)], name)

    def log_density(self, idx: np.ndarray, name: str) -> np.ndarray:
        """log N(w_i; mean, Sigma) of the columns ``idx``, per row, in nats."""
        C = self.C[np.ix_(idx, idx)]
        ld = _logdet(C, name)
        L = np.linalg.cholesky(C)
        Y = np.linalg.solve(L, self.D[:, idx].T)  # L^-1 (w_i - mean)
        q = np.einsum("ij,ij->j", Y, Y)
        return -0.5 * (idx.size * _LOG_2PI + ld + q)


class GaussianEstimator(Estimator):
    """Entropy, MI, CMI, PI, TE, AIS of a linear-Gaussian model, in closed form.

    Parameters
    ----------
    base : 2, "e" or positive float, default 2
        Logarithm base of the results (bits, nats, ...).

    Notes
    -----
    Local values are log-density ratios under the fitted Gaussian,
    e.g. i(x; y) = log N(x, y) / (N(x) N(y)); with the ML covariance their
    mean is exactly the estimate. A singular covariance (a constant column,
    a copy of a column) is a ``ValueError``: its differential entropy is -inf.
    Surrogate tests reorder one variable and recompute only its
    cross-covariances (one parallel jitted call for the whole null).
    """

    name = "gaussian"
    discrete = False  # differential entropy: may be negative

    def __init__(self, base: float | str = 2) -> None:
        self.base = base
        check_base(base)

    # -- hooks ------------------------------------------------------------------
    def _entropy(self, X: np.ndarray) -> float:
        f = _Fit(X)
        return 0.5 * (X.shape[1] * (_LOG_2PI + 1.0) + f.logdet(f.idx(0), "x"))

    def _mutual_information(self, X: np.ndarray, Y: np.ndarray) -> float:
        f = _Fit(X, Y)
        return 0.5 * (
            f.logdet(f.idx(0), "x") + f.logdet(f.idx(1), "y") - f.logdet(f.idx(0, 1), "(x, y)")
        )

    def _conditional_mutual_information(self, X, Y, Z) -> float:
        f = _Fit(X, Y, Z)
        return 0.5 * (
            f.logdet(f.idx(0, 2), "(x, z)")
            + f.logdet(f.idx(1, 2), "(y, z)")
            - f.logdet(f.idx(0, 1, 2), "(x, y, z)")
            - f.logdet(f.idx(2), "z")
        )

    def _local_entropy(self, X: np.ndarray) -> np.ndarray:
        f = _Fit(X)
        return -f.log_density(f.idx(0), "x")

    def _local_mutual_information(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        f = _Fit(X, Y)
        return (
            f.log_density(f.idx(0, 1), "(x, y)")
            - f.log_density(f.idx(0), "x")
            - f.log_density(f.idx(1), "y")
        )

    def _local_conditional_mutual_information(self, X, Y, Z) -> np.ndarray:
        f = _Fit(X, Y, Z)
        return (
            f.log_density(f.idx(0, 1, 2), "(x, y, z)")
            + f.log_density(f.idx(2), "z")
            - f.log_density(f.idx(0, 2), "(x, z)")
            - f.log_density(f.idx(1, 2), "(y, z)")
        )

    # -- significance -------------------------------------------------------------
    def _null_distribution(self, A, B, C, perms: np.ndarray) -> np.ndarray:
        arrays = (A, B) if C is None else (A, B, C)
        f = _Fit(*arrays)
        ia, ib = f.cols[0], f.cols[1]
        others = np.concatenate([ia] + ([f.cols[2]] if C is not None else []))
        cross = GK.permuted_cross(
            np.ascontiguousarray(f.D[:, ib]), np.ascontiguousarray(f.D[:, others]), perms
        )
        out = np.empty(perms.shape[0])
        S = f.C.copy()
        for r in range(perms.shape[0]):
            S[np.ix_(ib, others)] = cross[r]
            S[np.ix_(others, ib)] = cross[r].T
            if C is None:
                v = f.logdet(ia, "x") + f.logdet(ib, "y") - _logdet(S, "(x, y)")
            else:
                iz = f.cols[2]
                iyz = np.concatenate([ib, iz])
                v = (
                    f.logdet(np.concatenate([ia, iz]), "(x, z)")
                    + _logdet(S[np.ix_(iyz, iyz)], "(y, z)")
                    - _logdet(S, "(x, y, z)")
                    - f.logdet(iz, "z")
                )
            out[r] = 0.5 * v
        return out

    def _analytic_p_value(self, A, B, C, rows: int, estimate_nats: float) -> float:
        df = A.shape[1] * B.shape[1]
        return float(stats.chi2.sf(2.0 * rows * estimate_nats, df))
