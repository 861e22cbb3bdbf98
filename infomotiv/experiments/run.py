r"""One learning run: a task, a learner, an intrinsic reward and a combiner.

>>> from infomotiv import experiments
>>> res = experiments.run(task="cartpole-swingup", irf="pi", gamma=0.0125,
...                       batches=10, seed=0)                  # doctest: +SKIP
>>> res.r_ex, res.r_in, res.reward, res.beta                   # doctest: +SKIP

Per batch n (Zahedi, Martius & Ay 2013, sec. "Cart-Pole Swing-Up"):

1. the learner proposes its population, ``thetas = learner.ask()`` (PGPE: 2
   rollouts of symmetric pairs, 4 policies);
2. the task runs every episode, giving R_ex and the sensor stream S (an
   episode whose simulation fails, ``tasks.SimulationUnstableError``, counts
   as a failed one where the task has a ``failure_r_ex``: that R_ex, the
   batch's lowest valid R_in, and ``[batch, episode]`` in the record's
   ``unstable_episodes``; one warning line each);
3. the intrinsic reward of each episode is computed by the estimator on the
   task's intrinsic sensor columns: ``irf="pi"`` the one-step predictive
   information I(S_{t+1}; S_t), ``irf="entropy"`` H(S_t), ``None`` nothing
   (R_in = 0). With the binned estimator the values are normalised by their
   bound log|S| (the paper: I(S_{t+1};S_t) <= H(S_t) <= log|S|), so R_in lies in
   [0, 1]; the default binning is 30 bins per column on the task's
   ``sensor_ranges`` (the paper does not state its binning);
4. the combiner gives the learner's reward, for the linear one
   R = R_ex + beta(gamma) R_in with beta = gamma T max_t R_ex(t) (Eq. beta);
5. ``learner.tell(R)``.

The result holds per-batch means over the batch's rollouts of R_ex, R_in and
R, the weight beta of each batch, the best policy (highest R_ex of any
evaluated policy) and the wall time. With gamma = 0 the learner sees R_ex
alone, so one run serves every IRF: ``irf=["entropy", "pi"]`` logs the R_in of
each without letting it act. Records, checkpoints and locks are kept by
:mod:`.store`.
"""

from __future__ import annotations

import inspect
import math
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from .. import combiners, estimators, learners, tasks
from .._validation import check_choice, check_int, check_real
from ..combiners import (
    DecayingCombiner,
    ExponentialCombiner,
    LinearCombiner,
    MultiplicativeCombiner,
)
from ..learners.pgpe import PGPE
from . import store
from .store import RunResult, load_result, run_id, save_result

__all__ = [
    "RunResult", "run", "run_config", "save_result", "load_result", "run_id", "IRFS", "PAPER_PGPE",
]  # fmt: skip

#: the intrinsic reward functions
IRFS = ("pi", "entropy", None)
#: the paper's PGPE settings for the cart-pole (alpha, sigma_init, m_init, 2 rollouts)
PAPER_PGPE: dict[str, Any] = {"alpha": 0.1, "sigma_init": 5.0, "m_init": -math.inf, "rollouts": 2}
#: default batches (the paper: B = 10000)
PAPER_BATCHES = 10000
#: seconds between checkpoints of a run with ``out`` and ``save_every=None``
SAVE_INTERVAL = 60.0
#: seconds the first batch may take before "compiling (first run only)" is shown
_COMPILE_NOTICE_AFTER = 2.0

#: run() arguments that do not change a run's numbers (not in its configuration)
RUN_OPTIONS = ("out", "save_every", "progress", "resume", "threads", "wait")


def _accepts(factory: Any, name: str) -> bool:
    try:
        params = inspect.signature(factory).parameters
    except (TypeError, ValueError):
        return True
    return name in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


def _check_params(value: Any, name: str) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise TypeError(f"{name} must be a dict of keyword parameters, got {value!r}")
    return dict(value)


