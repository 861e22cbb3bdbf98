"""``infomotiv sweep``: a grid of runs (thin layer over
:func:`infomotiv.experiments.sweep`).

``infomotiv sweep cartpole-swingup --irf pi --irf entropy --gamma 0 --gamma 0.0125
--seeds 10 --batches 2000 --out results/B`` runs the grid (resumable: rerun the
same command after an interruption).
"""

from __future__ import annotations

from pathlib import Path

import click

from ._options import component_kwargs, component_options

__all__ = ["sweep_command"]


@click.command("sweep")
@click.argument("task")
@click.option(
    "--irf",
    "irfs",
    type=click.Choice(["pi", "entropy", "none"]),
    multiple=True,
    help="Intrinsic reward (repeatable); default pi and entropy.",
)
@click.option("--gamma", "gammas", type=float, multiple=True, help="IRF weight (repeatable).")
@click.option("--seeds", type=int, default=10, show_default=True, help="Seeds 0..N-1.")
@click.option("--batches", type=int, default=None, help="Batches per run (default: the paper's).")
@click.option(
    "--out", type=click.Path(file_okay=False, path_type=Path), default=Path("results"),
    show_default=True, help="Directory of the runs' records.",
)  # fmt: skip
@click.option("--engine", default="joblib", show_default=True, help="serial, joblib or dask.")
@click.option("--jobs", type=int, help="Processes for the joblib engine (default: all cores).")
@component_options
@click.option("--quiet", is_flag=True, help="No progress bar.")
def sweep_command(
    task, irfs, gammas, seeds, batches, out, engine, jobs, quiet, **components
) -> None:  # fmt: skip
    """Run TASK over IRFs x gammas x seeds; every run is written to --out."""
    from ..experiments.sweep import sweep
    from ..registry import PluginLoadError, UnknownNameError

    irf_values = [None if i == "none" else i for i in (irfs or ("pi", "entropy"))]
    gamma_values = list(gammas or (0.0, 0.0125, 0.025, 0.0375, 0.05))
    if seeds < 1:
        raise click.ClickException(f"--seeds must be >= 1, got {seeds}")
    shared = component_kwargs(**components)
    configs = [
        {"task": task, "irf": irf, "gamma": g, "seed": s, "batches": batches, **shared}
        for irf in irf_values for g in gamma_values for s in range(seeds)
        if not (irf is None and g != 0.0)
    ]  # fmt: skip
    if not configs:
        raise click.ClickException("no runs: --irf none only goes with --gamma 0")
    try:
        results = sweep(out, configs=configs, engine=engine, n_jobs=jobs, progress=not quiet)
    except UnknownNameError as exc:
        raise click.ClickException(str(exc)) from None
    except (ValueError, TypeError, ImportError, PluginLoadError, OSError) as exc:
        raise click.ClickException(str(exc).splitlines()[0]) from None
    wall = sum(r.wall_time for r in results)
    click.echo(f"{out}: {len(results)} runs complete ({wall:.1f} s of run time)")
