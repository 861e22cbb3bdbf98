"""The conformance kit has teeth: each check rejects a component broken for it.

A plugin author relies on :mod:`infomotiv.testing` only if every check is shown
to fail. For every check of every kind this file has at least one deliberately
broken component (a small subclass of a correct reference component, with one
bug) and asserts

* the check rejects it with an ``AssertionError`` whose message names the
  fault (``pytest.raises(..., match=...)``), and
* every *other* check of the suite accepts it (except those listed in the
  case's ``also``, each with its reason), so the check is not made redundant
  by a weaker one: without it the bug would pass the suite.

The reference components (one per kind) pass the whole suite, so a broken
one differs from a conforming one by its bug alone. A check added to the kit
without a broken component here fails :func:`test_every_check_has_a_broken_component`.
"""

from __future__ import annotations

import math
import pickle
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

from infomotiv.combiners import Combiner
from infomotiv.estimators import Estimator
from infomotiv.experiments.engines import Engine
from infomotiv.learners import Learner
from infomotiv.tasks.base import Episode, Task
from infomotiv.testing import (
    COMBINER_CHECKS,
    ENGINE_CHECKS,
    ESTIMATOR_CHECKS,
    LEARNER_CHECKS,
    TASK_CHECKS,
    check_combiner,
    check_engine,
    check_estimator,
    check_learner,
    check_task,
)

SUITES = {
    "estimator": ESTIMATOR_CHECKS,
    "learner": LEARNER_CHECKS,
    "task": TASK_CHECKS,
    "combiner": COMBINER_CHECKS,
    "engine": ENGINE_CHECKS,
}
_LOG_2PI_E = math.log(2.0 * math.pi * math.e)


# ---------------------------------------------------------------------------
# reference components: correct, small, each passes its whole suite
# ---------------------------------------------------------------------------
def _logdet(X: np.ndarray, ddof: int = 0) -> float:
    return float(np.linalg.slogdet(np.atleast_2d(np.cov(X, rowvar=False, ddof=ddof)))[1])


class Gauss(Estimator):
    """Closed-form Gaussian entropy and MI (Cover & Thomas 2006, Eq. 8.56)."""

    name = "kit-gauss"
    discrete = False

    def __init__(self, base: Any = 2, ddof: int = 0) -> None:
        self.base = base
        self.ddof = ddof

    def _entropy(self, X):
        return 0.5 * (X.shape[1] * _LOG_2PI_E + _logdet(X, self.ddof))

    def _mutual_information(self, X, Y):
        return 0.5 * (
            _logdet(X, self.ddof) + _logdet(Y, self.ddof) - _logdet(np.hstack([X, Y]), self.ddof)
        )


class Gauss2(Gauss):
    """Needs two columns (like the pairwise estimator) and refuses fewer."""

    min_columns = 2

    def _entropy(self, X):
        if X.shape[1] < 2:
            raise ValueError(f"x needs at least 2 columns, got {X.shape[1]}")
        return super()._entropy(X)


class Search(Learner):
    """A small evolution strategy: mu moves along the reward-weighted steps."""

    name = "kit-search"

    def __init__(self, n_params: int = 3, sigma_init: float = 0.5, seed: int = 0) -> None:
        mu, sigma = self._init_search_space(n_params, None, sigma_init)
        self.seed = seed
        self._setup(mu, sigma, 4, seed)

    def _ask(self):
        return self._mu + self._sigma * self._rng.standard_normal((self.population, self.n_params))

    def _update(self, thetas, rewards):
        w = (rewards - rewards.mean()) / (rewards.std() + 1e-12)
        return {"mu": self._mu + 0.1 * w @ (thetas - self._mu), "sigma": 0.95 * self._sigma}