def _check_irf(irf: Any, gamma: float) -> str | list[str] | None:
    """One IRF name (or None), or a sorted list of them for a shared gamma = 0 run."""
    if not isinstance(irf, (list, tuple)):
        check_choice(irf, "irf", IRFS)
        if irf is None and gamma != 0.0:
            raise ValueError(f"irf=None means no intrinsic reward: gamma must be 0, got {gamma}")
        return irf
    names = sorted(set(irf), key=str)
    for name in names:
        check_choice(name, "irf", IRFS[:-1])
    if not names:
        raise ValueError("irf is an empty list; give an IRF name, a list of them or None")
    if len(names) == 1:
        return names[0]  # the same run (and run_id) as irf=<that name>
    if gamma != 0.0:
        raise ValueError(
            f"a list of IRFs ({names}) is a shared run learning from R_ex alone: "
            f"gamma must be 0, got {gamma}"
        )
    return names


def _make_irf(
    irf: str | None,
    task: tasks.Task,
    estimator: str | None,
    estimator_params: dict[str, Any],
    seed: int = 0,
) -> tuple[Callable[[np.ndarray], float] | None, str, dict[str, Any]]:
    """The IRF of one episode's sensors, and the estimator name and params used.

    The intrinsic columns are mapped affinely from the task's ``sensor_ranges``
    to [-1, 1], so one bin range serves every column (the pairwise estimator
    needs that); for the binned and pairwise estimators the defaults are the
    task's ``irf_estimator`` params, ``range=(-1, 1)`` and ``normalise=True``
    (divided by log|S|, or by the sum of the pairs' bounds) unless the task's
    params say otherwise. The pairwise estimator's sensor pairs are drawn from
    the run's ``seed`` (unless ``estimator_params`` give a ``seed`` or the
    pairs) and stored as the explicit list ``pairs`` in the returned params,
    so the run's config records them.
    """
    name, task_defaults = task.irf_estimator
    if estimator is None:
        estimator = name
    params = dict(task_defaults) if estimator == name else {}
    params.update(estimator_params)
    if irf is None:
        return None, estimator, params
    cols = list(task.intrinsic_columns)
    if estimator in ("binned", "pairwise"):
        params.setdefault("bins", 30)
        params.setdefault("range", (-1.0, 1.0))
        params.setdefault("normalise", True)
    if estimator == "pairwise":
        params.setdefault("seed", seed)
        if not params.get("redraw", False):
            draw = estimators.get(estimator, **params)
            params["pairs"] = [list(p) for p in draw.draw_pairs(len(cols))]
    est = estimators.get(estimator, **params)
    lo, hi = np.asarray(task.sensor_ranges, dtype=np.float64)[cols].T
    scale, shift = 2.0 / (hi - lo), -(hi + lo) / (hi - lo)
    return _IRF(irf, est, cols, scale, shift), estimator, params


class _IRF:
    """One IRF of a run: ``irf`` ("pi" or "entropy") of an episode's intrinsic
    columns mapped to [-1, 1] (``s[:, cols] * scale + shift``).

    Called with one episode's sensors it uses the estimator's public method;
    :meth:`batch` gives the values of a whole population in one call where the
    estimator has a fast path (:meth:`.Estimator._batch_irf`), the same numbers.
    """

    def __init__(
        self, irf: str, est: Any, cols: list[int], scale: np.ndarray, shift: np.ndarray
    ) -> None:
        self.irf, self.est, self.cols = irf, est, cols
        self.scale, self.shift = scale, shift
        self._cols = np.asarray(cols, dtype=np.int64)
        self._scale = np.ascontiguousarray(scale, dtype=np.float64)
        self._shift = np.ascontiguousarray(shift, dtype=np.float64)

    def __call__(self, s: np.ndarray) -> float:
        x = s[:, self.cols] * self.scale + self.shift
        if self.irf == "pi":
            return self.est.predictive_information(x, lag=1)
        return self.est.entropy(x)

    def batch(self, S: np.ndarray) -> np.ndarray | None:
        """Values of the episodes ``S[:, p, :]`` of S (T, P, D), or None (no fast path)."""
        return self.est._batch_irf(self.irf, S, self._cols, self._scale, self._shift)


