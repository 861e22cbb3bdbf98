"""Sweeps: many runs over a grid of settings (seeds x gamma x IRF x ...).

>>> from infomotiv import experiments
>>> results = experiments.sweep(                                   # doctest: +SKIP
...     out="results/cartpole", task="cartpole-swingup", irf=["pi", "entropy"],
...     gamma=[0, 0.0125, 0.025, 0.0375, 0.05], seed=range(10), batches=2000,
...     task_params={"controller": "B"})

Every run writes its own content-addressed record (``<run_id>.npz/.json``,
atomically) into ``out``, so a sweep is idempotent and resumable: complete runs
are loaded instead of recomputed, interrupted ones continue from their
checkpoint, on whichever engine (:mod:`.engines`) runs them. A run being
computed by another sweep on the same folder (its lock is held) is skipped and
loaded at the end. The gamma = 0 runs learn from R_ex alone, so a grid with
several IRFs computes them once per setting (``run(irf=[...], gamma=0)``
logging the R_in of each): irf = {pi, entropy} x gamma = {0, 0.0125} x 3 seeds
is 9 runs. (Where the folder already holds one-IRF gamma = 0 records of an
earlier sweep, those are kept and loaded instead.) Each sweep writes the manifest ``out/sweep.json``
(:func:`.store.write_manifest`).

With ``progress`` the sweep says what it will do before the first run
(``45 runs: 8 complete (loaded), 2 resumed from checkpoints at batches 400,
1200, 35 to compute``) and its bar starts at the loaded count. Interrupted
(Ctrl-C), it removes the locks of its runs that its worker processes held and
says how to resume (run the same command again).

A run that raises does not take the sweep down: it is reported as one error
line, the other runs go on, and the sweep then raises :class:`SweepError`
naming every failed run (its checkpoint, if any, is kept: rerunning the sweep
retries it).
"""

from __future__ import annotations

import itertools
import json
import os
import socket
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import tasks
from . import engines as engines_mod
from . import provenance, store
from .run import RUN_OPTIONS, RunResult, run, run_config
from .store import run_id

__all__ = ["grid", "sweep", "load_sweep", "share_gamma0", "flatten", "SweepError", "RunFailed"]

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


def flatten(config: Mapping[str, Any]) -> dict[str, Any]:
    """A run's keyword dict with ``*_params`` dicts as dotted keys (``task_params.controller``)."""
    flat: dict[str, Any] = {}
    for key, value in config.items():
        if key in _DICT_ARGS and isinstance(value, Mapping):
            for k, v in value.items():
                flat[f"{key}.{k}"] = v
        else:
            flat[key] = value
    return flat


def _canon(value: Any) -> str:
    return json.dumps(store.jsonable(value), sort_keys=True)