class Leaky(Task):
    """x' = 0.9 x + tanh(theta . (x, 1)) + 0.1 noise(seed); R_ex = -sum x^2."""

    name = "kit-leaky"

    def __init__(self, horizon: int = 15) -> None:
        self.horizon = horizon
        self.n_params = 2
        self.reward_scale = float(horizon)
        self.sensor_names = ("x", "u")
        self.sensor_ranges = np.array([[-10.0, 10.0], [-1.0, 1.0]])

    def _x0(self, seed: int) -> float:
        return 0.5

    def _episode(self, th: np.ndarray, seed: int) -> Episode:
        noise = 0.1 * np.random.default_rng(seed).standard_normal(self.horizon)
        x, out = self._x0(seed), np.empty((self.horizon, 2))
        for t in range(self.horizon):
            u = math.tanh(th[0] * x + th[1])
            x = 0.9 * x + u + noise[t]
            out[t] = x, u
        return Episode(float(-np.sum(out[:, 0] ** 2)), out, {"x_final": x})

    def evaluate(self, theta, seed=0):
        return self._episode(self.check_theta(theta), seed)


class Linear(Combiner):
    """R = R_ex + gamma * scale * R_in."""

    name = "kit-linear"

    def __init__(self, gamma: float = 0.1, scale: float = 10.0) -> None:
        self.gamma = gamma
        self.scale = scale

    def weight(self, batch):
        return self.gamma * self.scale

    def _combine(self, r_ex, r_in, w):
        return r_ex + w * r_in


class Serial(Engine):
    """Runs every item here, in order."""

    name = "kit-serial"

    def __init__(self) -> None:
        pass

    def map_unordered(self, fn, items):
        for i, item in enumerate(items):
            yield i, fn(item)


# ---------------------------------------------------------------------------
# broken estimators (one bug each)
# ---------------------------------------------------------------------------
class DuckEstimator:
    """Has the methods but does not derive from Estimator."""

    def __init__(self, base: Any = 2) -> None:
        self.base = base
        self._est = Gauss(base=base)

    def get_params(self):
        return {"base": self.base}

    def __repr__(self):
        return f"DuckEstimator(base={self.base!r})"

    def entropy(self, x):
        return self._est.entropy(x)

    def mutual_information(self, x, y):
        return self._est.mutual_information(x, y)

    def predictive_information(self, s, lag=1):
        return self._est.predictive_information(s, lag=lag)


class FirstTrialOnly(Gauss):
    """Reads a list of trials as its first trial alone (pools nothing)."""

    def mutual_information(self, x, y):
        if isinstance(x, list):
            x, y = x[0], y[0]
        return super().mutual_information(x, y)


class ShiftedParam(Gauss):
    """Stores k + 1 ("k counts the point itself"): a clone has another k."""

    def __init__(self, base: Any = 2, k: int = 3) -> None:
        super().__init__(base=base)
        self.k = k + 1


class RenamedParam(Gauss):
    """Stores ``bins`` as ``n_bins``: get_params() cannot read it back."""

    def __init__(self, base: Any = 2, bins: int = 4) -> None:
        super().__init__(base=base)
        self.n_bins = bins


class Float32Entropy(Gauss):
    def entropy(self, x):
        return np.float32(super().entropy(x))


class UnseededJitter(Gauss):
    """Adds tie-breaking noise (1e-10) from an unseeded generator, like a careless KSG."""

    def _mutual_information(self, X, Y):
        rng = np.random.default_rng()
        return super()._mutual_information(
            X + 1e-10 * rng.standard_normal(X.shape), Y + 1e-10 * rng.standard_normal(Y.shape)
        )


class AsymmetricMI(Gauss):
    """Forgets to centre y in its marginal (E[yy'] for Cov y): I(X;Y) != I(Y;X)."""

    def _mutual_information(self, X, Y):
        second_moment = float(np.linalg.slogdet(np.atleast_2d(Y.T @ Y / len(Y)))[1])
        return 0.5 * (_logdet(X) + second_moment - _logdet(np.hstack([X, Y])))