def run(
    task: str | tasks.Task = "cartpole-swingup",
    learner: str = "pgpe",
    irf: str | Sequence[str] | None = "pi",
    estimator: str | None = None,
    combiner: str = "linear",
    gamma: float = 0.0,
    batches: int | None = None,
    seed: int = 0,
    task_params: dict[str, Any] | None = None,
    learner_params: dict[str, Any] | None = None,
    estimator_params: dict[str, Any] | None = None,
    combiner_params: dict[str, Any] | None = None,
    out: str | Path | None = None,
    save_every: int | None = None,
    progress: bool | Callable[[int, int], None] = False,
    resume: bool = True,
    threads: int | None = None,
    wait: bool = True,
) -> RunResult:
    """Run ``batches`` learning batches and return the per-batch record.

    Parameters
    ----------
    task : registered task name (or a Task instance), default "cartpole-swingup".
    learner : registered learner, default "pgpe". For "pgpe" the defaults are the
        paper's for the task (``task.paper_pgpe``; cart-pole :data:`PAPER_PGPE`:
        alpha 0.1, sigma_init 5, m_init -inf, 2 rollouts); ``learner_params``
        override them. ``n_params`` comes from the
        task and ``seed`` from this function.
    irf : "pi", "entropy", None (no intrinsic reward; then gamma must be 0), or
        a list of IRFs with gamma = 0: one run learning from R_ex alone that
        logs the R_in of each (``r_in_by_irf``; ``r_in`` is the first in sorted
        order), shared by the gamma = 0 cells of every IRF of a sweep.
    estimator : registered estimator for the IRF; default the task's
        ``irf_estimator`` (cart-pole: "binned", 30 bins; hexapods: "pairwise",
        20 pairs of 10 x 10 bins). The intrinsic columns are mapped from the
        task's ``sensor_ranges`` to [-1, 1]; binned and pairwise default to
        ``range=(-1, 1)`` and ``normalise=True`` (R_in in [0, 1], divided by
        log|S|); ``estimator_params`` override.
    combiner : registered combiner, default "linear"; made with ``gamma`` and,
        where it takes one, ``scale = task.reward_scale``, plus ``combiner_params``.
    gamma : the IRF's weight gamma (the paper: 0 to 5 %, i.e. 0 to 0.05).
    batches : number of learning batches; default the task's ``paper_batches``
        (cart-pole: 10000); a task without one (a rescue wall height the paper
        did not run) needs it given.
    seed : seeds the learner (and the tasks' start perturbation seeds).
    out : directory; if given, the record is written there (atomically, as
        ``<run_id>.npz`` + ``.json``) at every checkpoint and at the end, under
        the lock ``<run_id>.lock`` (see :class:`.store.RunLock`).
    save_every : batches between checkpoints; None (default): a checkpoint
        whenever :data:`SAVE_INTERVAL` (60) seconds have passed since the
        previous one, so a run of a few seconds writes only its final record
        and a killed run loses at most a minute.
    progress : True for a tqdm progress bar, or a callable ``f(done, total)``.
    resume : with ``out``, return a complete record of the same configuration
        found there instead of recomputing it, and continue an interrupted run
        from its last checkpoint (``<run_id>.ckpt.npz`` + ``.ckpt.json``: the
        learner's state_dict, the seed generator and the record so far); the
        result is bit-identical to an uninterrupted run. ``False`` always
        starts afresh. A damaged record is reported (one warning line) and
        the run redone.
    threads : threads of the run's numba kernels, BLAS (through threadpoolctl
        where installed) and the task's parallel episodes; default: unchanged
        (all cores). Does not change the numbers, so it is not part of the
        configuration.
    wait : with ``out``, when another process holds the run's lock: wait for
        it and return its record (True), or raise :class:`.store.RunLocked`.

    Returns
    -------
    RunResult
    """
    if save_every is not None:
        save_every = check_int(save_every, "save_every", minimum=1)
    if threads is not None:
        threads = check_int(threads, "threads", minimum=1)
    the_task, opt, comb, irf_names, irf_fns, config = _setup(
        task, learner, irf, estimator, combiner, gamma, batches, seed, task_params,
        learner_params, estimator_params, combiner_params,
    )  # fmt: skip
    batches, seed = config["batches"], config["seed"]
    name = run_id(config)
    base = None if out is None else Path(out) / name

    # per batch: R_ex, R (combined), beta, and the R_in of each IRF (row i: irf_names[i])
    r_ex, reward, beta = np.zeros(batches), np.zeros(batches), np.zeros(batches)
    r_in = np.zeros((len(irf_names), batches))
    best_theta = np.asarray(opt.mu, dtype=np.float64).copy()
    best_r_ex = -math.inf
    # task seeds: only used by tasks with a start perturbation
    seed_rng = np.random.default_rng([seed, 0x7A5C])
    start, wall_before = 0, 0.0
    cpu_before: float | None = 0.0
    unstable: list[list[int]] = []  # [batch, episode] of failed simulations

    with store.RunSlot(base, config, resume=resume, wait=wait) as slot:
        if slot.record is not None:  # complete already (computed earlier, or by another)
            return slot.record
        ckpt = slot.checkpoint
        if ckpt is not None:
            start, wall_before = ckpt["done"], ckpt["wall_time"]
            cpu_before = ckpt.get("cpu_time")  # None: a checkpoint written before it was kept
            r_ex[:start], r_in[:, :start] = ckpt["r_ex"], ckpt["r_in"]
            reward[:start], beta[:start] = ckpt["reward"], ckpt["beta"]
            best_theta, best_r_ex = ckpt["best_theta"], ckpt["best_r_ex"]
            opt.load_state_dict(ckpt["learner"])
            seed_rng.bit_generator.state = ckpt["seed_rng"]
            unstable = [[int(b), int(e)] for b, e in ckpt.get("unstable", [])]
        t0, c0 = time.perf_counter(), time.process_time()
        fast = _FastPath.make(the_task, opt, comb, irf_fns, batches)
        evaluate = _evaluator(the_task, threads)

        def means(done: int) -> None:
            """The per-batch means of the batches the fast path kept per episode."""
            if fast is not None:
                fast.means(done, r_ex, r_in, reward)

        def draw_seeds(n_rows: int) -> list[int]:
            if fast is not None:
                fast.catch_up(seed_rng)
            return seed_rng.integers(0, 2**31 - 1, n_rows).tolist()

        def record(done: int) -> RunResult:
            means(done)
            by_irf = {} if len(irf_names) == 1 else {
                k: r_in[i, :done].copy() for i, k in enumerate(irf_names)
            }  # fmt: skip
            return RunResult(
                r_ex=r_ex[:done].copy(), r_in=r_in[0, :done].copy(),
                reward=reward[:done].copy(), beta=beta[:done].copy(),
                best_theta=best_theta.copy(), best_r_ex=float(best_r_ex),
                mu=np.asarray(opt.mu), sigma=np.asarray(opt.sigma),
                wall_time=wall_before + time.perf_counter() - t0, config=config,
                cpu_time=None if cpu_before is None else cpu_before + time.process_time() - c0,
                batches_done=done, r_in_by_irf=by_irf,
                unstable_episodes=[list(u) for u in unstable],
            )  # fmt: skip

        def checkpoint(done: int) -> None:
            res = record(done)
            if fast is not None:
                fast.catch_up(seed_rng)  # the generator's state as if every batch drew
            slot.save_checkpoint(res, {
                "config": config, "done": done, "wall_time": res.wall_time,
                "cpu_time": res.cpu_time,
                "r_ex": res.r_ex, "r_in": r_in[:, :done].copy(), "reward": res.reward,
                "beta": res.beta, "best_theta": res.best_theta, "best_r_ex": res.best_r_ex,
                "learner": opt.state_dict(), "seed_rng": seed_rng.bit_generator.state,
                "unstable": [list(u) for u in unstable],
            })  # fmt: skip

        def batch(n: int) -> None:
            """One batch of the paper's algorithm (steps 1-5 of the module docstring)."""
            nonlocal best_r_ex, best_theta
            if fast is not None:
                done = fast.batch(n, seed_rng)
                if done is not None:
                    k, thetas = done
                    if k >= 0:
                        best_r_ex = float(fast.ex[n, k])
                        best_theta = thetas[k].copy()
                    beta[n] = fast.weight
                    return
                # asked (and seeds drawn where they matter); evaluated the long way below
                thetas, seeds = fast.thetas, fast.seeds
                if seeds is None:
                    seeds = draw_seeds(thetas.shape[0])
            else:
                thetas = opt.ask()
                seeds = draw_seeds(thetas.shape[0])
            eps, failed = _evaluate_guarded(evaluate, the_task, thetas, seeds)
            for k, why in failed:
                unstable.append([n, k])
                store.logger.warning(
                    "warning: %s, batch %d, episode %d: %s; counted as a failed episode "
                    "(R_ex = %g)", name, n, k, why, the_task.failure_r_ex,
                )  # fmt: skip
            ex = np.array([the_task.failure_r_ex if e is None else e.r_ex for e in eps])
            inn = np.array([_irf_values(fn, eps) for fn in irf_fns])
            # the first IRF's R_in: with several (gamma = 0) its weight is 0, R = R_ex
            rew = np.asarray(comb(ex, inn[0], batch=n), dtype=np.float64)
            opt.tell(rew)
            k = int(np.argmax(ex))
            if ex[k] > best_r_ex:
                best_r_ex = float(ex[k])
                best_theta = thetas[k].copy()
            r_ex[n], reward[n], beta[n] = ex.mean(), rew.mean(), comb.weight(n)
            r_in[:, n] = inn.mean(axis=1)
            if fast is not None:
                fast.best_r_ex = best_r_ex

        if fast is not None:
            fast.best_r_ex = best_r_ex
        callback = progress if callable(progress) else None
        bar = None
        last_save = time.monotonic()
        with _thread_limits(threads):
            try:
                for n in range(start, batches):
                    if bar is None and progress is True:
                        with _compile_notice():
                            batch(n)
                        bar = _bar(batches, n + 1, name)  # started after the compilation
                    else:
                        batch(n)
                        if bar is not None:
                            bar.update(1)
                    if callback is not None:
                        callback(n + 1, batches)
                    slot.refresh()
                    if base is not None and n + 1 < batches:
                        if save_every is None:
                            due = time.monotonic() - last_save >= SAVE_INTERVAL
                        else:
                            due = (n + 1) % save_every == 0
                        if due:
                            checkpoint(n + 1)
                            last_save = time.monotonic()
            finally:
                if bar is not None:
                    bar.close()
                means(batches)
        res = record(batches)
        slot.save_final(res)
        return res


