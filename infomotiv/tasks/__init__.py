"""Tasks: episodic environments with a controller, found through one registry.

>>> from infomotiv import tasks
>>> task = tasks.get("cartpole-swingup", controller="B")   # doctest: +SKIP

Built-ins and plugins are declared in the entry-point group ``infomotiv.tasks``.
"""

from __future__ import annotations

from typing import Any

from ..registry import PluginLoadError, Registry, UnknownNameError
from .base import Episode, Task

__all__ = [
    "Task",
    "Episode",
    "get",
    "register",
    "available",
    "registry",
    "UnknownNameError",
    "PluginLoadError",
]

registry: Registry[Task] = Registry("task", "infomotiv.tasks", base=Task)


def get(name: str | type | Task, /, **params: Any) -> Task:
    """A new task ``name`` made with ``params``."""
    return registry.get(name, **params)


def register(name: str, factory: Any, *, override: bool = False, **defaults: Any) -> None:
    """Register a task factory (class, callable or ``"module:attr"``)."""
    registry.register(name, factory, override=override, **defaults)


def available() -> list[str]:
    """Sorted names of all registered tasks."""
    return registry.available()
