"""Information estimators behind one interface, found through one registry.

>>> from infomotiv import estimators
>>> est = estimators.get("binned", bins=30, range=(-3.1416, 3.1416))
>>> estimators.available()  # doctest: +SKIP
['binned', ...]

Built-ins and third-party estimators alike are declared in the entry-point
group ``infomotiv.estimators``; :func:`register` adds one at run time.
"""

from __future__ import annotations

from typing import Any

from ..registry import PluginLoadError, Registry, UnknownNameError
from .base import Estimator

__all__ = [
    "Estimator",
    "get",
    "register",
    "available",
    "registry",
    "UnknownNameError",
    "PluginLoadError",
]

registry: Registry[Estimator] = Registry("estimator", "infomotiv.estimators", base=Estimator)


def get(name: str | type | Estimator, /, **params: Any) -> Estimator:
    """A new estimator ``name`` made with ``params`` (see :meth:`Registry.get`)."""
    return registry.get(name, **params)


def register(name: str, factory: Any, *, override: bool = False, **defaults: Any) -> None:
    """Register an estimator factory (class, callable or ``"module:attr"``)."""
    registry.register(name, factory, override=override, **defaults)


def available() -> list[str]:
    """Sorted names of all registered estimators."""
    return registry.available()