class _FastPath:
    """The run loop for the learners, tasks, IRFs and combiners that have kernels.

    Per batch: PGPE's ask without its copy, the task's episodes as arrays
    (``task._episode_arrays``: one jitted call, no Episode objects), each IRF
    of all episodes in one jitted call (:meth:`.Estimator._batch_irf`), the
    shipped combiner's formula and PGPE's tell without the per-call checks of
    public entry points: the validation was done once, when the run was set
    up, and cheap screens (a finite sum) send anything doubtful to the Python
    path, whose public methods decide and report. The per-episode values are
    kept and averaged in one vectorised pass (the same numbers: a row mean).
    A task whose episodes do not depend on their seeds does not draw them:
    the seed generator is advanced by the skipped draws only when its state
    is needed (a checkpoint, or a batch that takes the Python path), so the
    generator's state and every number are those of the Python path.
    """

    @classmethod
    def make(
        cls, task: tasks.Task, opt: Any, comb: Any, irf_fns: list, batches: int
    ) -> _FastPath | None:
        hook = _own_hook(task, "_episode_arrays")
        if hook is None or type(opt) is not PGPE or not opt._paper_form:
            return None
        if type(comb) not in _FAST_COMBINERS:
            return None
        if any(fn is not None and type(fn) is not _IRF for fn in irf_fns):
            return None
        return cls(task, opt, comb, irf_fns, batches)

    def __init__(self, task: tasks.Task, opt: Any, comb: Any, irf_fns: list, batches: int):
        self.task, self.opt, self.comb, self.irf_fns = task, opt, comb, irf_fns
        self.P = opt.population
        self.uses_seeds = bool(getattr(task, "_uses_seeds", True))
        self.skipped = 0  # seed draws not made yet
        self.ex = np.zeros((batches, self.P))
        self.rew = np.zeros((batches, self.P))
        self.inn = np.zeros((len(irf_fns), batches, self.P))
        self.kept = np.zeros(batches, dtype=bool)  # batches whose means are not computed yet
        self.best_r_ex = -math.inf
        self.thetas: np.ndarray | None = None
        self.seeds: list[int] | None = None
        self.weight = 0.0
        self._zeros = np.zeros(self.P)

    def catch_up(self, seed_rng: np.random.Generator) -> None:
        """Make the seed draws skipped so far (values unused: the task ignores them)."""
        for _ in range(self.skipped):
            seed_rng.integers(0, 2**31 - 1, self.P)
        self.skipped = 0

    def batch(self, n: int, seed_rng: np.random.Generator) -> tuple[int, np.ndarray] | None:
        """One batch; returns (index of a new best episode or -1, thetas), or None
        when it must go on the long way (``self.thetas`` asked, nothing drawn or told)."""
        opt = self.opt
        thetas = self.thetas = opt._ask_trusted()
        if self.uses_seeds:
            self.catch_up(seed_rng)
            seeds = seed_rng.integers(0, 2**31 - 1, self.P).tolist()
        else:
            seeds = None
        self.seeds = seeds
        try:
            got = self.task._episode_arrays(thetas, seeds)
        except tasks.SimulationUnstableError:
            got = None
        if got is None:
            return None
        ex, S = got
        if not self.uses_seeds:
            self.skipped += 1
        inn = self.inn
        for i, fn in enumerate(self.irf_fns):
            if fn is None:
                vals = self._zeros
            else:
                vals = fn.batch(S)
                if vals is None:
                    vals = np.array([fn(np.ascontiguousarray(S[:, p, :])) for p in range(self.P)])
            inn[i, n] = vals
        comb = self.comb
        w = self.weight = comb.weight(n)
        inn0 = inn[0, n]
        rew = None
        if math.isfinite(ex.sum() + inn0.sum()):
            if not comb.normalised_r_in or (
                inn0.min() >= -combiners.R_IN_TOLERANCE
                and inn0.max() <= 1.0 + combiners.R_IN_TOLERANCE
            ):
                rew = comb._combine(ex, inn0, w)
        if rew is None or not math.isfinite(rew.sum()):
            rew = np.asarray(comb(ex, inn0, batch=n), dtype=np.float64)  # raises, or agrees
            opt.tell(rew)
        else:
            opt._tell_trusted(rew)
        self.ex[n] = ex
        self.rew[n] = rew
        self.kept[n] = True
        k = int(ex.argmax())
        if ex[k] > self.best_r_ex:
            self.best_r_ex = float(ex[k])
            return k, thetas
        return -1, thetas

    def means(self, done: int, r_ex: np.ndarray, r_in: np.ndarray, reward: np.ndarray) -> None:
        idx = np.flatnonzero(self.kept[:done])
        if idx.size:
            r_ex[idx] = self.ex[idx].mean(axis=1)
            reward[idx] = self.rew[idx].mean(axis=1)
            for i in range(r_in.shape[0]):
                r_in[i, idx] = self.inn[i, idx].mean(axis=1)
            self.kept[idx] = False


