"""Execution engines for sweeps: where the runs of a sweep execute.

A sweep's unit of work is a whole run (seconds to hours), so an engine only
has to map a picklable function over run configurations and hand back results
as they complete; its own overhead (a few ms per task) does not matter.

* ``"serial"``: in this process, one after the other (debugging, tests).
* ``"joblib"`` (default): local processes through joblib's loky backend,
  ``n_jobs`` of them (default: every core).
* ``"dask"``: a Dask distributed cluster, ``Client(address)`` or a given
  ``client`` (with dask-jobqueue or dask-kubernetes this is SLURM, PBS or
  Kubernetes); ``pip install "infomotiv[cluster]"``.

Engines are found through the registry ``infomotiv.experiments.engines``
(entry-point group ``infomotiv.engines``), so a plugin can add another one
(Ray, a job queue) without a change here.
"""

from __future__ import annotations

import abc
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from .._params import ParamsMixin
from .._validation import check_int
from ..registry import Registry

__all__ = [
    "Engine",
    "SerialEngine",
    "JoblibEngine",
    "DaskEngine",
    "registry",
    "get",
    "register",
    "available",
]


class Engine(ParamsMixin, abc.ABC):
    """Maps ``fn`` over ``items``, yielding ``(index, result)`` as runs finish."""

    @abc.abstractmethod
    def map_unordered(
        self, fn: Callable[[Any], Any], items: Sequence[Any]
    ) -> Iterator[tuple[int, Any]]:
        """Yield ``(i, fn(items[i]))`` for every i, in completion order."""


class _Indexed:
    """``fn`` that also returns the index it was given (picklable)."""

    def __init__(self, fn: Callable[[Any], Any]) -> None:
        self.fn = fn

    def __call__(self, pair: tuple[int, Any]) -> tuple[int, Any]:
        i, item = pair
        return i, self.fn(item)


class SerialEngine(Engine):
    """Runs every item in this process, in order."""

    name = "serial"

    def __init__(self) -> None:
        pass

    def map_unordered(self, fn, items):
        for i, item in enumerate(items):
            yield i, fn(item)


class JoblibEngine(Engine):
    """Local worker processes (joblib, loky backend).

    Parameters
    ----------
    n_jobs : int, optional
        Worker processes; default ``os.cpu_count()``; 1 runs in this process.
    """

    name = "joblib"

    def __init__(self, n_jobs: int | None = None) -> None:
        self.n_jobs = n_jobs
        if n_jobs is not None:
            check_int(n_jobs, "n_jobs", minimum=1)

    def map_unordered(self, fn, items):
        n_jobs = self.n_jobs or os.cpu_count() or 1
        if n_jobs == 1 or len(items) <= 1:
            yield from SerialEngine().map_unordered(fn, items)
            return
        from joblib import Parallel, delayed

        task = _Indexed(fn)
        par = Parallel(n_jobs=min(n_jobs, len(items)), return_as="generator_unordered")
        yield from par(delayed(task)(pair) for pair in enumerate(items))


class DaskEngine(Engine):
    """A Dask distributed cluster.

    Parameters
    ----------
    address : str, optional
        Scheduler address for ``dask.distributed.Client(address)``; without it
        (and without ``client``) a local cluster is started.
    client : dask.distributed.Client, optional
        An existing client (e.g. on a dask-jobqueue SLURMCluster).
    """

    name = "dask"

    def __init__(self, address: str | None = None, client: Any = None) -> None:
        self.address = address
        self.client = client

    def map_unordered(self, fn, items):
        try:
            from dask.distributed import Client, as_completed
        except ImportError as exc:
            raise ImportError(
                'engine "dask" needs dask.distributed: pip install "infomotiv[cluster]"'
            ) from exc
        client = self.client or Client(self.address)
        try:
            task = _Indexed(fn)
            futures = client.map(task, list(enumerate(items)), pure=False)
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            if self.client is None:
                client.close()


registry: Registry[Engine] = Registry("engine", "infomotiv.engines", base=Engine)
get, register, available = registry.verbs()
