"""``infomotiv plot RESULTS --out fig.png``: a results folder in the paper's
layout (thin layer over :func:`infomotiv.experiments.plot.plot_sweep`).

``--kind curves`` (default): per IRF, R_ex and R_in over batches, one curve per
gamma; ``--kind thresholds``: batches until R_ex reaches each threshold, per
gamma, with bootstrap intervals and the significant cells marked.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import click

__all__ = ["plot_command"]


@click.command("plot")
@click.argument("results", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option(
    "--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
    help="Image file (.png, .pdf, .svg); default RESULTS/curves.png or thresholds.png.",
)  # fmt: skip
@click.option(
    "--kind", type=click.Choice(["curves", "thresholds"]), default="curves", show_default=True,
    help="Learning curves, or batches to threshold per gamma.",
)  # fmt: skip
@click.option(
    "--metric", "metrics", multiple=True,
    type=click.Choice(["r_ex", "r_in", "reward", "beta"]),
    help="Rows of the curves figure (repeatable); default r_ex and r_in.",
)  # fmt: skip
@click.option("--by", default="gamma", show_default=True,
              help="Grid axis (or comma-separated axes) giving one curve per value.")  # fmt: skip
@click.option("--smooth", type=int, default=50, show_default=True,
              help="Moving-mean window in batches (>= 1).")  # fmt: skip
@click.option(
    "--threshold", "thresholds", type=float, multiple=True,
    help="R_ex threshold for --kind thresholds (repeatable); default: the task's.",
)  # fmt: skip
@click.option("--n-boot", type=int, default=2000, show_default=True, help="Bootstrap resamples.")
@click.option("--title", default=None)
def plot_command(results, out, kind, metrics, by, smooth, thresholds, n_boot, title) -> None:
    """Plot the complete runs in RESULTS (a sweep's folder)."""
    from ..experiments.plot import plot_sweep

    if smooth < 1:
        raise click.BadParameter(f"must be >= 1, got {smooth}", param_hint="--smooth")
    out = out or results / f"{kind}.png"
    keys = tuple(k.strip() for k in by.split(",") if k.strip())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            fig = plot_sweep(results, out=out, kind=kind, by=keys,
                             metrics=metrics or ("r_ex", "r_in"), smooth=smooth,
                             thresholds=list(thresholds) or None, n_boot=n_boot,
                             title=title)  # fmt: skip
        except (ValueError, OSError) as exc:
            raise click.ClickException(str(exc).splitlines()[0]) from None
        finally:
            for w in caught:
                if "damaged record" in str(w.message):
                    click.echo(f"warning: {w.message}", err=True)
    click.echo(f"{out}: {fig._suptitle.get_text() if fig._suptitle else kind}")
