"""``infomotiv reproduce [NAME]``: a reduced reproduction of one of the paper's
findings in one command: a small built-in sweep (through
:func:`infomotiv.experiments.sweep`), its cell table with the statistics
(:func:`~infomotiv.experiments.cells`) and its figure
(:func:`~infomotiv.experiments.plot.plot_sweep`).

``infomotiv reproduce`` (NAME ``cartpole-B``): the cart-pole swing-up with
controller B, the paper's 10000 PGPE batches per run, gamma 0 and 1.25 %, PI
and entropy, 8 seeds (the paper: 100 seeds and gamma up to 5 %). Resumable:
rerun the same command after an interruption. ``--list`` lists the names.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import click

__all__ = ["reproduce_command", "REPRODUCTIONS"]

#: name -> (what it reproduces, the sweep's fixed run arguments and grid)
REPRODUCTIONS: dict[str, dict[str, Any]] = {
    "cartpole-B": {
        "what": "cart-pole swing-up, controller B (paper, Fig. 'Results for cart-pole "
        "experiments' A-D, reduced: gamma 0 and 1.25 %)",
        "run": {
            "task": "cartpole-swingup",
            "learner": "pgpe",
            "estimator": "binned",
            "combiner": "linear",
            "task_params": {"controller": "B"},
        },  # fmt: skip
        "irf": ("pi", "entropy"),
        "gamma": (0.0, 0.0125),
        "batches": 10000,
        "seeds": 8,
    },
}


def _shared_gamma0(run_args: dict[str, Any], irfs: tuple[str, ...]) -> bool:
    """Whether experiments.run can log several IRFs in one gamma = 0 run."""
    from ..experiments.run import run

    try:
        run(**run_args, irf=sorted(irfs), gamma=0.0, batches=1, seed=0)
    except (ValueError, TypeError):
        return False
    return True


def configs_of(name: str, seeds: int, batches: int, shared: bool) -> list[dict[str, Any]]:
    """The run configurations of reproduction ``name``.

    gamma = 0 learns from R_ex alone: with ``shared`` it is one run per seed
    logging R_in of every IRF, else one run per IRF and seed (the same learning).
    """
    spec = REPRODUCTIONS[name]
    out = []
    for seed in range(seeds):
        for gamma in spec["gamma"]:
            if gamma == 0.0 and shared:
                out.append({**spec["run"], "irf": sorted(spec["irf"]), "gamma": 0.0,
                            "seed": seed, "batches": batches})  # fmt: skip
                continue
            for irf in spec["irf"]:
                out.append({**spec["run"], "irf": irf, "gamma": gamma, "seed": seed,
                            "batches": batches})  # fmt: skip
    return out


@click.command("reproduce")
@click.argument("name", default="cartpole-B")
@click.option("--seeds", type=int, default=None, help="Seeds 0..N-1 (default: the preset's, 8).")
@click.option("--batches", type=int, default=None,
              help="Batches per run (default: the preset's, the paper's 10000).")  # fmt: skip
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Results folder (default results/NAME); give it its own folder.")  # fmt: skip
@click.option("--jobs", type=int, default=None, help="Processes (default: every core).")
@click.option("--list", "list_", is_flag=True, help="List the reproductions and exit.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def reproduce_command(name, seeds, batches, out, jobs, list_, quiet) -> None:
    """Run the reduced reproduction NAME (default cartpole-B), then print its
    cell table (final R_ex, how many runs reached the task's threshold, the
    p-value against gamma = 0) and draw its figure."""
    from ..experiments.plot import plot_sweep
    from ..experiments.sweep import sweep
    from .results import load_tables
    from .run import _record_stamps

    if list_:
        for key, spec in REPRODUCTIONS.items():
            click.echo(f"{key}: {spec['what']}; {spec['seeds']} seeds x {spec['batches']} batches")
        return
    if name not in REPRODUCTIONS:
        raise click.BadParameter(
            f"unknown reproduction {name!r}; choose from {', '.join(REPRODUCTIONS)}",
            param_hint="NAME",
        )
    spec = REPRODUCTIONS[name]
    seeds = spec["seeds"] if seeds is None else seeds
    batches = spec["batches"] if batches is None else batches
    for opt, value in (("--seeds", seeds), ("--batches", batches)):
        if value < 1:
            raise click.BadParameter(f"must be >= 1, got {value}", param_hint=opt)
    if jobs is not None and jobs < 1:
        raise click.BadParameter(f"must be >= 1, got {jobs}", param_hint="--jobs")
    out = out or Path("results") / name
    shared = _shared_gamma0(spec["run"], spec["irf"])
    configs = configs_of(name, seeds, batches, shared)
    click.echo(f"{spec['what']}: {len(configs)} runs ({seeds} seeds x {batches} batches) "
               f"into {out}", err=True)  # fmt: skip
    before = _record_stamps(out)
    t0 = time.perf_counter()
    try:
        sweep(out, configs=configs, n_jobs=jobs, progress=not quiet)
    except (ValueError, TypeError, OSError) as exc:
        raise click.ClickException(str(exc).splitlines()[0]) from None
    wall = time.perf_counter() - t0
    after = _record_stamps(out)
    fresh = sum(1 for k, v in after.items() if before.get(k) != v)
    runs, cells, _ = load_tables(out, (), 50, 0.1, 2000, 0)
    figure = out / "curves.png"
    plot_sweep(out, out=figure, smooth=max(1, batches // 100))
    from ..experiments.results import cell_table, table_notes

    click.echo(cell_table(cells))
    click.echo(table_notes(cells, runs))
    click.echo(f"{len(configs)} runs ({fresh} computed now, the others loaded from earlier "
               f"records) in {wall:.0f} s wall time; figure: {figure}")  # fmt: skip
