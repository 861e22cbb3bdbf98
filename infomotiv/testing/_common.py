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


def check_params_round_trip(obj: Any) -> dict[str, Any]:
    """``get_params()`` is a dict that rebuilds an equal object; returns it."""
    params = obj.get_params()
    assert isinstance(params, dict), f"get_params() returned {type(params).__name__}"
    clone = type(obj)(**params)
    assert repr(clone) == repr(obj), f"get_params() does not round-trip: {clone!r} != {obj!r}"
    assert repr(obj).startswith(type(obj).__name__), f"repr {obj!r} does not name the class"
    return params
