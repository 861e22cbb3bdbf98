"""infomotiv for the Gymnasium ecosystem (``pip install "infomotiv[gym]"``).

:class:`IntrinsicReward` wraps any Gymnasium environment so its reward carries
the paper's intrinsic reward (predictive information or entropy of the
observations), per episode as in the paper or per step from a streaming
estimator.
"""

from __future__ import annotations

try:
    import gymnasium  # noqa: F401
except ImportError as exc:  # pragma: no cover - exercised without the extra
    raise ImportError("infomotiv.gym needs gymnasium: pip install 'infomotiv[gym]'") from exc

from .wrapper import IRFS, MODES, IntrinsicReward

__all__ = ["IntrinsicReward", "IRFS", "MODES"]
