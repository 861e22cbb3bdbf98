"""One generic plugin registry, shared by estimators, learners, tasks and combiners.

Modelled on Gymnasium's ``register``/``make`` and xarray's backend plugins:

* a name maps to a factory (a class or any callable returning an object);
* names come from explicit :meth:`Registry.register` calls and from the
  registry's entry-point group (``infomotiv.estimators`` etc.), which is how the
  built-ins are registered too, so the plugin path is exercised every day;
* entry points are discovered once and *loaded lazily*, on the first ``get`` of
  their name, so a broken plugin only fails when it is asked for, and its error
  names it;
* ``get`` of an unknown name raises :class:`UnknownNameError` listing the known
  names (with a "did you mean" suggestion);
* :meth:`Registry.describe` reports every name with its distribution, version
  and load status (what ``infomotiv plugins`` prints).
"""

from __future__ import annotations

import difflib
import inspect
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from typing import Any, Generic, TypeVar

T = TypeVar("T")

__all__ = ["Registry", "UnknownNameError", "PluginLoadError", "Spec", "PluginInfo"]


class UnknownNameError(KeyError, ValueError):
    """A name that no registry entry or entry point provides."""

    def __str__(self) -> str:  # KeyError would repr() the message
        return str(self.args[0]) if self.args else ""


class PluginLoadError(ImportError):
    """An entry point that could not be imported; the message names the plugin.

    ``reason`` is the underlying failure alone (``"ModuleNotFoundError: ..."``).
    """

    def __init__(self, message: str, reason: str = "") -> None:
        super().__init__(message)
        self.reason = reason or message


@dataclass(frozen=True)
class Spec:
    """What a registered name stands for.

    Attributes
    ----------
    name : registered name.
    factory : the loaded factory, or None while an entry point is not loaded yet.
    entry_point : ``"module:attr"`` for entry-point registrations, else None.
    distribution : the distribution that declared the entry point, if known.
    defaults : keyword defaults given at registration, overridable by ``get``.
    version : the version of ``distribution``, if known.
    """

    name: str
    factory: Callable[..., Any] | None
    entry_point: str | None = None
    distribution: str | None = None
    defaults: tuple[tuple[str, Any], ...] = ()
    version: str | None = None


@dataclass(frozen=True)
class PluginInfo:
    """One registered name as :meth:`Registry.describe` reports it.

    Attributes
    ----------
    kind : what the registry holds ("estimator", "learner", ...).
    name : registered name.
    distribution, version : the installed distribution that provides it (for a
        run-time :meth:`Registry.register`, the one that owns the factory's
        module), or None when unknown.
    status : ``"ok"`` if it loads, else ``"failed: <reason>"``.
    """

    kind: str
    name: str
    distribution: str | None
    version: str | None
    status: str


