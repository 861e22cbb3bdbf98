r"""One learning run: a task, a learner, an intrinsic reward and a combiner.

>>> from infomotiv import experiments
>>> res = experiments.run(task="cartpole-swingup", irf="pi", gamma=0.0125,
...                       batches=10, seed=0)                  # doctest: +SKIP
>>> res.r_ex, res.r_in, res.reward, res.beta                   # doctest: +SKIP

Per batch n (Zahedi, Martius & Ay 2013, sec. "Cart-Pole Swing-Up"):

1. the learner proposes its population, ``thetas = learner.ask()`` (PGPE: 2
   rollouts of symmetric pairs, 4 policies);
2. the task runs every episode, giving R_ex and the sensor stream S;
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
evaluated policy) and the wall time.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import math
import pickle
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import combiners, estimators, learners, tasks
from .._io import atomic_write, save_npz, write_json
from .._validation import check_choice, check_int, check_real

__all__ = ["RunResult", "run", "save_result", "load_result", "run_id", "IRFS", "PAPER_PGPE"]

#: the intrinsic reward functions
IRFS = ("pi", "entropy", None)
#: the paper's PGPE settings for the cart-pole (alpha, sigma_init, m_init, 2 rollouts)
PAPER_PGPE: dict[str, Any] = {"alpha": 0.1, "sigma_init": 5.0, "m_init": -math.inf, "rollouts": 2}
#: default batches (the paper: B = 10000)
PAPER_BATCHES = 10000

_ARRAYS = ("r_ex", "r_in", "reward", "beta", "best_theta", "mu", "sigma")


@dataclass
class RunResult:
    """Record of one run.

    Attributes
    ----------
    r_ex, r_in, reward, beta : ndarray, shape (batches_done,)
        Per batch: means over the batch's rollouts of the extrinsic reward,
        the (normalised) intrinsic reward and the combined reward, and the
        combiner's weight (beta for the linear combiner).
    best_theta : ndarray, shape (n_params,)
        The evaluated policy with the highest R_ex (first one on ties).
    best_r_ex : float
        Its R_ex.
    mu, sigma : ndarray
        The learner's search distribution after the last batch.
    wall_time : float
        Seconds spent in the run.
    config : dict
        The run's canonical configuration (JSON-able), see :func:`run_id`.
    batches_done : int
        Completed batches (less than ``config["batches"]`` for a checkpoint).
    """

    r_ex: np.ndarray
    r_in: np.ndarray
    reward: np.ndarray
    beta: np.ndarray
    best_theta: np.ndarray
    best_r_ex: float
    mu: np.ndarray
    sigma: np.ndarray
    wall_time: float
    config: dict[str, Any] = field(default_factory=dict)
    batches_done: int = 0

    @property
    def complete(self) -> bool:
        return self.batches_done >= int(self.config.get("batches", self.batches_done))


def _jsonable(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)  # JSON has no inf; "-inf" reads back with float()
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    if isinstance(value, np.ndarray):
        return [_jsonable(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


def run_id(config: dict[str, Any]) -> str:
    """A readable, content-addressed name of a run configuration."""
    canon = json.dumps(_jsonable(config), sort_keys=True, separators=(",", ":"))
    digest = hashlib.sha256(canon.encode()).hexdigest()[:10]
    irf = config.get("irf") or "none"
    return (
        f"{config.get('task')}-{irf}-gamma{config.get('gamma'):g}-seed{config.get('seed')}-{digest}"
    )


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

    def pick(s: np.ndarray) -> np.ndarray:
        return s[:, cols] * scale + shift

    if irf == "pi":
        return (lambda s: est.predictive_information(pick(s), lag=1)), estimator, params
    return (lambda s: est.entropy(pick(s))), estimator, params


def run(
    task: str | tasks.Task = "cartpole-swingup",
    learner: str = "pgpe",
    irf: str | None = "pi",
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
    save_every: int = 100,
    progress: bool | Callable[[int, int], None] = False,
    resume: bool = True,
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
    irf : "pi", "entropy" or None (no intrinsic reward; then gamma must be 0).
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
        (cart-pole: 10000).
    seed : seeds the learner (and the tasks' start perturbation seeds).
    out : directory; if given, the record is written there (atomically, as
        ``<run_id>.npz`` + ``.json``) every ``save_every`` batches and at the end.
    progress : True for a tqdm progress bar, or a callable ``f(done, total)``.
    resume : with ``out``, return a complete record of the same configuration
        found there instead of recomputing it, and continue an interrupted run
        from its last checkpoint (``<run_id>.ckpt``: the learner's state_dict,
        the seed generator and the record so far); the result is bit-identical
        to an uninterrupted run. ``False`` always starts afresh.

    Returns
    -------
    RunResult
    """
    gamma = check_real(gamma, "gamma")
    seed = check_int(seed, "seed", minimum=0)
    save_every = check_int(save_every, "save_every", minimum=1)
    check_choice(irf, "irf", IRFS)
    if irf is None and gamma != 0.0:
        raise ValueError(f"irf=None means no intrinsic reward: gamma must be 0, got {gamma}")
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
        batches = getattr(the_task, "paper_batches", None) or PAPER_BATCHES
    batches = check_int(batches, "batches", minimum=1)
    lp = dict(getattr(the_task, "paper_pgpe", PAPER_PGPE)) if learner == "pgpe" else {}
    lp.update(learner_params)
    opt = learners.get(learner, n_params=the_task.n_params, seed=seed, **lp)
    cp = {"gamma": gamma}
    if _accepts(combiners.registry.factory(combiner), "scale"):
        cp["scale"] = the_task.reward_scale
    cp.update(combiner_params)
    comb = combiners.get(combiner, **cp)
    irf_fn, estimator, estimator_params = _make_irf(
        irf, the_task, estimator, estimator_params, seed
    )

    config = {
        "task": task_name, "task_params": the_task.get_params(), "learner": learner,
        "learner_params": lp, "irf": irf, "estimator": estimator,
        "estimator_params": estimator_params, "combiner": combiner, "combiner_params": cp,
        "gamma": gamma, "batches": batches, "seed": seed,
    }  # fmt: skip
    config = _jsonable(config)
    out_path = None if out is None else Path(out) / run_id(config)

    r_ex = np.zeros(batches)
    r_in = np.zeros(batches)
    reward = np.zeros(batches)
    beta = np.zeros(batches)
    best_theta = np.asarray(opt.mu, dtype=np.float64).copy()
    best_r_ex = -math.inf
    # task seeds: only used by tasks with a start perturbation
    seed_rng = np.random.default_rng([seed, 0x7A5C])
    start, wall_before = 0, 0.0
    keep_complete = False  # never overwrite a complete record with a partial one
    if out_path is not None:
        done = _load_complete(out_path, config)
        if done is not None and resume:
            return done
        keep_complete = done is not None
    if out_path is not None and resume:
        ckpt = _load_checkpoint(out_path, config)
        if ckpt is not None:
            start, wall_before = ckpt["done"], ckpt["wall_time"]
            for name, arr in (("r_ex", r_ex), ("r_in", r_in), ("reward", reward), ("beta", beta)):
                arr[:start] = ckpt[name]
            best_theta, best_r_ex = ckpt["best_theta"], ckpt["best_r_ex"]
            opt.load_state_dict(ckpt["learner"])
            seed_rng.bit_generator.state = ckpt["seed_rng"]

    bar = None
    callback = progress if callable(progress) else None
    if progress is True:
        from tqdm.auto import tqdm

        bar = tqdm(total=batches, initial=start, desc=run_id(config)[:40], unit="batch")
    t0 = time.perf_counter()

    def record(done: int) -> RunResult:
        return RunResult(
            r_ex=r_ex[:done].copy(), r_in=r_in[:done].copy(), reward=reward[:done].copy(),
            beta=beta[:done].copy(), best_theta=best_theta.copy(), best_r_ex=float(best_r_ex),
            mu=np.asarray(opt.mu), sigma=np.asarray(opt.sigma),
            wall_time=wall_before + time.perf_counter() - t0, config=config, batches_done=done,
        )  # fmt: skip

    def checkpoint(done: int) -> None:
        res = record(done)
        if not keep_complete:
            save_result(res, out_path)
        state = {
            "config": config, "done": done, "wall_time": res.wall_time,
            "r_ex": res.r_ex, "r_in": res.r_in, "reward": res.reward, "beta": res.beta,
            "best_theta": res.best_theta, "best_r_ex": res.best_r_ex,
            "learner": opt.state_dict(), "seed_rng": seed_rng.bit_generator.state,
        }  # fmt: skip
        atomic_write(_ckpt_path(out_path), lambda f: pickle.dump(state, f, protocol=5))

    try:
        for n in range(start, batches):
            thetas = opt.ask()
            seeds = seed_rng.integers(0, 2**31 - 1, thetas.shape[0]).tolist()
            eps = the_task.evaluate_batch(thetas, seeds)
            ex = np.array([e.r_ex for e in eps])
            inn = (
                np.zeros(len(eps)) if irf_fn is None else np.array([irf_fn(e.sensors) for e in eps])
            )
            rew = np.asarray(comb(ex, inn, batch=n), dtype=np.float64)
            opt.tell(rew)
            k = int(np.argmax(ex))
            if ex[k] > best_r_ex:
                best_r_ex = float(ex[k])
                best_theta = thetas[k].copy()
            r_ex[n], r_in[n], reward[n] = ex.mean(), inn.mean(), rew.mean()
            beta[n] = comb.weight(n)
            if bar is not None:
                bar.update(1)
            if callback is not None:
                callback(n + 1, batches)
            if out_path is not None and (n + 1) % save_every == 0 and n + 1 < batches:
                checkpoint(n + 1)
    finally:
        if bar is not None:
            bar.close()
    res = record(batches)
    if out_path is not None:
        save_result(res, out_path)
        _ckpt_path(out_path).unlink(missing_ok=True)
    return res


