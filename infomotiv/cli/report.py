"""``infomotiv report DIR... --out report.md``: the paper report of results
folders (thin layer over :func:`infomotiv.experiments.report.write_report`).

Per folder: status, the paper's statements tested, IRF alignment, cell table and
figure; ``--html`` writes one self-contained HTML file with the figures
embedded; ``--readings FILE`` adds the hand-written parts (titles, commands,
readings); ``--under RUNS`` takes each folder the readings name from RUNS.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import click

__all__ = ["report_command"]


@click.command("report")
@click.argument("directories", nargs=-1,
                type=click.Path(exists=True, file_okay=False, path_type=Path))  # fmt: skip
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="The page; default report.md (report.html with --html).")  # fmt: skip
@click.option("--html", "as_html", is_flag=True,
              help="One self-contained HTML file, the figures embedded as base64 PNG.")  # fmt: skip
@click.option("--readings", type=click.Path(exists=True, dir_okay=False, path_type=Path),
              default=None,
              help="TOML of the hand-written parts: page head, notes, summary, and per folder "
                   "name its title, command, planned seeds and reading.")  # fmt: skip
@click.option(
    "--under",
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    default=None,
    help="Also report every folder the readings name (folders and compare) that exists "
    "under this one.",
)
@click.option("--img", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder of the Markdown report's PNGs; default img/ beside --out.")  # fmt: skip
@click.option(
    "--statements", "statement_files", multiple=True,
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="A statements TOML (the format of infomotiv/experiments/paper/statements/) tested "
         "besides the shipped ones (repeatable).",
)  # fmt: skip
@click.option("--smooth", type=int, default=100, show_default=True,
              help="Moving-mean window (batches) of the learning-curve figures.")  # fmt: skip
def report_command(
    directories, out, as_html, readings, under, img, statement_files, smooth
) -> None:  # fmt: skip
    """Write the report of the results folders DIRECTORIES: per folder its status
    (runs, whole seeds, batches), the paper's statements tested on it (rank test
    of the typical run and permutation test of the means, Holm-adjusted; for
    hexapod locomotion the difference to gamma = 0 with its 95 % CI; for
    self-rescue the batches to R_ex = 5), whether the IRF rewards what the task
    rewards, the cell table and the learning-curve figure."""
    from ..experiments.report import ReportError, load_readings, write_report
    from ..experiments.statements import StatementError, load_statements, statement_sets

    if smooth < 1:
        raise click.BadParameter(f"must be >= 1, got {smooth}", param_hint="--smooth")
    if as_html and img is not None:
        raise click.BadParameter("the HTML report embeds its figures", param_hint="--img")
    try:
        read = load_readings(readings) if readings is not None else None
        sets = statement_sets() + [load_statements(p) for p in statement_files]
    except (ReportError, StatementError) as exc:
        raise click.ClickException(str(exc)) from None
    folders = list(directories)
    if under is not None:
        if read is None:
            raise click.BadParameter("needs --readings (the folder names)", param_hint="--under")
        named = {p.name for p in folders}
        wanted = list(read.folders) + [n for c in read.compare for n in c.folders]
        folders += [under / n for n in dict.fromkeys(wanted)
                    if (under / n).is_dir() and n not in named]  # fmt: skip
    if not folders and read is None:
        raise click.UsageError("give at least one results folder")
    out = out if out is not None else Path("report.html" if as_html else "report.md")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            write_report(folders, out, html_page=as_html, readings=read, img=img, smooth=smooth,
                         statements=sets)  # fmt: skip
        except (ReportError, ValueError, OSError) as exc:
            raise click.ClickException(str(exc).splitlines()[0]) from None
    seen = set()
    for w in caught:
        msg = str(w.message)
        if msg not in seen and not issubclass(w.category, (DeprecationWarning, FutureWarning)):
            seen.add(msg)
            click.echo(f"warning: {msg}", err=True)
    click.echo(f"wrote {out}")