class LagIgnored(Gauss):
    def _predictive_information(self, S, lag):
        return self._mutual_information(S[:-1], S[1:])


class NegatedMI(Gauss):
    """H(X,Y) - H(X) - H(Y): the sign of MI flipped."""

    def _mutual_information(self, X, Y):
        return -super()._mutual_information(X, Y)


class AlwaysBits(Gauss):
    """Ignores ``base``: always reports bits."""

    @property
    def _log_base(self):
        return math.log(2.0)


class OneDFastPath(Gauss):
    """1-D input takes a 'fast path' with the unbiased variance."""

    def entropy(self, x):
        if np.ndim(x) == 1:
            return Gauss(base=self.base, ddof=1).entropy(x)
        return super().entropy(x)


class Gauss2Accepts1D(Gauss):
    """Says it needs two columns but takes one silently."""

    min_columns = 2


class DropsNonFinite(Gauss):
    """Drops rows with NaN or inf instead of refusing them."""

    _kernel_flags_not_finite = True

    @staticmethod
    def _finite(*arrays):
        keep = np.logical_and.reduce([np.isfinite(a).all(axis=1) for a in arrays])
        return [np.ascontiguousarray(a[keep]) for a in arrays]

    def _entropy(self, X):
        return super()._entropy(*self._finite(X))

    def _mutual_information(self, X, Y):
        return super()._mutual_information(*self._finite(X, Y))


class VagueMessage(Gauss):
    """Refuses NaN, but the message does not say which argument holds it."""

    _kernel_flags_not_finite = True

    def _entropy(self, X):
        if not np.isfinite(X).all():
            raise ValueError("the array contains NaN or inf")
        return super()._entropy(X)

    def _mutual_information(self, X, Y):
        if not (np.isfinite(X).all() and np.isfinite(Y).all()):
            raise ValueError("the array contains NaN or inf")
        return super()._mutual_information(X, Y)


class DequantisesIntegers(Gauss):
    """Adds uniform noise to integer data ("dequantisation"): ints != floats."""

    def entropy(self, x):
        if np.asarray(x).dtype.kind in "iu":
            x = x + np.random.default_rng(0).uniform(size=np.shape(x))
        return super().entropy(x)


class RaisesInside(Gauss):
    """Entropy crashes with a TypeError: the kit reports an AssertionError."""

    def entropy(self, x):
        raise TypeError("unsupported operand")


# ---------------------------------------------------------------------------
# broken learners
# ---------------------------------------------------------------------------
class DuckLearner:
    """Delegates everything to a Search but does not derive from Learner."""

    def __init__(self, n_params: int = 3, sigma_init: float = 0.5, seed: int = 0) -> None:
        self._inner = Search(n_params, sigma_init, seed)

    def __getattr__(self, name):
        return getattr(self.__dict__["_inner"], name)

    def __repr__(self):
        return "DuckLearner" + repr(self._inner)[len("Search") :]


class SeedZeroIsNone(Search):
    """Stores seed 0 as None (``seed or None``): a clone is unseeded."""

    def __init__(self, n_params: int = 3, sigma_init: float = 0.5, seed: int = 0) -> None:
        super().__init__(n_params, sigma_init, seed)
        self.seed = seed or None


class Float32Ask(Search):
    def _ask(self):
        return super()._ask().astype(np.float32)


class AskReturnsOwnArray(Search):
    def ask(self):
        super().ask()
        return self._pending


class MuIsAView(Search):
    @property
    def mu(self):
        return self._mu


class TellTwiceUpdatesAgain(Search):
    """A second tell() updates again with the last population."""

    def ask(self):
        thetas = super().ask()
        self._last = self._pending
        return thetas

    def tell(self, rewards):
        if self._pending is None:
            self._pending = getattr(self, "_last", None)
        super().tell(rewards)


class AskTwiceRedraws(Search):
    """A second ask() silently replaces the pending population."""

    def ask(self):
        self._pending = None
        return super().ask()