def share_gamma0(configs: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Merge the gamma = 0 runs that differ only in their IRF into one shared run each.

    gamma = 0 learns from R_ex alone, so ``{irf: "pi", gamma: 0, ...}`` and
    ``{irf: "entropy", gamma: 0, ...}`` are one run ``{irf: ["entropy", "pi"],
    ...}`` that logs the R_in of both (at the place of the first). Runs without
    an IRF (``irf=None``) stay as they are.
    """
    out: list[dict[str, Any]] = []
    groups: dict[str, int] = {}
    for c in configs:
        c = dict(c)
        irf = c.get("irf", "pi")
        if isinstance(irf, str) and float(c.get("gamma", 0.0)) == 0.0:
            key = _canon({k: v for k, v in c.items() if k != "irf"})
            if key in groups:
                shared = out[groups[key]]
                names = shared["irf"] if isinstance(shared["irf"], list) else [shared["irf"]]
                shared["irf"] = sorted(set(names) | {irf})
                continue
            groups[key] = len(out)
        out.append(c)
    return out


def _axes_and_fixed(
    items: Sequence[Mapping[str, Any]], names: Iterable[str]
) -> tuple[list[str], dict[str, Any]]:
    flat = [{k: v for k, v in flatten(c).items() if k not in RUN_OPTIONS} for c in items]
    keys: list[str] = []
    for f in flat:
        keys += [k for k in f if k not in keys]
    axes = [n for n in names if n not in RUN_OPTIONS]
    fixed = {}
    for k in keys:
        values = {_canon(f.get(k, "<default>")) for f in flat}
        if len(values) > 1:
            if k not in axes:
                axes.append(k)
        elif k not in axes:
            fixed[k] = flat[0][k]
    return axes, fixed


def _keep_earlier_one_irf_runs(items: list[dict[str, Any]], out: str | Path) -> list[dict]:
    """A shared gamma = 0 run whose IRFs have one-IRF records in ``out`` (written by
    a sweep that did not share them) is split back into those runs, so they are
    loaded (or continued) instead of computed once more."""
    have = {p.name[: -len(".json")] for p in store.run_files(out)} if Path(out).is_dir() else set()
    if not have:
        return items
    result = []
    for c in items:
        if isinstance(c.get("irf"), list):
            singles = [{**c, "irf": irf} for irf in c["irf"]]
            if any(store.run_id(run_config(**s)) in have for s in singles):
                result += singles
                continue
        result.append(c)
    return result


def _check_batches(items: Sequence[Mapping[str, Any]]) -> None:
    """Fail before any run starts if a run without ``batches`` has no paper count."""
    seen = set()
    for c in items:
        if c.get("batches") is not None:
            continue
        task, params = c.get("task", "cartpole-swingup"), c.get("task_params") or {}
        key = _canon([str(task), params])
        if key in seen:
            continue
        seen.add(key)
        the_task = tasks.get(task, **params)
        if getattr(the_task, "paper_batches", 1) is None:
            shown = ", ".join(f"{k}={v!r}" for k, v in params.items())
            raise ValueError(f"task {task} ({shown}) has no paper batch count: give batches")


@dataclass(frozen=True)
class RunFailed:
    """A run of a sweep that raised: its name and the error's first line."""

    run_id: str
    error: str


class SweepError(RuntimeError):
    """Runs of a sweep failed (every other run completed); ``failures`` lists them."""

    def __init__(self, failures: Sequence[RunFailed], n_runs: int, out: str | Path) -> None:
        self.failures = list(failures)
        shown = "; ".join(f"{f.run_id}: {f.error}" for f in self.failures[:3])
        more = f"; and {len(self.failures) - 3} more" if len(self.failures) > 3 else ""
        super().__init__(
            f"{len(self.failures)} of {n_runs} runs failed (the others are complete in "
            f"{out}; rerun the sweep to retry the failed ones): {shown}{more}"
        )


def _run_one(kwargs: dict[str, Any]) -> RunResult | RunFailed | None:
    """One run; None if another process holds its lock (``wait=False``); RunFailed if
    it raised (so that one bad run does not take the sweep's other runs down).
    ``kwargs["_call"]``: the sweep's command line, for the record's provenance."""
    kwargs = dict(kwargs)
    call = kwargs.pop("_call", None)
    try:
        with provenance.calling(call):
            return run(**kwargs)
    except store.RunLocked:
        return None
    except Exception as exc:
        try:
            name = run_id(run_config(**kwargs))
        except Exception:
            name = ", ".join(f"{k}={kwargs[k]!r}" for k in ("task", "irf", "gamma", "seed")
                             if k in kwargs)  # fmt: skip
        first = str(exc).splitlines()[0] if str(exc) else ""
        return RunFailed(name, f"{type(exc).__name__}: {first}")


def sweep(
    out: str | Path,
    *,
    configs: Iterable[Mapping[str, Any]] | None = None,
    engine: str | engines_mod.Engine | None = None,
    n_jobs: int | None = None,
    scheduler: str | None = None,
    threads: int | None = 1,
    progress: bool = True,
    share: bool = True,
    source: str | None = None,
    axis_names: Sequence[str] = (),
    **axes: Any,
) -> list[RunResult]:
    """Run every configuration of a grid (or the given ``configs``) into ``out``.

    Parameters
    ----------
    out : directory for the runs' records (created if needed; with a cluster,
        on a filesystem every worker shares).
    configs : explicit list of :func:`run` keyword dicts; default ``grid(**axes)``.
    engine : "joblib" (local processes; the default), "serial", "dask" (the
        default when ``scheduler`` is given), another registered engine, or an
        :class:`~.engines.Engine` instance.
    n_jobs : processes for the joblib engine (default: every core), workers of
        the dask engine's LocalCluster.
    scheduler : address of a Dask scheduler (engine "dask").
    threads : threads per run (numba, BLAS, the task's episodes), so N workers
        on N cores do not oversubscribe; None leaves them as they are.
    progress : a tqdm bar over completed runs.
    share : compute the gamma = 0 runs once for every IRF (:func:`share_gamma0`).
    source : where the sweep came from (a sweep file, "paper:NAME"), for the manifest.
    axis_names : names of the grid's axes for the manifest (besides the
        settings that differ between the runs, which are axes anyway).
    **axes : :func:`run` arguments; lists, tuples and ranges are sweep axes.

    Runs are submitted seed-major (:func:`seed_major`), so a sweep stopped
    half-way leaves whole seeds.

    Returns
    -------
    list of RunResult, in the order of the (shared) configurations.
    """
    if configs is not None and axes:
        raise TypeError("give either configs or axes, not both")
    items = [dict(c) for c in configs] if configs is not None else grid(**axes)
    if not items:
        raise ValueError("the sweep has no runs")
    names = list(axis_names) + [k for k, v in axes.items() if isinstance(v, (list, tuple, range))]
    for c in items:
        if "out" in c:
            raise ValueError("a sweep's runs all write to the sweep's out; drop 'out' from configs")
    _check_batches(items)
    manifest_axes, fixed = _axes_and_fixed(items, names)
    if share:
        items = _keep_earlier_one_irf_runs(share_gamma0(items), out)
    for c in items:
        c["out"] = str(out)
        c.setdefault("progress", False)
        c.setdefault("threads", threads)
    eng = _engine(engine, n_jobs, scheduler)
    Path(out).mkdir(parents=True, exist_ok=True)
    store.clean_temp(out)
    store.write_manifest(out, manifest_axes, fixed, source)
    canon = _canonical(items)
    bases = [Path(out) / run_id(c) for c in canon]
    state = [_state_of(b, c) for b, c in zip(bases, canon, strict=True)]
    preloaded = {i for i, st in enumerate(state) if st == "complete"}
    call = provenance.this_call("infomotiv.experiments.sweep")
    for c in items:
        c["_call"] = call
    if progress:
        print(plan_line(state), file=sys.stderr, flush=True)
    results: list[RunResult | None] = [None] * len(items)
    failures: dict[int, RunFailed] = {}

    def take(i: int, res: RunResult | RunFailed | None) -> bool:
        """Keep a run's outcome; True if it is done (complete or failed)."""
        if isinstance(res, RunFailed):
            failures[i] = res
            store.logger.error("error: run %s failed: %s; the sweep goes on", res.run_id,
                               res.error)  # fmt: skip
            return True
        results[i] = res
        return res is not None

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(items), initial=len(preloaded), desc=f"sweep {Path(out).name}",
                   unit="run")  # fmt: skip
    try:
        # first pass: skip the runs another sweep is computing; then wait for those
        order = seed_major(items)
        first = [{**items[i], "wait": False} for i in order]
        for j, res in eng.map_unordered(_run_one, first):
            i = order[j]
            if take(i, res) and bar is not None and i not in preloaded:
                bar.update(1)
        later = [i for i, r in enumerate(results) if r is None and i not in failures]
        if later:
            waiting = [{**items[i], "wait": True} for i in later]
            for j, res in eng.map_unordered(_run_one, waiting):
                take(later[j], res)
                if bar is not None and later[j] not in preloaded:
                    bar.update(1)
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
            bar = None
        removed = release_locks(bases)
        done = sum(r is not None and r.complete for r in results)
        print(f"interrupted: {done} of {len(items)} runs complete in {out}, {removed} locks "
              f"of this sweep removed; to resume, run the same command again "
              f"({call['command']}): complete runs are loaded, the others continue from "
              "their checkpoints", file=sys.stderr, flush=True)  # fmt: skip
        raise
    finally:
        if bar is not None:
            bar.close()
    if failures:
        raise SweepError([failures[i] for i in sorted(failures)], len(items), out)
    return [r for r in results if r is not None]


