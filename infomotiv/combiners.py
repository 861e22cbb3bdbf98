r"""Reward combiners: one episode reward from an extrinsic and an intrinsic part.

>>> from infomotiv import combiners
>>> c = combiners.get("linear", gamma=0.0125, scale=4000.0)   # scale = T * max_t R_ex(t)
>>> float(c(100.0, 0.5, batch=0))                            # 100 + 0.0125 * 4000 * 0.5
125.0
>>> c.weight(batch=0)                                        # beta, for the log
50.0

The paper (Zahedi, Martius & Ay 2013, Eq. (beta)) uses the linear combination
:math:`R = R_\mathrm{ex} + \beta(\gamma) R_\mathrm{in}` with
:math:`\beta(\gamma) = \gamma \cdot T \cdot \max_t R_\mathrm{ex}(t)`; its
discussion proposes a decaying :math:`\gamma` and multiplicative or
exponential combinations, which are here too. Every combiner is vectorised over
rollouts (``r_ex`` and ``r_in`` are arrays of equal shape, or scalars) and
reports the weight it used for a batch through :meth:`Combiner.weight`
(:attr:`Combiner.weight_name` says whether that is ``beta`` or ``gamma``), so
experiments can log it.

Built-ins and plugins are declared in the entry-point group
``infomotiv.combiners``.
"""

from __future__ import annotations

import abc
import math
from typing import Any, ClassVar

import numpy as np

from ._params import ParamsMixin
from ._validation import check_int, check_real
from .registry import PluginLoadError, Registry, UnknownNameError

__all__ = [
    "Combiner",
    "LinearCombiner",
    "DecayingCombiner",
    "MultiplicativeCombiner",
    "ExponentialCombiner",
    "get",
    "register",
    "available",
    "registry",
    "UnknownNameError",
    "PluginLoadError",
]

#: slack allowed on the [0, 1] range of a normalised intrinsic reward (rounding)
R_IN_TOLERANCE = 1e-9


def _rewards(x: Any, name: str) -> np.ndarray:
    arr = np.asarray(x)
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    bad = int(np.count_nonzero(~np.isfinite(arr)))
    if bad:
        raise ValueError(f"{name} contains {bad} NaN or infinite value(s)")
    return arr


class Combiner(ParamsMixin, abc.ABC):
    """Abstract base class of reward combiners ``R = f(R_ex, R_in; weight)``.

    Subclasses store their constructor parameters under their own names and
    implement :meth:`weight` and :meth:`_combine`.
    """

    #: registry name, set by subclasses
    name: ClassVar[str] = ""
    #: what :meth:`weight` reports ("beta" or "gamma")
    weight_name: ClassVar[str] = "beta"
    #: True where the intrinsic reward must be normalised to [0, 1]
    normalised_r_in: ClassVar[bool] = False

    @abc.abstractmethod
    def weight(self, batch: int) -> float:
        """The weight of the intrinsic reward used in batch ``batch`` (0-based)."""

    @abc.abstractmethod
    def _combine(self, r_ex: np.ndarray, r_in: np.ndarray, w: float) -> np.ndarray:
        """The combined reward for validated, broadcast float64 arrays."""

    def __call__(self, r_ex: Any, r_in: Any, *, batch: int) -> Any:
        """Combined rewards of the rollouts of batch ``batch``.

        ``r_ex`` and ``r_in`` are per-rollout extrinsic and intrinsic rewards
        (arrays of the same shape, or scalars). Returns an array of that shape,
        or a float when both are scalars.
        """
        batch = check_int(batch, "batch", minimum=0)
        ex = _rewards(r_ex, "r_ex")
        inn = _rewards(r_in, "r_in")
        if ex.shape != inn.shape and ex.ndim and inn.ndim:
            raise ValueError(
                f"r_ex and r_in must have the same shape (or one be a scalar), "
                f"got {ex.shape} and {inn.shape}"
            )
        if self.normalised_r_in and inn.size:
            lo, hi = float(inn.min()), float(inn.max())
            if lo < -R_IN_TOLERANCE or hi > 1.0 + R_IN_TOLERANCE:
                raise ValueError(
                    f"r_in must be the normalised intrinsic reward in [0, 1] for the "
                    f"{self.name!r} combiner, got values in [{lo}, {hi}]"
                )
        out = self._combine(ex, inn, self.weight(batch))
        return float(out) if out.ndim == 0 else out


def _gamma(gamma: Any) -> float:
    return check_real(gamma, "gamma")


def _scale(scale: Any) -> float:
    return check_real(scale, "scale", minimum=0.0, strict_min=True)


class LinearCombiner(Combiner):
    r"""The paper's linear combination, Eq. (beta).

    .. math::
        R = R_\mathrm{ex} + \beta R_\mathrm{in}, \qquad \beta = \gamma \cdot \mathrm{scale},

    with ``scale`` :math:`= T \max_t R_\mathrm{ex}(t)` provided by the task, so
    :math:`\gamma` is the intrinsic weight as a fraction of the largest
    possible extrinsic reward (the paper sweeps :math:`\gamma` from 0 to 5 %).
    Works for any sign of :math:`R_\mathrm{ex}` and :math:`R_\mathrm{in}`.

    Parameters
    ----------
    gamma : float, default 0.0
        Combination factor :math:`\gamma` (0 gives the extrinsic reward alone).
    scale : float, default 1.0
        :math:`T \max_t R_\mathrm{ex}(t)`, > 0.
    """

    name = "linear"

    def __init__(self, gamma: float = 0.0, scale: float = 1.0) -> None:
        self.gamma = _gamma(gamma)
        self.scale = _scale(scale)

    def weight(self, batch: int) -> float:
        """:math:`\\beta = \\gamma \\cdot` scale (the same in every batch)."""
        return self.gamma * self.scale

    def _combine(self, r_ex: np.ndarray, r_in: np.ndarray, w: float) -> np.ndarray:
        return r_ex + w * r_in


