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

#: name -> what it reproduces, the paper sweep file it reduces and the reduction
REPRODUCTIONS: dict[str, dict[str, Any]] = {
    "cartpole-B": {
        "what": "cart-pole swing-up, controller B (paper, Fig. 'Results for cart-pole "
        "experiments' A-D, reduced: gamma 0 and 1.25 %)",
        "source": "paper:cartpole-B",
        "override": {"gamma": [0.0, 0.0125]},
        "batches": 10000,
        "seeds": 8,
    },
}


def configs_of(name: str, seeds: int, batches: int) -> list[dict[str, Any]]:
    """The run configurations of reproduction ``name``: its paper sweep file with
    the preset's grid, seeds 0..seeds-1 and ``batches`` (the sweep computes the
    gamma = 0 runs once for both IRFs)."""
    from ..experiments import sweepfile

    spec = REPRODUCTIONS[name]
    reduced = sweepfile.load(spec["source"]).override(
        **spec["override"], seed=list(range(seeds)), batches=batches
    )
    return reduced.configs()


@click.command("reproduce")
@click.argument("name", default="cartpole-B")
@click.option("--seeds", type=int, default=None, envvar="INFOMOTIV_REPRODUCE_SEEDS",
              show_envvar=True, help="Seeds 0..N-1 (default: the preset's, 8).")  # fmt: skip
@click.option("--batches", type=int, default=None, envvar="INFOMOTIV_REPRODUCE_BATCHES",
              show_envvar=True,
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
    from ..experiments.sweep import SweepError, sweep
    from .results import load_tables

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
    configs = configs_of(name, seeds, batches)
    click.echo(f"{spec['what']}: {seeds} seeds x {batches} batches into {out}", err=True)
    t0 = time.perf_counter()
    try:
        done = sweep(
            out,
            configs=configs,
            n_jobs=jobs,
            progress=not quiet,
            source=REPRODUCTIONS[name]["source"],
            axis_names=("irf", "gamma", "seed"),
        )
    except SweepError as exc:
        raise click.ClickException(str(exc)) from None
    except (ValueError, TypeError, OSError) as exc:
        raise click.ClickException(str(exc).splitlines()[0]) from None
    wall = time.perf_counter() - t0
    fresh = sum(not r.loaded for r in done)
    runs, cells, _ = load_tables(out, (), 50, 0.1, 2000, 0)
    figure = out / "curves.png"
    plot_sweep(out, out=figure, smooth=max(1, batches // 100))
    from ..experiments.results import cell_table, table_notes

    click.echo(cell_table(cells))
    click.echo(table_notes(cells, runs))
    click.echo(f"{len(done)} runs ({fresh} computed now, the others loaded from earlier "
               f"records) in {wall:.0f} s wall time; figure: {figure}")  # fmt: skip
