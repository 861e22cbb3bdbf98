"""Conformance checks every learner must pass (built-in or plugin).

Like the estimator checks of :mod:`infomotiv.testing`: small ``check_*`` functions,
each taking a factory (a zero-argument callable returning a fresh learner,
always with the same parameters and seed) and raising ``AssertionError`` on
failure. :func:`check_learner` runs them all; :func:`learner_checks` yields
them for pytest parametrisation::

    @pytest.mark.parametrize("check", learner_checks())
    def test_conformance(check):
        check(lambda: learners.get("mylearner", n_params=5, seed=0))
"""

from __future__ import annotations

import pickle
from collections.abc import Callable

import numpy as np

from ..learners.base import Learner
from ._common import conformance_check, get_params
from ._common import raises as _raises

__all__ = ["check_learner", "learner_checks", "LEARNER_CHECKS"]

Factory = Callable[[], Learner]


def _rewards(thetas: np.ndarray) -> np.ndarray:
    """A smooth test objective (negative shifted sphere), higher is better."""
    return -np.sum((thetas - 1.0) ** 2, axis=1)


def _run(opt: Learner, batches: int) -> list[np.ndarray]:
    asked = []
    for _ in range(batches):
        thetas = opt.ask()
        asked.append(thetas.copy())
        opt.tell(_rewards(thetas))
    return asked


@conformance_check
def check_is_learner(make: Factory) -> None:
    opt = make()
    assert isinstance(opt, Learner), f"{opt!r} does not derive from Learner"
    params = get_params(opt)
    clone = type(opt)(**params)
    assert np.array_equal(clone.ask(), make().ask()), (
        "get_params() does not round-trip: the clone asks for other thetas"
    )
    assert repr(opt).startswith(type(opt).__name__), f"repr {opt!r} does not name the class"
    assert opt.batch == 0 and not opt.pending, (
        f"a new learner has batch {opt.batch}, pending {opt.pending}: expected 0, False"
    )


@conformance_check
def check_ask_shape(make: Factory) -> None:
    opt = make()
    thetas = opt.ask()
    assert isinstance(thetas, np.ndarray) and thetas.dtype == np.float64, (
        f"ask() returned {type(thetas).__name__} of dtype {getattr(thetas, 'dtype', None)}, "
        "not a float64 array"
    )
    want = (opt.population, opt.n_params)
    assert thetas.shape == want, f"ask() returned shape {thetas.shape}, not {want}"
    assert np.isfinite(thetas).all(), "ask() returned NaN or inf"
    assert opt.mu.shape == opt.sigma.shape == (opt.n_params,), (
        f"mu {opt.mu.shape}, sigma {opt.sigma.shape}: expected ({opt.n_params},)"
    )


@conformance_check
def check_caller_owns_arrays(make: Factory) -> None:
    a, b = make(), make()
    ta = a.ask()
    b.ask()
    rewards = _rewards(ta)
    ta += 1e3  # the caller's array: changing it must not change the learner
    a.tell(rewards)
    b.tell(rewards)
    assert np.array_equal(a.mu, b.mu) and np.array_equal(a.sigma, b.sigma), (
        "changing the array ask() returned changed the learner"
    )
    mu = a.mu
    mu += 1.0
    sigma = a.sigma
    sigma *= 2.0
    assert np.array_equal(a.mu, b.mu) and np.array_equal(a.sigma, b.sigma), (
        "changing the arrays .mu / .sigma returned changed the learner (return copies)"
    )


@conformance_check
def check_call_order(make: Factory) -> None:
    opt = make()
    _raises(RuntimeError, lambda: opt.tell(np.zeros(opt.population)), "tell before ask")
    opt.ask()
    _raises(RuntimeError, opt.ask, "ask twice")
    opt.tell(np.zeros(opt.population))
    _raises(RuntimeError, lambda: opt.tell(np.zeros(opt.population)), "tell twice")
    assert opt.batch == 1, f"batch is {opt.batch} after one ask and tell"


