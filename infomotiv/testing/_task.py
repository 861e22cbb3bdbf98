"""Conformance checks every task must pass (built-in or plugin).

Each ``check_*`` takes a factory (a zero-argument callable returning a fresh
task, always with the same parameters) and raises ``AssertionError`` on
failure. Episodes are short when the factory makes them short (pass a small
``horizon``): the suite runs about a dozen of them.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..tasks.base import Episode, Task
from ._common import check_params_round_trip, conformance_check, raises

__all__ = ["check_task", "task_checks", "TASK_CHECKS"]

Factory = Callable[[], Task]


def _thetas(task: Task, rows: int = 3, seed: int = 0) -> np.ndarray:
    """Small random controllers (std 0.5), plus the zero controller first."""
    rng = np.random.default_rng(seed)
    out = 0.5 * rng.standard_normal((rows, task.n_params))
    out[0] = 0.0
    return out


def _same(a: Episode, b: Episode) -> bool:
    return a.r_ex == b.r_ex and np.array_equal(a.sensors, b.sensors)


@conformance_check
def check_is_task(make: Factory) -> None:
    task = make()
    assert isinstance(task, Task), f"{task!r} does not derive from Task"
    check_params_round_trip(task)
    assert isinstance(task.n_params, int) and task.n_params >= 1, task.n_params
    assert isinstance(task.horizon, int) and task.horizon >= 1, task.horizon
    assert math.isfinite(task.reward_scale) and task.reward_scale > 0, task.reward_scale
    names = task.sensor_names
    assert isinstance(names, tuple) and names and all(isinstance(n, str) for n in names)
    ranges = np.asarray(task.sensor_ranges, dtype=float)
    assert ranges.shape == (len(names), 2), f"sensor_ranges has shape {ranges.shape}"
    assert np.isfinite(ranges).all() and (ranges[:, 0] < ranges[:, 1]).all(), ranges
    cols = task.intrinsic_columns
    assert cols and all(0 <= c < len(names) for c in cols), (
        f"intrinsic_columns {cols} are not columns of the {len(names)} sensors"
    )
    est, params = task.irf_estimator
    assert isinstance(est, str) and isinstance(params, dict), (
        f"irf_estimator {task.irf_estimator!r} is not (name, params)"
    )


@conformance_check
def check_episode(make: Factory) -> None:
    task = make()
    for theta in _thetas(task):
        ep = task.evaluate(theta, seed=0)
        assert isinstance(ep, Episode), f"evaluate returned {type(ep).__name__}"
        assert isinstance(ep.r_ex, float) and math.isfinite(ep.r_ex), (
            f"r_ex {ep.r_ex!r} is not a finite float"
        )
        s = ep.sensors
        assert isinstance(s, np.ndarray) and s.dtype == np.float64, (
            f"sensors are {type(s).__name__} of dtype {getattr(s, 'dtype', None)}, not float64"
        )
        want = (task.horizon, len(task.sensor_names))
        if getattr(task, "fixed_horizon", True):
            assert s.shape == want, f"sensors have shape {s.shape}, not (horizon, sensors) {want}"
        else:  # an episode may end before the horizon, after at least one step
            assert s.ndim == 2 and s.shape[1] == want[1] and 1 <= s.shape[0] <= want[0], (
                f"sensors have shape {s.shape}, not (1..horizon, sensors) {want}"
            )
        assert np.isfinite(s).all(), "sensor stream holds NaN or inf"
        assert isinstance(ep.info, dict), f"info is {type(ep.info).__name__}, not a dict"


@conformance_check
def check_deterministic(make: Factory) -> None:
    theta = _thetas(make(), seed=1)[1]
    a, b = make(), make()
    assert _same(a.evaluate(theta, seed=3), b.evaluate(theta, seed=3)), "two tasks differ"
    assert _same(a.evaluate(theta, seed=3), a.evaluate(theta, seed=3)), "repeat differs"


@conformance_check
def check_batch_equals_rows(make: Factory) -> None:
    task = make()
    thetas = _thetas(task, rows=3, seed=2)
    seeds = [0, 5, 7]
    batch = task.evaluate_batch(thetas, seeds)
    assert len(batch) == 3, f"evaluate_batch of 3 rows returned {len(batch)} episodes"
    for theta, s, ep in zip(thetas, seeds, batch, strict=True):
        assert _same(ep, task.evaluate(theta, seed=s)), "evaluate_batch != evaluate row by row"


@conformance_check
def check_caller_owns_theta(make: Factory) -> None:
    task = make()
    thetas = _thetas(task, rows=2, seed=4)
    before = thetas.copy()
    task.evaluate(thetas[1])
    task.evaluate_batch(thetas)
    assert np.array_equal(thetas, before), "evaluate changed the caller's theta"


@conformance_check
def check_bad_theta(make: Factory) -> None:
    task = make()
    n = task.n_params
    nan = np.zeros(n)
    nan[0] = np.nan
    raises(ValueError, lambda: task.evaluate(np.zeros(n + 1)), "theta too long")
    raises(ValueError, lambda: task.evaluate(np.zeros((1, n))), "2-D theta")
    raises(ValueError, lambda: task.evaluate(nan), "NaN in theta")
    raises(TypeError, lambda: task.evaluate(np.array(["a"] * n)), "string theta")
    raises(ValueError, lambda: task.evaluate_batch(np.zeros((2, n + 1))), "batch of wrong width")
    raises(ValueError, lambda: task.evaluate_batch(np.zeros((2, n)), [0]), "too few seeds")


TASK_CHECKS: tuple[Callable[[Factory], None], ...] = (
    check_is_task,
    check_episode,
    check_deterministic,
    check_batch_equals_rows,
    check_caller_owns_theta,
    check_bad_theta,
)


def task_checks() -> tuple[Callable[[Factory], None], ...]:
    """The task conformance checks, for ``pytest.mark.parametrize``."""
    return TASK_CHECKS


def check_task(make: Factory) -> None:
    """Run every task conformance check on tasks made by ``make()``."""
    for check in TASK_CHECKS:
        check(make)
