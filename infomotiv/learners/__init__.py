"""Learners (ask/tell optimisers), found through one registry.

Built-ins and plugins are declared in the entry-point group ``infomotiv.learners``.
"""

from __future__ import annotations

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


get, register, available = registry.verbs()