#: the shipped combiners, whose formula the fast path applies directly
_FAST_COMBINERS = (LinearCombiner, DecayingCombiner, MultiplicativeCombiner, ExponentialCombiner)


def _own_hook(task: tasks.Task, hook: str) -> Callable | None:
    """``task.<hook>`` where the class defining it also defines the task's
    ``evaluate_batch`` and ``evaluate`` (a subclass that overrides those must
    not be bypassed), else None."""
    cls = type(task)
    owner = next((c for c in cls.__mro__ if hook in c.__dict__), None)
    if owner is None:
        return None
    for name in ("evaluate_batch", "evaluate"):
        if getattr(cls, name) is not owner.__dict__.get(name, None):
            return None
    return getattr(task, hook)


def _setup(
    task: str | tasks.Task, learner: str, irf: Any, estimator: str | None, combiner: str,
    gamma: float, batches: int | None, seed: int, task_params: Any, learner_params: Any,
    estimator_params: Any, combiner_params: Any,
) -> tuple[tasks.Task, Any, Any, list, list, dict[str, Any]]:  # fmt: skip
    """Validate run()'s arguments and make its components and canonical config."""
    gamma = check_real(gamma, "gamma")
    seed = check_int(seed, "seed", minimum=0)
    irf = _check_irf(irf, gamma)
    for name, value in (("learner", learner), ("estimator", estimator), ("combiner", combiner)):
        if not isinstance(value, str) and not (name == "estimator" and value is None):
            raise TypeError(f"{name} must be a registered name (str), got {value!r}")
    task_params = _check_params(task_params, "task_params")
    learner_params = _check_params(learner_params, "learner_params")
    estimator_params = _check_params(estimator_params, "estimator_params")
    combiner_params = _check_params(combiner_params, "combiner_params")

    the_task = tasks.get(task, **task_params)
    task_name = task if isinstance(task, str) else (the_task.name or type(the_task).__name__)
    if batches is None:
        batches = getattr(the_task, "paper_batches", PAPER_BATCHES)
        if batches is None:
            shown = ", ".join(f"{k}={v!r}" for k, v in the_task.get_params().items())
            raise ValueError(f"task {task_name} ({shown}) has no paper batch count: give batches")
    batches = check_int(batches, "batches", minimum=1)
    lp = dict(getattr(the_task, "paper_pgpe", PAPER_PGPE)) if learner == "pgpe" else {}
    lp.update(learner_params)
    opt = learners.get(learner, n_params=the_task.n_params, seed=seed, **lp)
    cp = {"gamma": gamma}
    if _accepts(combiners.registry.factory(combiner), "scale"):
        cp["scale"] = the_task.reward_scale
    cp.update(combiner_params)
    comb = combiners.get(combiner, **cp)
    irf_names = irf if isinstance(irf, list) else [irf]
    irf_fns = []
    for name in irf_names:
        fn, est_name, est_params = _make_irf(name, the_task, estimator, estimator_params, seed)
        irf_fns.append(fn)
    estimator, estimator_params = est_name, est_params

    config = {
        "task": task_name, "task_params": the_task.get_params(), "learner": learner,
        "learner_params": lp, "irf": irf, "estimator": estimator,
        "estimator_params": estimator_params, "combiner": combiner, "combiner_params": cp,
        "gamma": gamma, "batches": batches, "seed": seed,
    }  # fmt: skip
    # parameters a component added later are recorded only away from their default
    config = store.canonical_config(store.jsonable(config))
    return the_task, opt, comb, irf_names, irf_fns, config


