"""Execution engines for sweeps: where the runs of a sweep execute.

A sweep's unit of work is a whole run (seconds to hours), so an engine only
has to map a picklable function over run configurations and hand back results
as they complete; its own overhead (a few ms per task) does not matter.

* ``"serial"``: in this process, one after the other (debugging, tests).
* ``"joblib"`` (default): local processes through joblib's loky backend,
  ``n_jobs`` of them (default: every core).
* ``"dask"``: a Dask distributed cluster, ``Client(address)`` or a given
  ``client`` (with dask-jobqueue or dask-kubernetes this is SLURM, PBS or
  Kubernetes), or a LocalCluster started for the sweep;
  ``pip install "infomotiv[cluster]"``. See docs/experiments.md.

Engines are found through the registry ``infomotiv.experiments.engines``
(entry-point group ``infomotiv.engines``), so a plugin can add another one
(Ray, a job queue) without a change here.
"""

from __future__ import annotations

import abc
import os
import sys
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
        Scheduler address for ``dask.distributed.Client(address)`` (e.g.
        ``"tcp://10.0.0.5:8786"``, or ``cluster.scheduler_address`` of a
        dask-jobqueue ``SLURMCluster``). Without it (and without ``client``) a
        LocalCluster of ``n_workers`` processes with one thread each is
        started for the sweep, and stderr says so.
    client : dask.distributed.Client, optional
        An existing client (e.g. on a dask-jobqueue SLURMCluster).
    n_workers : int, optional
        Workers of the LocalCluster (default: every core).
    """

    name = "dask"

    def __init__(
        self, address: str | None = None, client: Any = None, n_workers: int | None = None
    ) -> None:
        self.address = address
        self.client = client
        self.n_workers = n_workers
        if n_workers is not None:
            check_int(n_workers, "n_workers", minimum=1)

    def _connect(self) -> tuple[Any, Any]:
        """The client to use and the LocalCluster started for it (or None)."""
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as exc:
            raise ImportError(
                'engine "dask" needs dask.distributed: pip install "infomotiv[cluster]"'
            ) from exc
        if self.client is not None:
            return self.client, None
        if self.address is not None:
            return Client(self.address), None
        n = self.n_workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True)
        print(
            f"dask: no scheduler address given; started a LocalCluster of {n} worker "
            f"processes at {cluster.scheduler_address} (dashboard {cluster.dashboard_link})",
            file=sys.stderr,
        )
        return Client(cluster), cluster

    def map_unordered(self, fn, items):
        from dask.distributed import as_completed

        client, cluster = self._connect()
        try:
            task = _Indexed(fn)
            futures = client.map(task, list(enumerate(items)), pure=False)
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            if self.client is None:
                client.close()
            if cluster is not None:
                cluster.close()


registry: Registry[Engine] = Registry("engine", "infomotiv.engines", base=Engine)
get, register, available = registry.verbs()
