"""Learners (ask/tell optimisers), found through one registry.

Built-ins and plugins are declared in the entry-point group ``infomotiv.learners``.
"""

from __future__ import annotations

from typing import Any

from ..registry import PluginLoadError, Registry, UnknownNameError
from .base import Learner

__all__ = [
    "Learner",
    "get",
    "register",
    "available",
    "registry",
    "UnknownNameError",
    "PluginLoadError",
]

registry: Registry[Learner] = Registry("learner", "infomotiv.learners", base=Learner)


def get(name: Any, /, **params: Any) -> Learner:
    """A new learner ``name`` made with ``params``."""
    return registry.get(name, **params)


def register(name: str, factory: Any, *, override: bool = False, **defaults: Any) -> None:
    """Register a learner factory (class, callable or ``"module:attr"``)."""
    registry.register(name, factory, override=override, **defaults)


def available() -> list[str]:
    """Sorted names of all registered learners."""
    return registry.available()
