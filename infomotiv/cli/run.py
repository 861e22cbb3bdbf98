"""``infomotiv run``: one learning run from the command line (thin layer over
:func:`infomotiv.experiments.run`).

``infomotiv run cartpole-swingup --irf pi --gamma 0.0125 --batches 2000 --seed 3
--out results/`` shows a progress bar and writes ``results/<run_id>.npz`` and
``.json`` atomically (every ``--save-every`` batches and at the end).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from ._options import component_kwargs, component_options

__all__ = ["run_command"]


@click.command("run")
@click.argument("task")
@click.option(
    "--irf",
    type=click.Choice(["pi", "entropy", "none"]),
    default="pi",
    show_default=True,
    help="Intrinsic reward: one-step predictive information, entropy, or none.",
)
@click.option("--gamma", type=float, default=0.0, show_default=True, help="IRF weight gamma.")
@click.option("--batches", type=int, default=None, help="Learning batches (default: the paper's).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the run.")
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("results"),
    show_default=True,
    help="Directory for <run_id>.npz / .json.",
)
@component_options
@click.option("--save-every", type=int, default=100, show_default=True, help="Checkpoint period.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def run_command(
    task: str,
    irf: str,
    gamma: float,
    batches: int,
    seed: int,
    out: Path,
    save_every: int,
    quiet: bool,
    **components: Any,
) -> None:
    """Learn TASK (e.g. cartpole-swingup) and write the per-batch record to --out."""
    from ..experiments.run import run, run_id
    from ..registry import PluginLoadError, UnknownNameError

    kwargs = component_kwargs(**components)
    try:
        res = run(
            task=task, irf=None if irf == "none" else irf, gamma=gamma, batches=batches,
            seed=seed, out=out, save_every=save_every, progress=not quiet, **kwargs,
        )  # fmt: skip
    except UnknownNameError as exc:
        raise click.ClickException(str(exc)) from None
    except (ValueError, TypeError, PluginLoadError, OSError) as exc:
        raise click.ClickException(str(exc).splitlines()[0]) from None
    name = run_id(res.config)
    tail = res.r_ex[-max(1, len(res.r_ex) // 10) :].mean()
    click.echo(
        f"{out / name}.npz: {len(res.r_ex)} batches in {res.wall_time:.1f} s; "
        f"mean R_ex over the last 10% {tail:.1f}, best R_ex {res.best_r_ex:.1f}"
    )
