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

__all__ = ["run_command", "component_options", "component_kwargs"]


def _params(items: tuple[str, ...], option: str) -> dict[str, Any]:
    from ..cli import parse_param

    out: dict[str, Any] = {}
    for text in items:
        try:
            name, value = parse_param(text)
        except click.BadParameter as exc:
            raise click.BadParameter(exc.format_message(), param_hint=option) from None
        out[name] = value
    return out


_COMPONENT_OPTIONS = (
    click.option("--learner", default="pgpe", show_default=True, help="Registered learner."),
    click.option("--estimator", default=None, help="Registered estimator (default: the task's)."),
    click.option("--combiner", default="linear", show_default=True, help="Registered combiner."),
    click.option("--task-param", "task_params", multiple=True, metavar="NAME=VALUE"),
    click.option("--learner-param", "learner_params", multiple=True, metavar="NAME=VALUE"),
    click.option("--estimator-param", "estimator_params", multiple=True, metavar="NAME=VALUE"),
    click.option("--combiner-param", "combiner_params", multiple=True, metavar="NAME=VALUE"),
)


def component_options(f):
    """The learner/estimator/combiner choices and their NAME=VALUE parameters."""
    for option in reversed(_COMPONENT_OPTIONS):
        f = option(f)
    return f


def component_kwargs(
    learner: str, estimator: str | None, combiner: str, task_params: tuple[str, ...],
    learner_params: tuple[str, ...], estimator_params: tuple[str, ...],
    combiner_params: tuple[str, ...],
) -> dict[str, Any]:  # fmt: skip
    """The :func:`~infomotiv.experiments.run` arguments of :func:`component_options`."""
    return {
        "learner": learner, "estimator": estimator, "combiner": combiner,
        "task_params": _params(task_params, "--task-param"),
        "learner_params": _params(learner_params, "--learner-param"),
        "estimator_params": _params(estimator_params, "--estimator-param"),
        "combiner_params": _params(combiner_params, "--combiner-param"),
    }  # fmt: skip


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
    from ..registry import PluginLoadError, UnknownNameError
    from .run import run, run_id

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
