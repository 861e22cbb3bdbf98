"""Information estimators behind one interface, found through one registry.

>>> from infomotiv import estimators
>>> est = estimators.get("binned", bins=30, range=(-3.1416, 3.1416))
>>> estimators.available()  # doctest: +SKIP
['binned', ...]

Built-ins and third-party estimators alike are declared in the entry-point
group ``infomotiv.estimators``; :func:`register` adds one at run time.
"""

from __future__ import annotations

from ..registry import PluginLoadError, Registry, UnknownNameError
from .base import Estimator, UndersamplingWarning, is_trials
from .selection import EmbeddingChoice, embedding

__all__ = [
    "Estimator",
    "UndersamplingWarning",
    "embedding",
    "EmbeddingChoice",
    "is_trials",
    "get",
    "register",
    "available",
    "registry",
    "UnknownNameError",
    "PluginLoadError",
    "OnlineBinned",
    "BinnedEstimator",
]


def __getattr__(name: str):
    # imported on first use: the kernels' modules are not needed to list estimators
    if name == "OnlineBinned":
        from .online import OnlineBinned

        return OnlineBinned
    if name == "BinnedEstimator":
        from .binned import BinnedEstimator

        return BinnedEstimator
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


registry: Registry[Estimator] = Registry("estimator", "infomotiv.estimators", base=Estimator)


get, register, available = registry.verbs()