class NaNIsWorst(Search):
    """Turns NaN and inf rewards into finite ones instead of refusing them."""

    def _check_rewards(self, rewards):
        r = np.asarray(rewards, dtype=float)
        if r.shape != (self.population,):
            raise ValueError(f"rewards must have shape ({self.population},), got {r.shape}")
        return np.nan_to_num(r, nan=-1e300, posinf=1e300, neginf=-1e300)


class DropsPendingOnError(Search):
    def tell(self, rewards):
        try:
            super().tell(rewards)
        except ValueError:
            self._pending = None
            raise


class GlobalRandomSigma(Search):
    """After the first batch the step size jitters with numpy's global generator."""

    def _update(self, thetas, rewards):
        new = super()._update(thetas, rewards)
        if self._batch >= 1:
            new["sigma"] = new["sigma"] * math.exp(0.01 * np.random.standard_normal())  # noqa: NPY002 (the bug)
        return new


class ForgetsGenerator(Search):
    """load_state_dict restores everything but the random generator."""

    def load_state_dict(self, state):
        rng = self._rng
        super().load_state_dict(state)
        self._rng = rng


class BestIsTheMean(Search):
    """Records the search mean as best_theta instead of the row that earned the reward."""

    def tell(self, rewards):
        before = self._best_reward
        mu = self._mu.copy()
        super().tell(rewards)
        if self._best_reward != before:
            self._best_theta = mu


# ---------------------------------------------------------------------------
# broken tasks
# ---------------------------------------------------------------------------
class DuckTask:
    def __init__(self, horizon: int = 15) -> None:
        self._t = Leaky(horizon)

    def __getattr__(self, name):
        return getattr(self.__dict__["_t"], name)


class FlatRanges(Leaky):
    def __init__(self, horizon: int = 15) -> None:
        super().__init__(horizon)
        self.sensor_ranges = np.array([-10.0, 10.0])


class ColumnOutOfRange(Leaky):
    @property
    def intrinsic_columns(self):
        return (0, 2)


class RecordsInitialState(Leaky):
    """Records x0 too: horizon + 1 rows."""

    def evaluate(self, theta, seed=0):
        ep = super().evaluate(theta, seed)
        ep.sensors = np.vstack([[self._x0(seed), 0.0], ep.sensors])
        return ep


class Float32Sensors(Leaky):
    def evaluate(self, theta, seed=0):
        ep = super().evaluate(theta, seed)
        ep.sensors = ep.sensors.astype(np.float32)
        return ep


class StartDrawnAtConstruction(Leaky):
    """Draws its start state once, from an unseeded generator, when made."""

    def __init__(self, horizon: int = 15) -> None:
        super().__init__(horizon)
        self._start = float(np.random.default_rng().uniform(0.0, 1.0))

    def _x0(self, seed):
        return self._start


class BatchIgnoresSeeds(Leaky):
    def evaluate_batch(self, thetas, seeds=None):
        arr = self.check_thetas(thetas)
        if seeds is not None and len(seeds) != arr.shape[0]:
            raise ValueError("one seed per row")
        return [self.evaluate(row, seed=0) for row in arr]


class ClipsThetaInPlace(Leaky):
    """Saturates theta to [-0.1, 0.1] in the caller's array."""

    def evaluate(self, theta, seed=0):
        theta = np.asarray(theta)
        if theta.dtype.kind == "f":
            np.clip(theta, -0.1, 0.1, out=theta)
        return super().evaluate(theta, seed)

    def evaluate_batch(self, thetas, seeds=None):
        thetas = np.asarray(thetas)
        if thetas.dtype.kind == "f":
            np.clip(thetas, -0.1, 0.1, out=thetas)
        return super().evaluate_batch(thetas, seeds)


class TruncatesTheta(Leaky):
    """Uses the first n_params entries of a longer theta."""

    def evaluate(self, theta, seed=0):
        return super().evaluate(np.asarray(theta)[: self.n_params], seed)


