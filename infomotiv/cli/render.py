"""``infomotiv render TASK --out picture.png``: a picture or GIF of a task
(thin layer over :func:`infomotiv.tasks.render.render_task`)."""

from __future__ import annotations

import click
import numpy as np

from ..tasks.render import render_task
from ._options import parse_param

__all__ = ["render_command"]

#: largest picture side, and largest GIF frame (a GIF holds about 100 frames)
MAX_SIDE = 4096
MAX_GIF_PIXELS = 1920 * 1080


@click.command("render")
@click.argument("name")
@click.option(
    "--out",
    "-o",
    required=True,
    type=click.Path(dir_okay=False),
    help=".png picture or .gif video.",
)
@click.option("--wall-height", type=float, help="Trap wall height in m (hexapod-rescue).")
@click.option(
    "--theta",
    "theta_file",
    type=click.Path(exists=True, dir_okay=False),
    help="Controller parameters (.npy, or text readable by numpy.loadtxt): show its episode.",
)
@click.option("--width", type=int, default=640, show_default=True)
@click.option("--height", type=int, default=480, show_default=True)
@click.option(
    "--backend",
    type=click.Choice(["auto", "mujoco", "schematic"]),
    default="auto",
    show_default=True,
    help="auto: offscreen MuJoCo, else a schematic drawing.",
)
@click.option("--param", "params", multiple=True, metavar="NAME=VALUE", help="Task parameter.")
def render_command(
    name: str,
    out: str,
    wall_height: float | None,
    theta_file: str | None,
    width: int,
    height: int,
    backend: str,
    params: tuple[str, ...],
) -> None:
    """Render task NAME (e.g. hexapod-rescue) to a PNG picture or a GIF video."""
    if not (16 <= width <= MAX_SIDE and 16 <= height <= MAX_SIDE):
        raise click.ClickException(
            f"--width/--height must be 16 to {MAX_SIDE} pixels, got {width} x {height}"
        )
    if str(out).lower().endswith(".gif") and width * height > MAX_GIF_PIXELS:
        raise click.ClickException(
            f"--width x --height of a GIF must be at most {MAX_GIF_PIXELS} pixels per frame "
            f"(1920 x 1080; it holds about 100 frames), got {width} x {height}"
        )
    try:
        kw = dict(parse_param(p) for p in params)
    except click.BadParameter as exc:
        raise click.ClickException(exc.format_message()) from None
    if wall_height is not None:
        kw["wall_height"] = wall_height
    try:
        theta = None
        if theta_file is not None:
            theta = np.load(theta_file) if theta_file.endswith(".npy") else np.loadtxt(theta_file)
        res = render_task(name, out, theta=theta, width=width, height=height, backend=backend, **kw)
    except (ValueError, TypeError, KeyError, RuntimeError, OSError, MemoryError) as exc:
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise click.ClickException(text) from None
    click.echo(f"wrote {res['out']} ({res['method']})")
    if res["method"] == "schematic":
        click.echo(f"OpenGL rendering unavailable, drew a schematic instead: {res['reason']}")