class Registry(Generic[T]):
    """A name -> factory map fed by ``register`` calls and an entry-point group.

    Parameters
    ----------
    kind : str
        What the registry holds ("estimator", "learner", ...), used in messages.
    group : str
        Entry-point group read once, lazily (e.g. ``"infomotiv.estimators"``).
    base : type, optional
        Instances of this class are passed through by :meth:`get`.
    """

    def __init__(self, kind: str, group: str, base: type | None = None) -> None:
        self.kind = kind
        self.group = group
        self.base = base
        self._explicit: dict[str, Spec] = {}
        self._entry_points: dict[str, Spec] | None = None
        self._loaded: dict[str, Callable[..., Any]] = {}

    # -- discovery -------------------------------------------------------------
    def _discover(self) -> dict[str, Spec]:
        if self._entry_points is None:
            found: dict[str, Spec] = {}
            for ep in metadata.entry_points(group=self.group):
                dist = getattr(getattr(ep, "dist", None), "name", None)
                version = getattr(getattr(ep, "dist", None), "version", None)
                if ep.name in found:
                    prev = found[ep.name]
                    if prev.entry_point != ep.value:
                        warnings.warn(
                            f"{self.kind} entry point {ep.name!r} is declared twice "
                            f"({prev.entry_point} from {prev.distribution}, {ep.value} "
                            f"from {dist}); keeping the first",
                            RuntimeWarning,
                            stacklevel=3,
                        )
                    continue
                found[ep.name] = Spec(ep.name, None, ep.value, dist, version=version)
            self._entry_points = found
        return self._entry_points

    def refresh(self) -> None:
        """Forget the discovered entry points (after installing a plugin)."""
        self._entry_points = None
        self._loaded.clear()

    # -- public API ----------------------------------------------------------
    def register(
        self,
        name: str,
        factory: Callable[..., T] | str,
        *,
        override: bool = False,
        **defaults: Any,
    ) -> None:
        """Register ``factory`` (callable or ``"module:attr"``) under ``name``.

        ``defaults`` are keyword arguments used by :meth:`get` unless it is
        given others. Re-registering a name raises unless ``override=True``.
        """
        if not isinstance(name, str) or not name:
            raise TypeError(f"{self.kind} name must be a non-empty str, got {name!r}")
        if name in self._explicit and not override:
            raise ValueError(
                f"{self.kind} {name!r} is already registered; pass override=True to replace it"
            )
        if isinstance(factory, str):
            if ":" not in factory:
                raise ValueError(
                    f"a {self.kind} factory string must look like 'module:attr', got {factory!r}"
                )
            spec = Spec(name, None, factory, None, tuple(defaults.items()))
        elif callable(factory):
            spec = Spec(name, factory, None, None, tuple(defaults.items()))
        else:
            raise TypeError(f"{self.kind} factory for {name!r} must be callable, got {factory!r}")
        self._explicit[name] = spec
        self._loaded.pop(name, None)

    def unregister(self, name: str) -> None:
        """Remove an explicit registration (entry points stay)."""
        self._explicit.pop(name, None)
        self._loaded.pop(name, None)

    def available(self) -> list[str]:
        """Sorted names of everything registered, explicitly or by entry point."""
        return sorted(set(self._explicit) | set(self._discover()))

    def spec(self, name: str) -> Spec:
        """The :class:`Spec` of ``name``; raises :class:`UnknownNameError`."""
        if name in self._explicit:
            return self._explicit[name]
        eps = self._discover()
        if name in eps:
            return eps[name]
        known = self.available()
        # compared in lower case, so "KSG" suggests "ksg"
        lowered = {k.lower(): k for k in known}
        close = difflib.get_close_matches(name.lower(), list(lowered), n=1)
        hint = f" Did you mean {lowered[close[0]]!r}?" if close else ""
        raise UnknownNameError(
            f"unknown {self.kind} {name!r}.{hint} Available: {', '.join(known) or '(none)'}"
        )

    def factory(self, name: str) -> Callable[..., Any]:
        """The factory of ``name``, importing its entry point on first use."""
        if name in self._loaded:
            return self._loaded[name]
        spec = self.spec(name)
        fac = spec.factory
        if fac is None:
            fac = self._load(spec)
        self._loaded[name] = fac
        return fac

    def _load(self, spec: Spec) -> Callable[..., Any]:
        target = spec.entry_point or ""
        where = f" (from {spec.distribution})" if spec.distribution else ""
        try:
            module, _, attr = target.partition(":")
            import importlib

            obj: Any = importlib.import_module(module.strip())
            for part in attr.strip().split("."):
                obj = getattr(obj, part)
        except Exception as exc:  # any failure of a plugin is reported as its own
            reason = f"{type(exc).__name__}: {exc}"
            raise PluginLoadError(
                f"{self.kind} plugin {spec.name!r} = {target!r}{where} failed to load: {reason}",
                reason,
            ) from exc
        if not callable(obj):
            raise PluginLoadError(
                f"{self.kind} plugin {spec.name!r} = {target!r}{where} is not callable",
                f"{target!r} is not callable",
            )
        return obj

    def describe(self) -> list[PluginInfo]:
        """Every registered name with its distribution, version and load status.

        Loads each entry point (that is how a broken one is found); a failure
        is reported in its ``status``, never raised, so one broken plugin does
        not hide the others.
        """
        out = []
        owners: dict[str, list[str]] | None = None  # module -> distributions, read once
        for name in self.available():
            spec = self.spec(name)
            try:
                self.factory(name)
                status = "ok"
            except PluginLoadError as exc:
                status = f"failed: {exc.reason}"
            dist, version = spec.distribution, spec.version
            if dist is None and spec.factory is not None:
                if owners is None:
                    owners = metadata.packages_distributions()
                dist, version = _owner(spec.factory, owners)
            out.append(PluginInfo(self.kind, name, dist, version, status))
        return out

    def get(self, name: str | type | Any, /, **params: Any) -> T:
        """Make a new object from ``name`` with ``params``.

        ``name`` may also be a class (instantiated with ``params``) or, when the
        registry has a ``base``, an existing instance (returned as is; giving
        ``params`` with an instance is an error).
        """
        if isinstance(name, str):
            name, params = self._namespaced(name, params)
            spec_defaults = dict(self.spec(name).defaults)
            spec_defaults.update(params)
            factory = self.factory(name)
            self._check_params(name, factory, spec_defaults)
            return factory(**spec_defaults)
        if isinstance(name, type):
            self._check_params(name.__name__, name, params)
            return name(**params)
        if self.base is not None and isinstance(name, self.base):
            if params:
                raise TypeError(
                    f"cannot pass parameters {sorted(params)} together with a {self.kind} instance"
                )
            return name
        raise TypeError(
            f"{self.kind} must be a registered name (str), a class or an instance, got {name!r}"
        )

    def _namespaced(self, name: str, params: dict[str, Any]) -> tuple[str, dict[str, Any]]:
        """``"prefix:rest"`` for a registered ``prefix`` whose factory declares
        ``registry_namespace = "param"``: the factory of ``prefix`` with
        ``param=rest`` (e.g. ``"gym:Pendulum-v1"``); other names unchanged."""
        if ":" not in name or name in self._explicit or name in self._discover():
            return name, params
        prefix, _, rest = name.partition(":")
        if prefix not in self.available():
            return name, params
        param = getattr(self.factory(prefix), "registry_namespace", None)
        if not param:
            return name, params
        return prefix, {param: rest, **params}

    def _check_params(self, name: str, factory: Callable[..., Any], params: dict) -> None:
        """Refuse keyword parameters the factory does not take, listing the valid ones.

        Factories that take ``**kwargs`` (or whose signature cannot be read) are
        left to check their own parameters.
        """
        try:
            sig = inspect.signature(factory)
        except (TypeError, ValueError):
            return
        valid = []
        for p in sig.parameters.values():
            if p.kind is p.VAR_KEYWORD:
                return
            if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY):
                valid.append(p.name)
        unknown = [k for k in params if k not in valid]
        if not unknown:
            return
        bad = unknown[0]
        close = difflib.get_close_matches(bad, valid, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        what = "parameter" if len(unknown) == 1 else "parameters"
        raise TypeError(
            f"{self.kind} {name!r} got unexpected {what} "
            f"{', '.join(map(repr, unknown))}{hint}; valid are: {', '.join(valid) or '(none)'}"
        )

    def verbs(self) -> tuple[Callable[..., T], Callable[..., None], Callable[[], list[str]]]:
        """``(get, register, available)``: the module-level API of a plugin kind."""
        return self.get, self.register, self.available

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self.available()

    def __repr__(self) -> str:
        return f"Registry(kind={self.kind!r}, group={self.group!r})"


def _owner(
    factory: Callable[..., Any], owners: dict[str, list[str]]
) -> tuple[str | None, str | None]:
    """(distribution, version) of the installed distribution holding ``factory``'s module."""
    top = (getattr(factory, "__module__", None) or "").partition(".")[0]
    dists = owners.get(top) if top else None
    if not dists:
        return None, None
    try:
        return dists[0], metadata.version(dists[0])
    except metadata.PackageNotFoundError:  # pragma: no cover - a half-installed dist
        return dists[0], None