# ---------------------------------------------------------------------------
# broken combiners
# ---------------------------------------------------------------------------
class DuckCombiner:
    def __init__(self, gamma: float = 0.1, scale: float = 10.0) -> None:
        self._c = Linear(gamma, scale)

    def __getattr__(self, name):
        if name == "_c":  # not set yet while unpickling
            raise AttributeError(name)
        return getattr(self._c, name)

    def __call__(self, r_ex, r_in, *, batch):
        return self._c(r_ex, r_in, batch=batch)


class AlphaWeight(Linear):
    weight_name = "alpha"


class OverflowingSchedule(Linear):
    """w = gamma * scale * 10^batch: inf by batch 1000."""

    def weight(self, batch):
        with np.errstate(over="ignore"):
            return float(self.gamma * self.scale * np.float64(10.0) ** batch)


class NormalisesByBatchMax(Linear):
    """Divides r_in by the batch's largest value: an element alone gives another answer."""

    def _combine(self, r_ex, r_in, w):
        return r_ex + w * r_in / np.max(r_in)


class CapsRexInPlace(Linear):
    """Caps R_ex at 100 in the caller's array."""

    def _combine(self, r_ex, r_in, w):
        np.minimum(r_ex, 100.0, out=r_ex)
        return r_ex + w * r_in


class TruncatesBatch(Linear):
    def __call__(self, r_ex, r_in, *, batch):
        return super().__call__(r_ex, r_in, batch=int(batch))


class LambdaSchedule(Linear):
    """Holds a lambda: cannot be pickled (sweep workers need to)."""

    def __init__(self, gamma: float = 0.1, scale: float = 10.0) -> None:
        super().__init__(gamma, scale)
        self._schedule = lambda batch: gamma * scale

    def weight(self, batch):
        return self._schedule(batch)


class PickleLosesScale(Linear):
    """Its pickled state leaves out scale (a 'cache'), which comes back as 1."""

    def __getstate__(self):
        return {"gamma": self.gamma}

    def __setstate__(self, state):
        self.gamma, self.scale = state["gamma"], 1.0


# ---------------------------------------------------------------------------
# broken engines
# ---------------------------------------------------------------------------
class DuckEngine:
    def __init__(self) -> None:
        pass

    def get_params(self):
        return {}

    def __repr__(self):
        return "DuckEngine()"

    def map_unordered(self, fn, items):
        return Serial().map_unordered(fn, items)


class IndexByValue(Serial):
    """Reports items.index(item) as the index: duplicates collide."""

    def map_unordered(self, fn, items):
        for item in items:
            yield items.index(item), fn(item)


class ProbesFirstItem(Serial):
    """Looks at items[0] to size its workers: fails on no items."""

    def map_unordered(self, fn, items):
        _ = items[0]
        yield from super().map_unordered(fn, items)


class SwallowsErrors(Serial):
    def map_unordered(self, fn, items):
        for i, item in enumerate(items):
            try:
                yield i, fn(item)
            except Exception:
                continue


class WrapsErrors(Serial):
    def map_unordered(self, fn, items):
        try:
            yield from super().map_unordered(fn, items)
        except Exception as e:
            raise RuntimeError("a worker failed") from e


# ---------------------------------------------------------------------------
# the cases
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    kind: str
    check: str  # the check that must reject the component
    make: Any  # factory
    match: str  # regex the AssertionError's message must match
    also: dict[str, str] = field(default_factory=dict)  # other rejecting checks: why


