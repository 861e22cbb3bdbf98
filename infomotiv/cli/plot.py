"""``infomotiv plot RESULTS --out fig.png``: learning curves of a sweep's runs
(thin layer over :func:`infomotiv.experiments.plot_results`)."""

from __future__ import annotations

from pathlib import Path

import click

__all__ = ["plot_command"]


@click.command("plot")
@click.argument("results", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option(
    "--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
    help="Image file (.png, .pdf, .svg); default RESULTS/curves.png.",
)  # fmt: skip
@click.option(
    "--metric", "metrics", multiple=True,
    type=click.Choice(["r_ex", "r_in", "reward", "beta"]),
    help="Panels (repeatable); default r_ex and r_in.",
)  # fmt: skip
@click.option("--by", default="irf,gamma", show_default=True, help="Config keys to group by.")
@click.option("--smooth", type=int, default=50, show_default=True, help="Moving-average window.")
@click.option("--title", default=None)
def plot_command(results, out, metrics, by, smooth, title) -> None:
    """Plot the learning curves of the complete runs in RESULTS."""
    from ..experiments.plot import plot_results
    from ..experiments.sweep import load_sweep

    runs = load_sweep(results)
    if not runs:
        raise click.ClickException(f"no complete run records in {results}")
    out = out or results / "curves.png"
    keys = tuple(k.strip() for k in by.split(",") if k.strip())
    try:
        plot_results(runs, out=out, metrics=metrics or ("r_ex", "r_in"), by=keys,
                     smooth=max(1, smooth), title=title)  # fmt: skip
    except (ValueError, OSError) as exc:
        raise click.ClickException(str(exc).splitlines()[0]) from None
    click.echo(f"{out}: {len(runs)} runs")