class DecayingCombiner(LinearCombiner):
    r"""Linear combination with a decaying factor, as the paper's discussion proposes.

    .. math::
        R = R_\mathrm{ex} + \beta_n R_\mathrm{in}, \qquad
        \beta_n = \gamma_n \cdot \mathrm{scale},

    for batch :math:`n = 0, 1, \ldots`, with exactly one schedule:

    * ``half_life`` :math:`h`: :math:`\gamma_n = \gamma \, 2^{-n/h}` (exponential);
    * ``zero_at`` :math:`N`: :math:`\gamma_n = \gamma \max(0, 1 - n/N)` (linear,
      zero from batch :math:`N` on).

    Parameters
    ----------
    gamma : float, default 0.0
        Initial factor :math:`\gamma_0`.
    scale : float, default 1.0
        :math:`T \max_t R_\mathrm{ex}(t)`, > 0.
    half_life : float, optional
        Batches after which :math:`\gamma_n` has halved (> 0).
    zero_at : float, optional
        Batch at which :math:`\gamma_n` reaches zero (> 0).
    """

    name = "decaying"

    def __init__(
        self,
        gamma: float = 0.0,
        scale: float = 1.0,
        half_life: float | None = None,
        zero_at: float | None = None,
    ) -> None:
        super().__init__(gamma=gamma, scale=scale)
        if (half_life is None) == (zero_at is None):
            raise ValueError("give exactly one of half_life (exponential) or zero_at (linear)")
        self.half_life = (
            None
            if half_life is None
            else check_real(half_life, "half_life", minimum=0.0, strict_min=True)
        )
        self.zero_at = (
            None
            if zero_at is None
            else check_real(zero_at, "zero_at", minimum=0.0, strict_min=True)
        )

    def gamma_at(self, batch: int) -> float:
        """:math:`\\gamma_n` of batch ``batch``."""
        n = check_int(batch, "batch", minimum=0)
        if self.half_life is not None:
            return self.gamma * math.pow(2.0, -n / self.half_life)
        assert self.zero_at is not None
        return self.gamma * max(0.0, 1.0 - n / self.zero_at)

    def weight(self, batch: int) -> float:
        """:math:`\\beta_n = \\gamma_n \\cdot` scale."""
        return self.gamma_at(batch) * self.scale


class _GammaCombiner(Combiner):
    """A non-linear combiner of a normalised R_in with one weight gamma."""

    weight_name = "gamma"
    normalised_r_in = True

    def __init__(self, gamma: float = 0.0) -> None:
        self.gamma = _gamma(gamma)

    def weight(self, batch: int) -> float:
        """:math:`\\gamma` (the same in every batch)."""
        return self.gamma


class MultiplicativeCombiner(_GammaCombiner):
    r"""Multiplicative combination, one of the paper's named non-linear variants.

    .. math:: R = R_\mathrm{ex} (1 + \gamma R_\mathrm{in}),

    with :math:`R_\mathrm{in} \in [0, 1]` the normalised intrinsic reward (values
    outside, beyond a rounding slack of 1e-9, raise ``ValueError``). The
    reported weight is :math:`\gamma`.

    Negative extrinsic rewards: the factor :math:`1 + \gamma R_\mathrm{in}` is
    applied as is, so for :math:`\gamma > 0` and :math:`R_\mathrm{ex} < 0` more
    information makes :math:`R` *more negative* (information is penalised), and
    :math:`R_\mathrm{ex} = 0` gives :math:`R = 0` whatever :math:`R_\mathrm{in}`.
    Use it with non-negative extrinsic rewards (shift them first) to reward
    information throughout.

    Parameters
    ----------
    gamma : float, default 0.0
        Weight :math:`\gamma` of the intrinsic reward.
    """

    name = "multiplicative"

    def _combine(self, r_ex: np.ndarray, r_in: np.ndarray, w: float) -> np.ndarray:
        return r_ex * (1.0 + w * r_in)


class ExponentialCombiner(_GammaCombiner):
    r"""Exponential combination, the paper's other named non-linear variant.

    .. math:: R = R_\mathrm{ex} \exp(\gamma R_\mathrm{in}),

    with :math:`R_\mathrm{in} \in [0, 1]` the normalised intrinsic reward. The
    reported weight is :math:`\gamma`. As for the multiplicative combiner, the
    factor :math:`e^{\gamma R_\mathrm{in}} > 0` keeps the sign of
    :math:`R_\mathrm{ex}`: for :math:`\gamma > 0` and :math:`R_\mathrm{ex} < 0`
    more information makes :math:`R` more negative, and
    :math:`R_\mathrm{ex} = 0` gives 0.

    Parameters
    ----------
    gamma : float, default 0.0
        Weight :math:`\gamma` of the intrinsic reward.
    """

    name = "exponential"

    def _combine(self, r_ex: np.ndarray, r_in: np.ndarray, w: float) -> np.ndarray:
        return r_ex * np.exp(w * r_in)


registry: Registry[Combiner] = Registry("combiner", "infomotiv.combiners", base=Combiner)


get, register, available = registry.verbs()
