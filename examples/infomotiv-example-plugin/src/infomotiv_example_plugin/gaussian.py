r"""Closed-form information measures of a Gaussian fit.

The data are modelled as jointly Gaussian with the maximum-likelihood
covariance :math:`\hat\Sigma = \frac1n \sum_i (x_i - \bar x)(x_i - \bar x)^\top`
(Cover & Thomas 2006, Thm. 8.4.1 and Eq. 8.56):

.. math::
    H(X) = \tfrac12 \log\big((2\pi e)^d \det\hat\Sigma_X\big), \qquad
    I(X;Y) = \tfrac12 \log \frac{\det\hat\Sigma_X \det\hat\Sigma_Y}{\det\hat\Sigma_{XY}},

and :math:`I(X;Y|Z) = \tfrac12 \log \frac{\det\hat\Sigma_{XZ}\det\hat\Sigma_{YZ}}
{\det\hat\Sigma_{XYZ}\det\hat\Sigma_Z}`, which gives transfer entropy too. For
Gaussian data these are consistent estimators; for others they measure the
linear (correlation) part of the dependence only. With the ML covariance the
mean of the local values is exactly the estimate.
"""

from __future__ import annotations

import math

import numpy as np
from infomotiv.estimators import Estimator

__all__ = ["GaussianEstimator"]

_LOG_2PI_E = math.log(2.0 * math.pi * math.e)


def _cov(X: np.ndarray, name: str) -> np.ndarray:
    """ML covariance of the columns of ``X``; ValueError if it is singular."""
    C = np.atleast_2d(np.cov(X, rowvar=False, ddof=0))
    sign, _ = np.linalg.slogdet(C)
    if sign <= 0:
        raise ValueError(
            f"{name} has a constant column or linearly dependent columns: its covariance "
            "is singular and the Gaussian entropy is -inf"
        )
    return C


def _logdet(C: np.ndarray) -> float:
    return float(np.linalg.slogdet(C)[1])


def _local_log_density(X: np.ndarray, name: str) -> np.ndarray:
    """log N(x_i; mean, ML covariance) per row, in nats."""
    C = _cov(X, name)
    D = X - X.mean(axis=0)
    q = np.einsum("ij,ij->i", D, np.linalg.solve(C, D.T).T)
    return -0.5 * (X.shape[1] * math.log(2.0 * math.pi) + _logdet(C) + q)


class GaussianEstimator(Estimator):
    """Entropy, MI, CMI (and so PI, TE) of a Gaussian fit, in closed form.

    Parameters
    ----------
    base : 2, "e" or positive float, default 2
        Logarithm base of the results (bits, nats, ...).
    """

    name = "example-gaussian"
    discrete = False  # differential entropy: may be negative

    def __init__(self, base: float | str = 2) -> None:
        self.base = base
        self.unit  # noqa: B018 - validates base (ValueError for 1, 0, "x", ...)

    def _entropy(self, X: np.ndarray) -> float:
        return 0.5 * (X.shape[1] * _LOG_2PI_E + _logdet(_cov(X, "x")))

    def _mutual_information(self, X: np.ndarray, Y: np.ndarray) -> float:
        dx = X.shape[1]
        C = _cov(np.hstack([X, Y]), "(x, y)")
        i = 0.5 * (_logdet(C[:dx, :dx]) + _logdet(C[dx:, dx:]) - _logdet(C))
        return max(i, 0.0)  # >= 0 by Fischer's inequality; clip rounding

    def _conditional_mutual_information(self, X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> float:
        dx, dy = X.shape[1], Y.shape[1]
        C = _cov(np.hstack([X, Y, Z]), "(x, y, z)")
        xz = np.r_[0:dx, dx + dy : C.shape[0]]
        yz = np.r_[dx : C.shape[0]]
        z = np.r_[dx + dy : C.shape[0]]
        i = 0.5 * (
            _logdet(C[np.ix_(xz, xz)]) + _logdet(C[np.ix_(yz, yz)])
            - _logdet(C) - _logdet(C[np.ix_(z, z)])
        )  # fmt: skip
        return max(i, 0.0)

    def _local_entropy(self, X: np.ndarray) -> np.ndarray:
        return -_local_log_density(X, "x")

    def _local_mutual_information(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        joint = _local_log_density(np.hstack([X, Y]), "(x, y)")
        return joint - _local_log_density(X, "x") - _local_log_density(Y, "y")
