"""Sweeps: many runs over a grid of settings (seeds x gamma x IRF x ...).

>>> from infomotiv import experiments
>>> results = experiments.sweep(                                   # doctest: +SKIP
...     out="results/cartpole", task="cartpole-swingup", irf=["pi", "entropy"],
...     gamma=[0, 0.0125, 0.025, 0.0375, 0.05], seed=range(10), batches=2000,
...     task_params={"controller": "B"})

Every run writes its own content-addressed record (``<run_id>.npz/.json``,
atomically) into ``out``, so a sweep is idempotent and resumable: complete runs
are loaded instead of recomputed, interrupted ones continue from their
checkpoint, on whichever engine (:mod:`.engines`) runs them.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from . import engines as engines_mod
from .run import RunResult, load_result, run

__all__ = ["grid", "sweep", "load_sweep"]

# run() arguments that are dicts by nature: a dict there is a value, not an axis
_DICT_ARGS = ("task_params", "learner_params", "estimator_params", "combiner_params")


def grid(**axes: Any) -> list[dict[str, Any]]:
    """The cartesian product of ``axes`` as a list of :func:`run` keyword dicts.

    An argument given as a list, tuple or range is an axis (one value per run);
    anything else (a scalar, a dict of parameters) is the same for every run.
    For a ``*_params`` argument a *list of dicts* is an axis. The last axis
    varies fastest.
    """
    names, values = [], []
    fixed: dict[str, Any] = {}
    for name, value in axes.items():
        if isinstance(value, (list, tuple, range)):
            if len(value) == 0:
                raise ValueError(f"sweep axis {name!r} is empty")
            names.append(name)
            values.append(list(value))
        else:
            fixed[name] = value
    combos = itertools.product(*values)
    return [{**fixed, **dict(zip(names, combo, strict=True))} for combo in combos]


def _run_one(kwargs: dict[str, Any]) -> RunResult:
    return run(**kwargs)


def sweep(
    out: str | Path,
    *,
    configs: Iterable[Mapping[str, Any]] | None = None,
    engine: str | engines_mod.Engine = "joblib",
    n_jobs: int | None = None,
    progress: bool = True,
    **axes: Any,
) -> list[RunResult]:
    """Run every configuration of a grid (or the given ``configs``) into ``out``.

    Parameters
    ----------
    out : directory for the runs' records (created if needed).
    configs : explicit list of :func:`run` keyword dicts; default ``grid(**axes)``.
    engine : "joblib" (local processes, default), "serial", "dask", another
        registered engine, or an :class:`~.engines.Engine` instance.
    n_jobs : processes for the joblib engine (default: every core).
    progress : a tqdm bar over completed runs.
    **axes : :func:`run` arguments; lists, tuples and ranges are sweep axes.

    Returns
    -------
    list of RunResult, in the order of the configurations.
    """
    items = [dict(c) for c in configs] if configs is not None else grid(**axes)
    if configs is not None and axes:
        raise TypeError("give either configs or axes, not both")
    if not items:
        raise ValueError("the sweep has no runs")
    for c in items:
        if "out" in c:
            raise ValueError("a sweep's runs all write to the sweep's out; drop 'out' from configs")
        c["out"] = str(out)
        c.setdefault("progress", False)
    Path(out).mkdir(parents=True, exist_ok=True)
    if isinstance(engine, str):
        eng = engines_mod.get(engine, **({"n_jobs": n_jobs} if engine == "joblib" else {}))
    else:
        eng = engines_mod.get(engine)
    results: list[RunResult | None] = [None] * len(items)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(items), desc=f"sweep {Path(out).name}", unit="run")
    try:
        for i, res in eng.map_unordered(_run_one, items):
            results[i] = res
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return [r for r in results if r is not None]


def load_sweep(out: str | Path, *, complete_only: bool = True) -> list[RunResult]:
    """Every run record in ``out`` (complete ones only, by default), sorted by name."""
    found = []
    for meta in sorted(Path(out).glob("*.json")):
        try:
            res = load_result(meta)
        except (FileNotFoundError, KeyError, ValueError):
            continue  # not a run record
        if res.complete or not complete_only:
            found.append(res)
    return found
