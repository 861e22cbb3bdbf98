"""``infomotiv results DIR``: the cell table of a results folder, with the
statistics (thin layer over :func:`infomotiv.experiments.results` and
:func:`~infomotiv.experiments.cells`).

``infomotiv results results/B --threshold 1000`` prints one line per grid cell;
``--json`` prints ``{"runs": [...], "cells": [...]}``; ``--csv FILE`` writes the
cell table (``--runs``: the run table) as CSV, atomically. Cells with fewer than
5 runs are named in one warning line on stderr (their CIs and p-values are
unreliable).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import click

__all__ = ["results_command", "load_tables", "stats_options"]


def stats_options(f: Any) -> Any:
    """The options that set how the statistics are computed (shared with plot)."""
    for option in reversed((
        click.option("--threshold", "thresholds", type=float, multiple=True,
                     help="R_ex threshold for batches-to-threshold (repeatable); "
                          "default the task's (cart-pole 1000, hexapod-rescue 5 and 20)."),
        click.option("--smooth", type=int, default=50, show_default=True,
                     help="Moving-mean window (batches) for batches-to-threshold."),
        click.option("--final-window", type=float, default=0.1, show_default=True,
                     help="Fraction of the last batches whose mean R_ex is r_ex_final."),
        click.option("--n-boot", type=int, default=2000, show_default=True,
                     help="Bootstrap resamples for the confidence intervals."),
        click.option("--boot-seed", type=int, default=0, show_default=True,
                     help="Seed of the bootstrap."),
    )):  # fmt: skip
        f = option(f)
    return f


def load_tables(
    directory: Path, thresholds: tuple[float, ...], smooth: int, final_window: float,
    n_boot: int, boot_seed: int,
) -> tuple[Any, Any, list[Any]]:  # fmt: skip
    """(runs, cells, records) of ``directory``; a damaged record is one line on stderr."""
    from ..experiments.results import tables

    if smooth < 1:
        raise click.BadParameter(f"must be >= 1, got {smooth}", param_hint="--smooth")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = tables(directory, final_window=final_window,
                         thresholds=list(thresholds) if thresholds else None,
                         smooth=smooth, n_boot=n_boot, seed=boot_seed)  # fmt: skip
        except (ValueError, OSError) as exc:
            raise click.ClickException(str(exc).splitlines()[0]) from None
    for w in caught:
        click.echo(f"warning: {w.message}", err=True)
    if len(out[0]) == 0:
        raise click.ClickException(f"no run records in {directory}")
    return out


@click.command("results")
@click.argument("directory", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--json", "as_json", is_flag=True,
              help='Print {"runs": [...], "cells": [...]} as JSON (NaN as null).')  # fmt: skip
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the table as CSV to this file (atomically).")  # fmt: skip
@click.option("--runs", "show_runs", is_flag=True, help="The run table instead of the cells.")
@stats_options
def results_command(
    directory, as_json, csv_path, show_runs, thresholds, smooth, final_window, n_boot, boot_seed
) -> None:  # fmt: skip
    """Print the table of DIRECTORY's grid cells: runs, final R_ex (mean over the
    last 10 % of the batches) with its 95 % bootstrap CI; per threshold the runs
    that reach it, the median batch to it and the log-rank p-value against
    gamma = 0 (runs that never reach it censored at their last batch); the
    Mann-Whitney U p-value (raw and Holm-adjusted) and Cliff's delta of each
    gamma > 0 cell's final R_ex against its gamma = 0 cell. Cells with fewer
    than 5 runs are named in a warning on stderr."""
    from .._io import write_text
    from ..experiments import provenance
    from ..experiments.results import cell_table, small_cells, sweep_axes, table_notes, to_json

    runs, cells, records = load_tables(
        directory, thresholds, smooth, final_window, n_boot, boot_seed
    )
    configs = {rec.run_id: rec.config for rec in records}
    for line in provenance.folder_warnings(directory, configs, sweep_axes(directory, records)):
        click.echo(f"warning: {line}", err=True)
    few = small_cells(cells)
    if few is not None:
        click.echo(f"warning: {few}", err=True)
    if csv_path is not None:
        table = _flat_runs(runs) if show_runs else _flat_cells(cells)
        write_text(csv_path, table.to_csv(index=False))
    if as_json:
        doc = to_json(runs, cells)
        prov = provenance.read_provenance(directory)
        for run in doc["runs"]:  # what wrote each record (None: written before it was kept)
            run["provenance"] = prov.get(run["run_id"])
        click.echo(json.dumps(doc, indent=1, allow_nan=False))
        return
    if show_runs:
        click.echo(_flat_runs(runs).to_string(index=False))
    elif len(cells) == 0:
        click.echo(f"{directory}: {len(runs)} runs, none complete yet")
    else:
        click.echo(cell_table(cells))
        click.echo(table_notes(cells, runs))
    if csv_path is not None:
        click.echo(f"wrote {csv_path}", err=True)


def _flat_cells(cells: Any) -> Any:
    """The cell table with one column per CI bound and threshold (for CSV)."""
    df = cells.copy()
    df.insert(df.columns.get_loc("ci95"), "ci95_lo", [c[0] for c in cells.ci95])
    df.insert(df.columns.get_loc("ci95"), "ci95_hi", [c[1] for c in cells.ci95])
    per_threshold = ["batches_to", "n_reached", "p_logrank", "p_logrank_holm"]
    for t in cells.attrs.get("thresholds", ()):
        for col in per_threshold:
            df[f"{col}_{t:g}"] = [b[t] for b in cells[col]]
    return _lists_joined(df.drop(columns=["ci95", "batches_to_ci95", *per_threshold]))


def _flat_runs(runs: Any) -> Any:
    """The run table with one ``batches_to_<t>`` column per threshold."""
    df = runs.copy()
    at = df.columns.get_loc("batches_to")
    for k, t in enumerate(runs.attrs.get("thresholds", ())):
        df.insert(at + 1 + k, f"batches_to_{t:g}", [b[t] for b in runs.batches_to])
    return _lists_joined(df.drop(columns=["batches_to"]))


def _lists_joined(df: Any) -> Any:
    """List values (a shared gamma = 0 run's IRFs) as "a,b" for CSV."""
    df = df.copy()
    for col in df.columns:
        if df[col].map(lambda v: isinstance(v, list)).any():
            df[col] = [",".join(map(str, v)) if isinstance(v, list) else v for v in df[col]]
    return df
