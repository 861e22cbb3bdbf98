"""Command-line interface: a thin click layer over the Python API, a module per
command (``estimate``, ``run``, ``sweep``, ``results``, ``plot``, ``render``,
``reproduce``, ``report``, ``plugins``) and one for the shared option parsing. The library
never imports this package.
"""

from __future__ import annotations

import click

from ._options import parse_param
from .estimate import EXAMPLE_TRACE, estimate_command, load_trace
from .plot import plot_command
from .plugins import plugins_command
from .render import render_command
from .report import report_command
from .reproduce import reproduce_command
from .results import results_command
from .run import run_command
from .sweep import sweep_command

__all__ = ["main", "load_trace", "parse_param", "EXAMPLE_TRACE"]


@click.group()
@click.version_option(package_name="infomotiv")
def main() -> None:
    """infomotiv: information-driven robot learning (Zahedi, Martius & Ay 2013)."""


for _command in (
    estimate_command, run_command, sweep_command, results_command, plot_command, render_command,
    reproduce_command, report_command, plugins_command,
):  # fmt: skip
    main.add_command(_command)


if __name__ == "__main__":  # pragma: no cover
    main()
