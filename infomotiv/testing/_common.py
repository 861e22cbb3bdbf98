"""Helpers shared by the conformance checks."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any


def conformance_check(fn: Callable[[Any], None]) -> Callable[[Any], None]:
    """Make a check fail only with ``AssertionError``.

    A component that raises something else inside a check (an ``AttributeError``
    from a method, a ``PicklingError``) fails the check with an
    ``AssertionError`` naming the check and the original error (chained), so a
    plugin's test reports a failed property, not a traceback from the kit.
    """

    @functools.wraps(fn)
    def check(make: Callable[[], Any]) -> None:
        try:
            fn(make)
        except AssertionError:
            raise
        except Exception as e:
            raise AssertionError(
                f"{fn.__name__}: the component raised {type(e).__name__}: {e}"
            ) from e

    return check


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
    """``obj.get_params()``, or an ``AssertionError`` saying why it failed.

    The usual cause is a constructor parameter stored under another name
    (``self.n_bins = bins``): ``get_params`` reads each parameter back by the
    name the constructor gives it, and the message names the parameter(s).
    """
    try:
        params = obj.get_params()
    except AttributeError as exc:
        names = getattr(type(obj), "_param_names", lambda: [])()
        missing = [n for n in names if not hasattr(obj, n)]
        which = f"parameter(s) {', '.join(map(repr, missing))}" if missing else "a parameter"
        raise AssertionError(
            f"get_params() of {type(obj).__name__} failed ({exc}): the constructor's "
            f"{which} must be stored unchanged as attributes of the same name "
            "(self.<name> = <name>), which get_params() reads"
        ) from exc
    assert isinstance(params, dict), f"get_params() returned {type(params).__name__}, not a dict"
    return params


def check_params_round_trip(obj: Any) -> dict[str, Any]:
    """``get_params()`` is a dict that rebuilds an equal object; returns it."""
    params = get_params(obj)
    clone = type(obj)(**params)
    assert repr(clone) == repr(obj), f"get_params() does not round-trip: {clone!r} != {obj!r}"
    assert repr(obj).startswith(type(obj).__name__), f"repr {obj!r} does not name the class"
    return params
