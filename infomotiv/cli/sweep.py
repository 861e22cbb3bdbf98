"""``infomotiv sweep``: a grid of runs (thin layer over
:func:`infomotiv.experiments.sweep` and :mod:`infomotiv.experiments.sweepfile`).

``infomotiv sweep paper:cartpole-B --scale 0.1 --out results/B`` runs a reduced
version of the paper's controller-B experiment; ``infomotiv sweep FILE.toml``
a sweep file; ``infomotiv sweep cartpole-swingup --irf pi --gamma 0 --gamma
0.0125 --seeds 10 --batches 2000`` a grid given by flags. A flag given on the
command line overrides the file. Rerun the same command after an interruption:
complete runs are loaded, interrupted ones resume from their checkpoint.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click
from click.core import ParameterSource

from ._options import component_kwargs, component_options

__all__ = ["sweep_command"]

#: the paper's cart-pole gamma grid (0 to 5 %), the default of --gamma
GAMMAS = (0.0, 0.0125, 0.025, 0.0375, 0.05)
DEFAULT_SEEDS = 10


def _given(ctx: click.Context, name: str) -> bool:
    return ctx.get_parameter_source(name) is ParameterSource.COMMANDLINE


def _is_file(source: str) -> bool:
    return source.startswith("paper:") or source.endswith(".toml") or Path(source).is_file()


@click.command("sweep")
@click.argument("source", required=False, metavar="FILE.toml|paper:NAME|TASK")
@click.option("--list", "list_", is_flag=True, help="List the paper's shipped experiments.")
@click.option(
    "--irf", "irfs", type=click.Choice(["pi", "entropy", "none"]), multiple=True,
    default=("pi", "entropy"), show_default=True, help="Intrinsic reward (repeatable).",
)  # fmt: skip
@click.option(
    "--gamma", "gammas", type=click.FloatRange(min=0.0), multiple=True, default=GAMMAS,
    show_default=True,
    help="IRF weight gamma (repeatable); the default is the paper's grid, 0 to 5 %.",
)  # fmt: skip
@click.option(
    "--seeds", type=int, default=DEFAULT_SEEDS, show_default=True,
    help="Seeds 0..N-1 (a sweep file: its own seeds unless given).",
)  # fmt: skip
@click.option(
    "--batches", type=int, default=None,
    help="Batches per run [default: the sweep file's, else the task's paper count].",
)  # fmt: skip
@click.option(
    "--scale", type=float, default=None,
    help="Reduced sweep, 0 < F <= 1: the first max(1, ceil(F*n)) of the n seeds and "
    "max(1, ceil(F*B)) of the B batches (before --seeds/--batches)  [default: 1, "
    "the full scale].",
)  # fmt: skip
@click.option(
    "--out", type=click.Path(file_okay=False, path_type=Path), default=Path("results"),
    show_default=True, help="Directory of the runs' records (shared by all workers).",
)  # fmt: skip
@click.option(
    "--engine",
    default=None,
    help="serial, joblib or dask [default: joblib; dask with --scheduler].",
)
@click.option(
    "--jobs", type=int, default=None,
    help="Worker processes (joblib, dask LocalCluster) [default: all cores].",
)  # fmt: skip
@click.option("--scheduler", default=None, help="Dask scheduler address (implies --engine dask).")
@click.option(
    "--threads", type=int, default=1, show_default=True,
    help="Threads per run (numba, BLAS, parallel episodes); 0: leave them unlimited.",
)  # fmt: skip
@component_options
@click.option(
    "--dry-run", is_flag=True,
    help="Print the runs, episodes and estimated CPU hours (measured) and exit.",
)  # fmt: skip
@click.option(
    "--cost-batches", type=int, default=2, show_default=True,
    help="With --dry-run: batches timed per group of alike runs for the CPU hours "
    "estimate (0: count runs only).",
)  # fmt: skip
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.pass_context
def sweep_command(
    ctx, source, list_, irfs, gammas, seeds, batches, scale, out, engine, jobs, scheduler,
    threads, dry_run, cost_batches, quiet, **components,
) -> None:  # fmt: skip
    """Run a sweep: a sweep FILE.toml, a paper experiment paper:NAME (see --list), or
    TASK over --irf x --gamma x --seeds. Every run is written to --out."""
    from ..experiments import sweepfile
    from ..experiments.sweep import SweepError, share_gamma0, sweep
    from ..registry import PluginLoadError, UnknownNameError

    if list_:
        _list(sweepfile)
        return
    if source is None:
        raise click.UsageError("give a sweep FILE.toml, paper:NAME or a TASK (or --list)")
    try:
        spec = _spec(ctx, source, sweepfile, irfs, gammas, seeds, batches, scale, components)
        configs = [
            c for c in spec.configs() if not (c.get("irf") is None and c.get("gamma", 0.0) != 0.0)
        ]
        if not configs:
            raise click.ClickException("no runs: --irf none only goes with --gamma 0")
        if dry_run:
            n = len(share_gamma0(configs))
            click.echo(
                f"{spec.source}: {n} runs ({len(configs)} grid points, the gamma = 0 ones "
                f"shared by every IRF) x {spec.fixed.get('batches') or 'the paper count of'} "
                "batches"
            )
            if cost_batches < 0:
                raise click.ClickException(f"--cost-batches must be >= 0, got {cost_batches}")
            if cost_batches:
                _echo_cost(configs, cost_batches)
            return
        results = sweep(
            out, configs=configs, engine=engine, n_jobs=jobs, scheduler=scheduler,
            threads=threads or None, progress=not quiet,
            source=spec.source if _is_file(source) else None,
            axis_names=list(spec.axes),
        )  # fmt: skip
    except (UnknownNameError, SweepError) as exc:
        raise click.ClickException(str(exc)) from None
    except (ValueError, TypeError, ImportError, PluginLoadError, OSError) as exc:
        raise click.ClickException(str(exc).splitlines()[0]) from None
    wall = sum(r.wall_time for r in results)
    loaded = sum(r.loaded for r in results)
    click.echo(
        f"{out}: {len(results)} runs complete ({loaded} loaded from earlier records; "
        f"{wall:.1f} s of run time)"
    )


def _echo_cost(configs: list[dict[str, Any]], batches: int) -> None:
    """Episodes and CPU-hours of the sweep, from a quick measurement per group of
    alike runs (:func:`infomotiv.experiments.cost.sweep_cost`)."""
    import os
    import platform

    from ..experiments.cost import sweep_cost

    est = sweep_cost(configs, batches=batches)
    for g in est.groups:
        click.echo(
            f"  {g.label}: {g.runs} runs x {g.batches} batches x {g.episodes_per_batch} "
            f"episodes = {g.episodes:,} episodes, {g.cpu_per_episode:.3g} s CPU each "
            f"-> {g.cpu_hours:,.1f} CPU-hours"
        )
    click.echo(
        f"total: {est.runs} runs, {est.episodes:,} episodes, {est.cpu_hours:,.1f} CPU-hours "
        f"(one thread per run; cost per batch measured now over {batches} batches per group "
        f"on this machine, {platform.machine()}, {os.cpu_count()} cores)"
    )


def _list(sweepfile: Any) -> None:
    from ..experiments.sweep import share_gamma0

    for name in sweepfile.paper_names():
        spec = sweepfile.load(name)
        n = len(share_gamma0(spec.configs()))
        b = spec.fixed.get("batches")
        click.echo(f"{name:26s} {n:4d} runs x {b:5d} batches  {spec.description}")


def _spec(
    ctx: click.Context, source: str, sweepfile: Any, irfs: tuple[str, ...],
    gammas: tuple[float, ...], seeds: int, batches: int | None, scale: float | None,
    components: dict[str, Any],
) -> Any:  # fmt: skip
    """The sweep of a file (with the flags given on the command line overriding
    it) or of TASK and the flags."""
    if seeds < 1:
        raise click.ClickException(f"--seeds must be >= 1, got {seeds}")
    irf_values = [None if i == "none" else i for i in irfs]
    comp = component_kwargs(**components)
    if not _is_file(source):
        spec = sweepfile.SweepSpec(
            source, fixed={"task": source, "batches": batches, **comp},
            axes={"irf": irf_values, "gamma": list(gammas), "seed": list(range(seeds))},
        )  # fmt: skip
        return spec.scaled(scale) if scale is not None else spec
    spec = sweepfile.load(source)
    if scale is not None:
        spec = spec.scaled(scale)
    over: dict[str, Any] = {}
    if _given(ctx, "irfs"):
        over["irf"] = irf_values
    if _given(ctx, "gammas"):
        over["gamma"] = list(gammas)
    if _given(ctx, "seeds"):
        over["seed"] = list(range(seeds))
    if _given(ctx, "batches"):
        over["batches"] = batches
    for name in ("learner", "estimator", "combiner"):
        if _given(ctx, name):
            over[name] = comp[name]
    spec = spec.override(**over)
    for table in ("task_params", "learner_params", "estimator_params", "combiner_params"):
        for key, value in comp[table].items():  # NAME=VALUE flags override the file's
            spec.axes.pop(f"{table}.{key}", None)
            spec.fixed.setdefault(table, {})[key] = value
    return spec