CASES = [
    # estimators
    Case("estimator", "check_is_estimator", DuckEstimator, "does not derive from Estimator"),
    Case("estimator", "check_is_estimator", lambda: ShiftedParam(k=3), "does not round-trip"),
    Case(
        "estimator",
        "check_is_estimator",
        RenamedParam,
        r"get_params\(\) of RenamedParam failed .*bins.*same name",
        also={"check_units": "reads get_params() to vary base"},
    ),
    Case("estimator", "check_returns_finite_floats", Float32Entropy, "expected float, got float32"),
    Case("estimator", "check_deterministic", UnseededJitter, "two estimators made alike give"),
    Case("estimator", "check_mi_symmetric", AsymmetricMI, r"I\(X;Y\)=.* != I\(Y;X\)"),
    Case("estimator", "check_pi_is_lagged_mi", LagIgnored, r"PI at lag 3 = .* != MI"),
    Case("estimator", "check_dependence_detected", NegatedMI, "not above MI of independent data"),
    Case("estimator", "check_units", AlwaysBits, r"base=2 gives .* bits, base='e'"),
    Case("estimator", "check_one_d_equals_column", OneDFastPath, "H of 1-D x = .* != H of x as a"),
    Case("estimator", "check_one_d_equals_column", Gauss2Accepts1D, "1-D data: did not raise"),
    Case("estimator", "check_bad_input", DropsNonFinite, "entropy with NaN: did not raise"),
    Case("estimator", "check_bad_input", VagueMessage, "message does not name y"),
    Case("estimator", "check_integer_input", DequantisesIntegers, "H of integer data = .* != H"),
    Case("estimator", "check_trials_pool", FirstTrialOnly, r"pooled MI .* != MI"),
    # learners
    Case("learner", "check_is_learner", DuckLearner, "does not derive from Learner"),
    Case("learner", "check_is_learner", SeedZeroIsNone, "does not round-trip: the clone asks"),
    Case("learner", "check_ask_shape", Float32Ask, "not a float64 array"),
    Case("learner", "check_caller_owns_arrays", AskReturnsOwnArray, "the array ask.. returned"),
    Case("learner", "check_caller_owns_arrays", MuIsAView, r"\.mu / \.sigma returned changed"),
    Case("learner", "check_call_order", TellTwiceUpdatesAgain, "tell twice: did not raise"),
    Case(
        "learner",
        "check_call_order",
        AskTwiceRedraws,
        "ask twice: did not raise",
        also={"check_resume": "asks again after loading a pending state"},
    ),
    Case("learner", "check_bad_rewards", NaNIsWorst, "NaN reward: did not raise"),
    Case("learner", "check_bad_rewards", DropsPendingOnError, "the pending ask was dropped"),
    Case(
        "learner",
        "check_reproducible",
        GlobalRandomSigma,
        "same seed, different asks",
        also={"check_resume": "compares two learners too, so it needs reproducibility"},
    ),
    Case("learner", "check_resume", ForgetsGenerator, "resume is not exact"),
    Case("learner", "check_best_tracking", BestIsTheMean, "best_theta is not the row"),
    # tasks
    Case("task", "check_is_task", DuckTask, "does not derive from Task"),
    Case("task", "check_is_task", FlatRanges, r"sensor_ranges has shape \(2,\)"),
    Case("task", "check_is_task", ColumnOutOfRange, r"intrinsic_columns \(0, 2\) are not columns"),
    Case("task", "check_episode", RecordsInitialState, r"shape \(16, 2\), not \(horizon"),
    Case("task", "check_episode", Float32Sensors, "dtype float32, not float64"),
    Case("task", "check_deterministic", StartDrawnAtConstruction, "two tasks differ"),
    Case("task", "check_batch_equals_rows", BatchIgnoresSeeds, "evaluate_batch != evaluate row"),
    Case("task", "check_caller_owns_theta", ClipsThetaInPlace, "changed the caller's theta"),
    Case("task", "check_bad_theta", TruncatesTheta, "theta too long: did not raise"),
    # combiners
    Case("combiner", "check_is_combiner", DuckCombiner, "does not derive from Combiner"),
    Case("combiner", "check_is_combiner", AlphaWeight, "weight_name 'alpha'"),
    Case("combiner", "check_weight", OverflowingSchedule, r"weight\(1000\) = inf"),
    Case("combiner", "check_vectorised", NormalisesByBatchMax, "array != element-wise"),
    Case("combiner", "check_inputs_unchanged", CapsRexInPlace, "changed its input"),
    Case("combiner", "check_bad_input", TruncatesBatch, "fractional batch: did not raise"),
    Case("combiner", "check_picklable", LambdaSchedule, "check_picklable: the component raised"),
    Case("combiner", "check_picklable", PickleLosesScale, "pickled copy differs"),
    # engines
    Case("engine", "check_is_engine", DuckEngine, "does not derive from Engine"),
    Case("engine", "check_maps_every_item_once", IndexByValue, "each item must come back once"),
    Case("engine", "check_empty_and_single", ProbesFirstItem, "raised IndexError"),
    Case("engine", "check_error_reaches_caller", SwallowsErrors, "silently dropped"),
    Case("engine", "check_error_reaches_caller", WrapsErrors, "raised RuntimeError: a worker"),
]


