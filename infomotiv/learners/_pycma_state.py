"""A pycma ``CMAEvolutionStrategy`` as JSON-able values and numpy arrays, and back.

pycma has no state export of its own and its object graph (the strategy, its
sampler, step-size adaptation, options, termination bookkeeping, ...) is what
a bit-identical resume needs, so this walks that graph: every attribute of
every object of a class of the ``cma`` package is stored, numpy arrays as
arrays, scalars as scalars, containers as tagged JSON structures. It is a
restricted pickle written as JSON: decoding only ever creates objects of
classes of the ``cma`` package (``cls.__new__`` and the stored attributes, no
constructor, no code from the state) and refers to functions and classes of
``cma`` and ``numpy`` by name. The layout depends on pycma's internals, so a
state records ``cma.__version__`` and is refused by another version.

Tags (dicts with one marker key): ``{"__ref": i}`` (an object met before:
shared references and the cycles pycma has, e.g. its logger's ``es``),
``{"__obj": "module:Class", "__id": i, "attrs": [[name, value], ...], "items": [...]}``
(``items`` for dict subclasses, ``seq`` for list subclasses),
``{"__dict": [[k, v], ...], "__id": i}``,
``{"__list": [...], "__id": i}``, ``{"__tuple": [...]}``,
``{"__array": ndarray, "__id": i}``, ``{"__range": [start, stop, step]}`` (and
``__slice``), ``{"__np": "<f8", "value": x}`` (numpy
scalars keep their type), ``{"__name": "module:qualname"}`` (a function or
class), ``{"__method": "module:Class.name", "self": ...}`` (a method of a
``cma`` class bound to an object of the state) and ``{"__randn": True}``
(the learner's normal sampler, bound anew on decoding).
"""

from __future__ import annotations

import importlib
import types
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["encode_es", "decode_es"]

_CLASS_MODULES = ("cma.",)
_NAME_MODULES = ("cma.", "numpy")
_SCALARS = (type(None), bool, int, float, str)


def _qualified(obj: Any) -> str:
    return f"{obj.__module__}:{obj.__qualname__}"


def _from_name(name: str, modules: tuple[str, ...]) -> Any:
    module, _, qual = name.partition(":")
    if not any(module == m.rstrip(".") or module.startswith(m) for m in modules):
        raise ValueError(f"pycma state refers to {name!r}, outside {', '.join(modules)}")
    obj: Any = importlib.import_module(module)
    for part in qual.split("."):
        obj = getattr(obj, part)
    return obj


def encode_es(es: Any, randn: Callable[..., np.ndarray]) -> dict[str, Any]:
    """``es`` (a ``cma.CMAEvolutionStrategy``) as a tree of JSON values and arrays.

    ``randn`` is the sampler the strategy was given (stored as a tag). Raises
    ``TypeError`` naming the attribute if the graph holds something else
    (e.g. a user's lambda in the options).
    """
    import cma

    memo: dict[int, int] = {}
    keep: list[Any] = []  # keeps encoded objects alive, so their ids stay unique

    def enc(o: Any, path: str) -> Any:
        if isinstance(o, _SCALARS):
            return o
        if o is randn or (
            isinstance(o, types.MethodType)
            and isinstance(randn, types.MethodType)
            and o.__self__ is randn.__self__
            and o.__func__ is randn.__func__
        ):
            return {"__randn": True}
        if isinstance(o, np.generic):
            return {"__np": o.dtype.str, "value": o.item()}
        if isinstance(o, (range, slice)):
            return {"__" + type(o).__name__: [o.start, o.stop, o.step]}
        if isinstance(o, tuple):
            return {"__tuple": [enc(v, f"{path}[{i}]") for i, v in enumerate(o)]}
        if isinstance(o, types.MethodType) and isinstance(o.__func__, types.FunctionType):
            # pycma binds its own methods into its state (alleviate_conditioning
            # sets gp.tf_pheno / tf_geno = es._tfp / es._tfg)
            name = _qualified(o.__func__)
            _from_name(name, _CLASS_MODULES)
            return {"__method": name, "self": enc(o.__self__, f"{path}.__self__")}
        if id(o) in memo:
            return {"__ref": memo[id(o)]}
        if isinstance(o, (types.FunctionType, types.BuiltinFunctionType, type)) or (
            callable(o) and type(o).__name__ == "_ArrayFunctionDispatcher"
        ):
            name = _qualified(o)
            _from_name(name, _NAME_MODULES if not isinstance(o, type) else _CLASS_MODULES)
            return {"__name": name}
        i = memo[id(o)] = len(memo)
        keep.append(o)
        if isinstance(o, np.ndarray):
            if o.dtype.kind not in "biuf":
                raise TypeError(f"pycma state: {path} is an array of dtype {o.dtype}")
            # the memory order is kept: BLAS rounds F- and C-ordered products differently
            return {"__array": o.copy(order="K"), "__id": i}
        if type(o) is list:
            return {"__list": [enc(v, f"{path}[{j}]") for j, v in enumerate(o)], "__id": i}
        if type(o) is dict:
            return {"__dict": _items(o, path), "__id": i}
        cls = type(o)
        if cls.__module__.startswith(_CLASS_MODULES) and hasattr(o, "__dict__"):
            out = {
                "__obj": _qualified(cls),
                "__id": i,
                # pairs, not an object: their order is the order of first
                # meeting (an "__id" before its "__ref"s), which a JSON writer
                # that sorts keys would change
                "attrs": [[k, enc(v, f"{path}.{k}")] for k, v in vars(o).items()],
            }
            if isinstance(o, dict):
                out["items"] = _items(o, path)
            elif isinstance(o, list):
                out["seq"] = [enc(v, f"{path}[{j}]") for j, v in enumerate(o)]
            elif isinstance(o, (tuple, set, frozenset)):
                raise TypeError(
                    f"pycma state: {path} is a {cls.__qualname__}, a {type(o)} subclass"
                )
            return out
        raise TypeError(
            f"pycma state: {path} is a {cls.__module__}.{cls.__qualname__}, which cannot be "
            "stored as JSON values and arrays"
        )

    def _items(d: dict, path: str) -> list[list[Any]]:
        return [[enc(k, f"{path} key"), enc(v, f"{path}[{k!r}]")] for k, v in d.items()]

    return {"cma_version": cma.__version__, "es": enc(es, "es")}