def run_config(**kwargs: Any) -> dict[str, Any]:
    """The canonical configuration :func:`run` would record for ``kwargs`` (not run).

    Its :func:`run_id` names the record, so a sweep can see which runs a
    results folder already holds.
    """
    for k in RUN_OPTIONS:
        kwargs.pop(k, None)
    unknown = set(kwargs) - set(_RUN_DEFAULTS)
    if unknown:
        raise TypeError(f"not run() arguments: {', '.join(sorted(unknown))}")
    return _setup(**{**_RUN_DEFAULTS, **kwargs})[-1]


_RUN_DEFAULTS = {
    k: p.default for k, p in inspect.signature(run).parameters.items() if k not in RUN_OPTIONS
}


def _evaluate_guarded(
    evaluate: Callable[..., list], task: tasks.Task, thetas: np.ndarray, seeds: list[int]
) -> tuple[list[tasks.Episode | None], list[tuple[int, str]]]:
    """The batch's episodes, None for each whose simulation failed, and (index, why) of those.

    A task without ``failure_r_ex`` re-raises. After a failure the episodes are
    evaluated one by one (the same numbers as in a batch: tasks promise it).
    """
    try:
        return list(evaluate(thetas, seeds)), []
    except tasks.SimulationUnstableError:
        if task.failure_r_ex is None:
            raise
    eps: list[tasks.Episode | None] = []
    failed = []
    for k, (theta, s) in enumerate(zip(thetas, seeds, strict=True)):
        try:
            eps.append(evaluate(theta[None, :], [s])[0])
        except tasks.SimulationUnstableError as exc:
            eps.append(None)
            failed.append((k, str(exc)))
    return eps, failed