def _ckpt_path(base: Path) -> Path:
    return base.with_name(base.name + ".ckpt")


def _load_complete(base: Path, config: dict[str, Any]) -> RunResult | None:
    try:
        res = load_result(base)
    except (FileNotFoundError, ValueError, KeyError, OSError):
        return None
    return res if res.complete and res.config == config else None


def _load_checkpoint(base: Path, config: dict[str, Any]) -> dict[str, Any] | None:
    """The checkpoint of this configuration, if one is there (our own pickle)."""
    path = _ckpt_path(base)
    if not path.exists():
        return None
    with open(path, "rb") as f:
        state = pickle.load(f)
    return state if state.get("config") == config else None


def save_result(res: RunResult, path: str | Path) -> Path:
    """Write ``res`` atomically as ``path.npz`` (arrays) and ``path.json`` (the rest).

    The .npz is written first, then the .json; each appears complete or not
    at all, and an interrupted write leaves the previous files intact.
    Returns the .npz path.
    """
    path = Path(path)
    base = path.with_suffix("") if path.suffix in (".npz", ".json") else path
    npz = base.with_name(base.name + ".npz")
    arrays = {k: np.asarray(getattr(res, k), dtype=np.float64) for k in _ARRAYS}
    save_npz(npz, **arrays)
    meta = {
        "best_r_ex": _jsonable(float(res.best_r_ex)),
        "wall_time": float(res.wall_time),
        "batches_done": int(res.batches_done),
        "complete": bool(res.complete),
        "config": res.config,
        "summary": {
            "final_r_ex": float(res.r_ex[-1]) if len(res.r_ex) else None,
            "mean_r_ex_last_10pc": float(res.r_ex[-max(1, len(res.r_ex) // 10) :].mean())
            if len(res.r_ex)
            else None,
        },
    }
    write_json(base.with_name(base.name + ".json"), meta)
    return npz


def load_result(path: str | Path) -> RunResult:
    """Read a result written by :func:`save_result` (``path`` with or without suffix)."""
    path = Path(path)
    base = path.with_suffix("") if path.suffix in (".npz", ".json") else path
    npz = base.with_name(base.name + ".npz")
    meta_path = base.with_name(base.name + ".json")
    if not npz.exists() or not meta_path.exists():
        raise FileNotFoundError(
            f"no saved run at {base} (expected {npz.name} and {meta_path.name})"
        )
    with np.load(npz, allow_pickle=False) as z:
        arrays = {k: z[k] for k in _ARRAYS}
    meta = json.loads(meta_path.read_text())
    return RunResult(
        **arrays,
        best_r_ex=float(meta["best_r_ex"]),
        wall_time=float(meta["wall_time"]),
        config=meta["config"],
        batches_done=int(meta["batches_done"]),
    )