def decode_es(state: dict[str, Any], randn: Callable[..., np.ndarray]) -> Any:
    """The strategy stored by :func:`encode_es`, drawing its normals from ``randn``."""
    import cma

    if not isinstance(state, dict) or "es" not in state or "cma_version" not in state:
        raise ValueError("not a pycma state from encode_es()")
    if state["cma_version"] != cma.__version__:
        raise ValueError(
            f"the CMA state was saved with cma {state['cma_version']}; this is cma "
            f"{cma.__version__}, whose internals may differ: resume with that version"
        )
    memo: dict[int, Any] = {}

    def dec(t: Any) -> Any:
        if isinstance(t, _SCALARS):
            return t
        if isinstance(t, list):  # only inside tags; plain lists are tagged
            raise ValueError("malformed pycma state: an untagged list")
        if not isinstance(t, dict):
            raise ValueError(f"malformed pycma state: a {type(t).__name__}")
        if "__ref" in t:
            return memo[t["__ref"]]
        if "__randn" in t:
            return randn
        if "__np" in t:
            return np.dtype(t["__np"]).type(t["value"])
        if "__range" in t:
            return range(*t["__range"])
        if "__slice" in t:
            return slice(*t["__slice"])
        if "__tuple" in t:
            return tuple(dec(v) for v in t["__tuple"])
        if "__name" in t:
            return _from_name(t["__name"], _NAME_MODULES)
        if "__method" in t:
            func = _from_name(t["__method"], _CLASS_MODULES)
            if not isinstance(func, types.FunctionType):
                raise ValueError(f"malformed pycma state: {t['__method']} is not a function")
            return types.MethodType(func, dec(t["self"]))
        if "__array" in t:
            a = memo[t["__id"]] = np.array(t["__array"], copy=True, order="K")
            return a
        if "__list" in t:
            lst: list[Any] = []
            memo[t["__id"]] = lst
            lst.extend(dec(v) for v in t["__list"])
            return lst
        if "__dict" in t:
            d: dict[Any, Any] = {}
            memo[t["__id"]] = d
            for k, v in t["__dict"]:
                d[dec(k)] = dec(v)
            return d
        if "__obj" in t:
            cls = _from_name(t["__obj"], _CLASS_MODULES)
            if not isinstance(cls, type):
                raise ValueError(f"malformed pycma state: {t['__obj']} is not a class")
            obj = cls.__new__(cls)
            memo[t["__id"]] = obj
            for k, v in t["attrs"]:
                obj.__dict__[k] = dec(v)
            for k, v in t.get("items", ()):
                dict.__setitem__(obj, dec(k), dec(v))
            if "seq" in t:
                list.extend(obj, [dec(v) for v in t["seq"]])
            return obj
        raise ValueError(f"malformed pycma state: unknown tag {sorted(t)}")

    return dec(state["es"])