def _irf_values(fn: Callable[[np.ndarray], float] | None, eps: list) -> np.ndarray:
    """R_in of each episode; a failed one (None) gets the batch's lowest valid R_in (0 if
    none), so that a failed simulation never scores above a valid episode."""
    if fn is None:
        return np.zeros(len(eps))
    vals = [None if e is None else fn(e.sensors) for e in eps]
    valid = [v for v in vals if v is not None]
    low = min(valid) if valid else 0.0
    return np.array([low if v is None else v for v in vals], dtype=np.float64)


def _evaluator(task: tasks.Task, threads: int | None) -> Callable[..., list]:
    """``task.evaluate_batch``, on ``threads`` threads where the task takes ``n_jobs``."""
    if threads is not None and _accepts(task.evaluate_batch, "n_jobs"):
        return lambda thetas, seeds: task.evaluate_batch(thetas, seeds, n_jobs=threads)
    return task.evaluate_batch


@contextmanager
def _thread_limits(threads: int | None) -> Iterator[None]:
    """numba's and (with threadpoolctl) BLAS's threads limited to ``threads``."""
    if threads is None:
        yield
        return
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    try:
        try:
            from threadpoolctl import threadpool_limits
        except ImportError:  # pragma: no cover - threadpoolctl comes with scikit-learn
            yield
        else:
            with threadpool_limits(limits=threads):
                yield
    finally:
        numba.set_num_threads(before)


@contextmanager
def _compile_notice() -> Iterator[None]:
    """Say "compiling (first run only)" on stderr if the first batch takes a while.

    numba compiles the kernels on first use (about 14 s) and caches them; a
    progress bar started before that would show an ETA of hours.
    """

    def notice() -> None:
        print("compiling (first run only) ...", file=sys.stderr, flush=True)

    timer = threading.Timer(_COMPILE_NOTICE_AFTER, notice)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()


def _bar(total: int, initial: int, name: str) -> Any:
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, desc=name[:40], unit="batch")
