"""Helpers shared by the conformance checks."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def raises(exc: type | tuple[type, ...], fn: Callable[[], Any], what: str) -> None:
    """Assert that ``fn()`` raises ``exc`` (and nothing else); ``what`` names the case."""
    try:
        fn()
    except exc:
        return
    except Exception as e:  # reported as a failure of the check
        raise AssertionError(f"{what}: raised {type(e).__name__}: {e}, not {exc}") from e
    raise AssertionError(f"{what}: did not raise {exc}")


def get_params(obj: Any) -> dict[str, Any]:
    """``obj.get_params()``; a constructor parameter stored under another name (so
    that ``get_params`` cannot read it back) fails as an AssertionError naming it."""
    try:
        return obj.get_params()
    except AttributeError as exc:
        names = getattr(type(obj), "_param_names", lambda: [])()
        missing = [n for n in names if not hasattr(obj, n)]
        which = f"parameter(s) {', '.join(map(repr, missing))}" if missing else "a parameter"
        raise AssertionError(
            f"{type(obj).__name__}.get_params() raised AttributeError ({exc}): the "
            f"constructor's {which} must be stored unchanged as attributes of the same "
            "name (self.<name> = <name>), which get_params() reads"
        ) from exc


def check_params_round_trip(obj: Any) -> dict[str, Any]:
    """``get_params()`` is a dict that rebuilds an equal object; returns it."""
    params = get_params(obj)
    assert isinstance(params, dict), f"get_params() returned {type(params).__name__}"
    clone = type(obj)(**params)
    assert repr(clone) == repr(obj), f"get_params() does not round-trip: {clone!r} != {obj!r}"
    assert repr(obj).startswith(type(obj).__name__), f"repr {obj!r} does not name the class"
    return params
