"""What a sweep costs before it runs: runs, episodes and CPU-hours from a quick measurement.

>>> from infomotiv.experiments import cost, sweepfile
>>> spec = sweepfile.load("paper:hexapod-rescue-h0.2")             # doctest: +SKIP
>>> est = cost.sweep_cost(spec.configs())                          # doctest: +SKIP
>>> est.cpu_hours                                                  # doctest: +SKIP

The runs of a sweep that cost alike (same task and task parameters, learner,
IRFs and estimator; seeds and gamma aside) form one group; for each group one
of its runs is started for ``1 + batches`` learning batches on one thread,
without writing anything, and the CPU time of the last ``batches`` of them
(the first pays for compilation and warm-up) is its cost per batch. So the
estimate counts everything a batch does (episodes, IRFs, learner update) on
this machine, for controllers drawn from the learner's initial search
distribution: learned controllers may cost a little more or less per episode
(more or fewer contacts). The total is

    CPU-hours = sum over groups of (runs x batches per run x CPU s per batch) / 3600.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .._validation import check_int

__all__ = ["GroupCost", "SweepCost", "sweep_cost"]

#: config keys that do not change what a batch costs (only what it learns)
_FREE = ("seed", "gamma", "combiner_params", "out", "progress", "resume", "threads", "wait")


@dataclass
class GroupCost:
    """The measured cost of one group of a sweep's runs (see the module docstring)."""

    label: str
    runs: int
    batches: int  # per run
    episodes_per_batch: int
    cpu_per_batch: float  # seconds

    @property
    def cpu_per_episode(self) -> float:
        return self.cpu_per_batch / self.episodes_per_batch

    @property
    def episodes(self) -> int:
        return self.runs * self.batches * self.episodes_per_batch

    @property
    def cpu_hours(self) -> float:
        return self.runs * self.batches * self.cpu_per_batch / 3600.0


@dataclass
class SweepCost:
    """Runs, episodes and CPU-hours of a sweep: the sum over its :class:`GroupCost` s."""

    groups: list[GroupCost] = field(default_factory=list)

    @property
    def runs(self) -> int:
        return sum(g.runs for g in self.groups)

    @property
    def episodes(self) -> int:
        return sum(g.episodes for g in self.groups)

    @property
    def cpu_hours(self) -> float:
        return sum(g.cpu_hours for g in self.groups)


def _label(config: Mapping[str, Any], task: Any) -> str:
    """``task(params) irf=...``: the task parameters given, and those the task
    added later (``added_params``, e.g. the rescue task's physics) always."""
    shown = dict(config.get("task_params") or {})
    for k in getattr(type(task), "added_params", {}):
        shown.setdefault(k, getattr(task, k, None))
    params = ", ".join(f"{k}={v!r}" for k, v in sorted(shown.items()))
    irf = config.get("irf", "pi")
    irf = "+".join(irf) if isinstance(irf, list) else str(irf)
    return f"{config.get('task')}({params}) irf={irf}"


def sweep_cost(configs: Sequence[Mapping[str, Any]], *, batches: int = 2) -> SweepCost:
    """Measure what the runs ``configs`` (:func:`~infomotiv.experiments.run` keyword
    dicts, as a sweep makes them; the gamma = 0 ones shared as the sweep shares
    them) cost, ``batches`` timed batches per group (module docstring)."""
    from .run import _RUN_DEFAULTS, _setup, run
    from .sweep import share_gamma0

    batches = check_int(batches, "batches", minimum=1)
    groups: dict[str, tuple[dict[str, Any], int]] = {}
    for c in share_gamma0(configs):
        key = json.dumps(
            {k: v for k, v in c.items() if k not in _FREE}, sort_keys=True, default=repr
        )
        first, n = groups.get(key, (dict(c), 0))
        groups[key] = (first, n + 1)
    out = SweepCost()
    for config, n in groups.values():
        kw = {k: v for k, v in config.items() if k in _RUN_DEFAULTS}
        task, opt, *_, full = _setup(**{**_RUN_DEFAULTS, **kw})
        per_run, per_batch = int(full["batches"]), int(opt.ask().shape[0])
        stamps: list[float] = []

        def tick(done: int, total: int, stamps: list[float] = stamps) -> None:
            stamps.append(time.process_time())

        run(**{**kw, "batches": 1 + batches}, out=None, progress=tick, threads=1)
        cpu = (stamps[-1] - stamps[0]) / batches
        out.groups.append(GroupCost(_label(config, task), n, per_run, per_batch, cpu))
    return out