def seed_major(items: Sequence[Mapping[str, Any]]) -> list[int]:
    """The order in which a sweep submits ``items``: by seed, stably (every cell
    of a seed before the next seed), so a folder that is still growing holds
    whole seeds; items without an int seed go last."""

    def key(i: int) -> tuple[int, int]:
        seed = items[i].get("seed")
        ok = isinstance(seed, int) and not isinstance(seed, bool)
        return (0, seed) if ok else (1, 0)

    return sorted(range(len(items)), key=key)


def _canonical(items: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """``run_config`` of each item; runs that differ only in their seed share one
    call (checked on each group's first two: the seed enters as ``seed`` alone)."""
    out: list[dict[str, Any]] = []
    groups: dict[str, tuple[dict[str, Any], bool]] = {}
    for c in items:
        key = _canon({k: v for k, v in c.items() if k not in ("seed", "_call", *RUN_OPTIONS)})
        if key in groups and groups[key][1] and isinstance(c.get("seed"), int):
            out.append({**groups[key][0], "seed": c["seed"]})
            continue
        cfg = run_config(**c)
        if key in groups:
            first = groups[key][0]
            groups[key] = (first, first == {**cfg, "seed": first.get("seed")})
        else:
            groups[key] = (cfg, False)
        out.append(cfg)
    return out


def _state_of(base: Path, config: Mapping[str, Any]) -> str | int:
    """A run's state: "complete", the batch of its checkpoint (an int) or "new",
    from the JSON files alone (the run reads the npz when it loads them)."""
    try:
        meta = json.loads(base.with_name(base.name + ".json").read_text())
        if meta.get("complete") and meta.get("config") == store.jsonable(config):
            return "complete"
    except (OSError, ValueError, AttributeError):
        pass
    try:
        ckpt = json.loads(base.with_name(base.name + ".ckpt.json").read_text())
        done = ckpt["state"]["done"]
        if isinstance(done, int):
            return done
    except (OSError, ValueError, KeyError, TypeError):
        pass
    return "new"


def plan_line(states: Sequence[str | int]) -> str:
    """``45 runs: 8 complete (loaded), 2 resumed from checkpoints at batches 400,
    1200, 35 to compute``."""
    n = len(states)
    loaded = sum(s == "complete" for s in states)
    resumed = sorted(s for s in states if isinstance(s, int))
    parts = [f"{loaded} complete (loaded)"]
    if resumed:
        at = ", ".join(map(str, resumed[:8])) + (", ..." if len(resumed) > 8 else "")
        one = len(resumed) == 1
        parts.append(f"{len(resumed)} resumed from checkpoint{'' if one else 's'} at "
                     f"batch{'' if one else 'es'} {at}")  # fmt: skip
    parts.append(f"{n - loaded - len(resumed)} to compute")
    return f"{n} run{'' if n == 1 else 's'}: " + ", ".join(parts)


def _parent_of(pid: int) -> int | None:
    try:  # Linux: the 4th field of /proc/PID/stat, after the parenthesised name
        return int(Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[1])
    except (OSError, ValueError, IndexError):
        return None


def release_locks(bases: Sequence[Path], wait: float = 5.0) -> int:
    """Remove the locks of ``bases`` that this process or its workers held (on this
    host: the holder is this process, a child of it, or gone), waiting up to
    ``wait`` seconds for workers to exit; another live process's locks stay.
    Returns how many were removed."""
    me, host, deadline = os.getpid(), socket.gethostname(), time.monotonic() + wait
    removed = 0
    for base in bases:
        lock = store.RunLock(base)
        info = lock.holder()
        if not info or info.get("host") != host or not isinstance(info.get("pid"), int):
            continue
        pid = info["pid"]
        if pid != me and store._pid_alive(pid):
            if _parent_of(pid) != me:
                continue  # another sweep's
            while store._pid_alive(pid) and time.monotonic() < deadline:
                time.sleep(0.05)
            if store._pid_alive(pid):
                continue
        if lock.holder() == info:
            lock.path.unlink(missing_ok=True)
            removed += 1
    return removed


def _engine(
    engine: str | engines_mod.Engine | None, n_jobs: int | None, scheduler: str | None
) -> engines_mod.Engine:
    if engine is None:
        engine = "dask" if scheduler is not None else "joblib"
    if not isinstance(engine, str):
        if scheduler is not None:
            raise ValueError("give scheduler or an Engine instance, not both")
        return engines_mod.get(engine)
    if scheduler is not None and engine != "dask":
        raise ValueError(f"a scheduler address needs engine 'dask', not {engine!r}")
    if engine == "joblib":
        return engines_mod.get(engine, n_jobs=n_jobs)
    if engine == "dask":
        return engines_mod.get(engine, address=scheduler, n_workers=n_jobs)
    return engines_mod.get(engine)


def load_sweep(out: str | Path, *, complete_only: bool = True) -> list[RunResult]:
    """Every run record in ``out`` (complete ones only, by default), sorted by name.

    A damaged record is skipped with one warning line naming its file.
    """
    return store.load_records(out, complete_only=complete_only)
