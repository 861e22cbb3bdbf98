"""``infomotiv run``: one learning run from the command line (thin layer over
:func:`infomotiv.experiments.run`).

``infomotiv run cartpole-swingup --irf pi --gamma 0.0125 --batches 2000 --seed 3
--out results/`` shows a progress bar and writes ``results/<run_id>.npz`` and
``.json`` atomically (a checkpoint every 60 s, or every ``--save-every`` batches, and at
the end).
"""

from __future__ import annotations

import math
import time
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
@click.option("--gamma", type=click.FloatRange(min=0.0), default=0.0, show_default=True,
              help="IRF weight gamma (>= 0).")  # fmt: skip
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
@click.option(
    "--save-every", type=click.IntRange(min=1), default=None,
    help="Checkpoint every N batches (default: every 60 s of the run).",
)  # fmt: skip
@click.option("--quiet", is_flag=True, help="No progress bar.")
def run_command(
    task: str,
    irf: str,
    gamma: float,
    batches: int,
    seed: int,
    out: Path,
    save_every: int | None,
    quiet: bool,
    **components: Any,
) -> None:
    """Learn TASK (e.g. cartpole-swingup) and write the per-batch record to --out."""
    from ..experiments.run import run, run_id
    from ..registry import PluginLoadError, UnknownNameError

    kwargs = component_kwargs(**components)
    before = _record_stamps(out)
    t0 = time.perf_counter()
    try:
        res = run(
            task=task, irf=None if irf == "none" else irf, gamma=gamma, batches=batches,
            seed=seed, out=out, save_every=save_every, progress=not quiet, **kwargs,
        )  # fmt: skip
    except UnknownNameError as exc:
        raise click.ClickException(str(exc)) from None
    except (ValueError, TypeError, PluginLoadError, OSError) as exc:
        raise click.ClickException(str(exc).splitlines()[0]) from None
    spent = time.perf_counter() - t0
    name = run_id(res.config)
    stamp = before.get(name)
    if stamp is not None and stamp == _record_stamps(out).get(name):
        how = (f"loaded from an earlier record (not rerun; it took {res.wall_time:.1f} s "
               f"of run time then)")  # fmt: skip
    elif stamp is not None:
        how = (f"continued from a checkpoint: {spent:.1f} s now, {res.wall_time:.1f} s of "
               f"run time in all")  # fmt: skip
    else:
        how = f"ran in {res.wall_time:.1f} s"
    click.echo(f"{out / name}.npz: {len(res.r_ex)} batches, {how}")
    click.echo(summary(res))


def _record_stamps(out: Path) -> dict[str, int]:
    """run_id -> modification time (ns) of its .json record in ``out``."""
    if not out.is_dir():
        return {}
    return {p.stem: p.stat().st_mtime_ns for p in out.glob("*.json")}


def summary(res: Any) -> str:
    """What the run's R_ex amounts to: last 10 % mean and best, against the
    task's scale (``reward_scale``) and its thresholds."""
    from .. import tasks
    from ..experiments.results import first_reach

    tail = res.r_ex[-max(1, len(res.r_ex) // 10) :].mean()
    cfg = res.config
    try:
        task = tasks.get(cfg["task"], **(cfg.get("task_params") or {}))
    except Exception:  # a task that cannot be rebuilt here: say nothing about its scale
        return f"R_ex: mean over the last 10 % of batches {tail:.1f}, best {res.best_r_ex:.1f}"
    scale = float(task.reward_scale)
    text = (f"R_ex: mean over the last 10 % of batches {tail:.4g}, best episode "
            f"{res.best_r_ex:.4g}; task scale (reward_scale) {scale:g}")  # fmt: skip
    parts = []
    for t in getattr(task, "thresholds", ()):
        n = first_reach(res.r_ex, t, 50)
        parts.append(f"threshold {t:g} " + (f"reached at batch {n:.0f}" if n < math.inf
                                               else "not reached"))  # fmt: skip
    if parts:
        text += "; " + ", ".join(parts) + " (50-batch moving mean of R_ex)"
    n_bad = len(res.unstable_episodes)
    if n_bad:
        text += (f"; {n_bad} episode{'s' if n_bad > 1 else ''} with a failed simulation, "
                 f"counted as failed (R_ex = {task.failure_r_ex:g})")  # fmt: skip
    return text