@conformance_check
def check_bad_rewards(make: Factory) -> None:
    opt, ref = make(), make()
    thetas = opt.ask()
    ref.ask()
    p = opt.population
    good = _rewards(thetas)
    nan, inf = good.copy(), good.copy()
    nan[0] = np.nan
    inf[-1] = np.inf
    for bad, what in (
        (good[:-1], "too few rewards"),
        (np.append(good, 0.0), "too many rewards"),
        (good.reshape(1, p), "2-D rewards"),
        (nan, "NaN reward"),
        (inf, "inf reward"),
    ):
        _raises(ValueError, lambda bad=bad: opt.tell(bad), what)
        assert opt.pending, f"{what}: the pending ask was dropped"
    _raises(TypeError, lambda: opt.tell(np.array(["a"] * p)), "string rewards")
    opt.tell(good)  # the rejected tells changed nothing: same as a clean run
    ref.tell(good)
    assert np.array_equal(opt.mu, ref.mu) and np.array_equal(opt.sigma, ref.sigma), (
        "a rejected tell changed mu or sigma"
    )
    assert np.array_equal(opt.ask(), ref.ask()), "a rejected tell changed the next ask"


@conformance_check
def check_reproducible(make: Factory) -> None:
    a, b = _run(make(), 4), _run(make(), 4)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True)), "same seed, different asks"


@conformance_check
def check_resume(make: Factory) -> None:
    whole = make()
    asked = _run(whole, 6)
    part = make()
    _run(part, 2)
    state = pickle.loads(pickle.dumps(part.state_dict()))
    _run(part, 1)  # moving on must not change the saved state
    resumed = make()
    resumed.load_state_dict(state)
    assert resumed.batch == 2, f"resumed at batch {resumed.batch}, saved at 2"
    rest = _run(resumed, 4)
    assert all(np.array_equal(x, y) for x, y in zip(asked[2:], rest, strict=True)), (
        "resume is not exact"
    )
    assert np.array_equal(resumed.mu, whole.mu) and np.array_equal(resumed.sigma, whole.sigma), (
        "resume is not exact: mu or sigma differ at the end"
    )
    # a state saved between ask and tell resumes the pending ask
    mid = make()
    _run(mid, 1)
    pending = mid.ask()
    state = mid.state_dict()
    again = make()
    again.load_state_dict(state)
    assert again.pending, "a state saved between ask and tell lost the pending ask"
    _raises(RuntimeError, again.ask, "ask after loading a pending state")
    again.tell(_rewards(pending))
    mid.tell(_rewards(pending))
    assert np.array_equal(again.ask(), mid.ask()), "resume of a pending ask is not exact"


@conformance_check
def check_best_tracking(make: Factory) -> None:
    opt = make()
    told = []
    for _ in range(5):
        thetas = opt.ask()
        r = _rewards(thetas)
        opt.tell(r)
        told.extend(zip(r, thetas, strict=True))
    best_r, best_theta = max(told, key=lambda rt: rt[0])
    assert opt.best_reward == best_r, f"best_reward {opt.best_reward}, highest told {best_r}"
    assert np.array_equal(opt.best_theta, best_theta), (
        "best_theta is not the row that earned best_reward"
    )


LEARNER_CHECKS: tuple[Callable[[Factory], None], ...] = (
    check_is_learner,
    check_ask_shape,
    check_caller_owns_arrays,
    check_call_order,
    check_bad_rewards,
    check_reproducible,
    check_resume,
    check_best_tracking,
)


def learner_checks() -> tuple[Callable[[Factory], None], ...]:
    """The learner conformance checks, for ``pytest.mark.parametrize``."""
    return LEARNER_CHECKS


def check_learner(make: Factory) -> None:
    """Run every learner conformance check on learners made by ``make()``."""
    for check in LEARNER_CHECKS:
        check(make)