def _check(kind: str, name: str):
    (fn,) = [c for c in SUITES[kind] if c.__name__ == name]
    return fn


def _id(case: Case) -> str:
    make = case.make
    return f"{case.check}-{getattr(make, '__name__', '') or make().__class__.__name__}"


@pytest.mark.parametrize("case", CASES, ids=_id)
def test_the_check_rejects_its_broken_component(case):
    with pytest.raises(AssertionError, match=case.match):
        _check(case.kind, case.check)(case.make)


@pytest.mark.parametrize("case", CASES, ids=_id)
def test_no_other_check_rejects_it(case):
    """Without the check the bug would pass the suite (bar the listed ``also``)."""
    for check in SUITES[case.kind]:
        if check.__name__ == case.check:
            continue
        if check.__name__ in case.also:
            with pytest.raises(AssertionError):
                check(case.make)
        else:
            check(case.make)  # accepts the component


@pytest.mark.parametrize(
    "run, make",
    [
        (check_estimator, Gauss),
        (check_estimator, lambda: Gauss(base="e", ddof=1)),
        (check_estimator, Gauss2),
        (check_learner, Search),
        (check_task, Leaky),
        (check_combiner, Linear),
        (check_engine, Serial),
    ],
    ids=lambda x: getattr(x, "__name__", ""),
)
def test_reference_components_pass_the_whole_suite(run, make):
    run(make)


@pytest.mark.parametrize("kind", SUITES)
def test_every_check_has_a_broken_component(kind):
    covered = {c.check for c in CASES if c.kind == kind}
    names = {c.__name__ for c in SUITES[kind]}
    assert names <= covered, f"checks without a broken component: {sorted(names - covered)}"
    assert covered <= names, f"cases name unknown checks: {sorted(covered - names)}"


def test_a_component_raising_inside_a_check_fails_with_assertion_error():
    """issue 23 point 7: the kit reports AssertionError, chaining the original error."""
    with pytest.raises(AssertionError, match="the component raised TypeError") as info:
        _check("estimator", "check_returns_finite_floats")(RaisesInside)
    assert isinstance(info.value.__cause__, TypeError)
    with pytest.raises(AssertionError, match="check_estimator|check_returns_finite_floats"):
        check_estimator(RaisesInside)


def test_the_broken_components_are_broken_as_described():
    """Spot checks that the bugs are real, independent of the kit."""
    s = np.random.default_rng(0).normal(size=(300, 1))
    x, y = s[:, 0], s[:, 0] + np.random.default_rng(1).normal(size=300)
    assert AsymmetricMI().mutual_information(x, y) != AsymmetricMI().mutual_information(y, x)
    assert NegatedMI().mutual_information(x, y) < 0 < Gauss().mutual_information(x, y)
    assert pickle.loads(pickle.dumps(PickleLosesScale())).scale == 1.0
    assert RecordsInitialState().evaluate(np.zeros(2)).sensors.shape == (16, 2)
