"""Conformance checks every sweep engine must pass (built-in or plugin).

Each ``check_*`` takes a factory (a zero-argument callable returning a fresh
engine) and raises ``AssertionError`` on failure. The mapped functions are
module-level and picklable, as a sweep's are, so process and cluster engines
can ship them.
"""

from __future__ import annotations

from collections.abc import Callable

from ..experiments.engines import Engine
from ._common import check_params_round_trip, conformance_check

__all__ = ["check_engine", "engine_checks", "ENGINE_CHECKS"]

Factory = Callable[[], Engine]


class EngineCheckError(ValueError):
    """Raised by :func:`fails_on_three`; an engine must hand it back to the caller."""


def square(x: int) -> int:
    """The mapped function of the checks (picklable, pure)."""
    return x * x


def fails_on_three(x: int) -> int:
    """Like :func:`square`, but raises for ``x == 3``."""
    if x == 3:
        raise EngineCheckError("item 3 fails")
    return x * x


@conformance_check
def check_is_engine(make: Factory) -> None:
    eng = make()
    assert isinstance(eng, Engine), f"{eng!r} does not derive from Engine"
    check_params_round_trip(eng)


@conformance_check
def check_maps_every_item_once(make: Factory) -> None:
    items = [5, 1, 4, 1, 0, 7, 2]
    got = list(make().map_unordered(square, items))
    for pair in got:
        assert isinstance(pair, tuple) and len(pair) == 2, f"expected (index, result), got {pair}"
    idx = sorted(i for i, _ in got)
    assert idx == list(range(len(items))), f"indices {idx}: each item must come back once"
    for i, r in got:
        assert r == items[i] ** 2, f"item {i}: result {r}, expected {items[i] ** 2}"


@conformance_check
def check_empty_and_single(make: Factory) -> None:
    assert list(make().map_unordered(square, [])) == [], "no items must yield nothing"
    assert list(make().map_unordered(square, [6])) == [(0, 36)]


@conformance_check
def check_error_reaches_caller(make: Factory) -> None:
    try:
        list(make().map_unordered(fails_on_three, [1, 2, 3, 4]))
    except EngineCheckError as e:
        assert "item 3" in str(e), f"the error lost its message: {e}"
        return
    except Exception as e:
        raise AssertionError(
            f"a failing item raised {type(e).__name__}: {e}, not the function's own error"
        ) from e
    raise AssertionError("a failing item was silently dropped")


ENGINE_CHECKS: tuple[Callable[[Factory], None], ...] = (
    check_is_engine,
    check_maps_every_item_once,
    check_empty_and_single,
    check_error_reaches_caller,
)


def engine_checks() -> tuple[Callable[[Factory], None], ...]:
    """The engine conformance checks, for ``pytest.mark.parametrize``."""
    return ENGINE_CHECKS


def check_engine(make: Factory) -> None:
    """Run every engine conformance check on engines made by ``make()``."""
    for check in ENGINE_CHECKS:
        check(make)
