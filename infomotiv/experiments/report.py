"""The paper report: results folders as one Markdown (or self-contained HTML) page.

For each folder: its status (complete runs, whole seeds, batches, summed run
time), the paper's statements tested on it (:mod:`.statements`, matched by the
runs' task), whether the IRF rewards what the task rewards
(:mod:`.alignment`), the cell table (:func:`~.results.cell_table`) and the
learning-curve figure (:func:`~.plot.plot_sweep`); above them an at-a-glance
table over the folders. Every number comes from the records. What is not
computed (the title and command of each experiment, a hand-written reading, a
summary) comes from a readings file (:func:`load_readings`)::

    head = "# My reproduction"          # replaces the default page head
    notes = "..."                       # a paragraph after the status table
    summary = "**In short.** ..."       # after the at-a-glance table

    [[compare]]                         # one sweep in folders that differ in a setting
    title = "Sensitivity to the physics: h = 0, source against fine physics"
    folders = ["hexapod-rescue-h0", "hexapod-rescue-h0-fine"]
    batches = 600                       # every run cut to its first 600 batches
    seeds = 10                          # at most the 10 lowest seeds shared by all
    written_at = 10                     # shared seeds the reading was written at
    reading = "..."

    [folders.cartpole-B-wrapped]        # a folder, by its name
    title = "Cart-pole swing-up, controller B, wrapped angle input"
    command = "infomotiv sweep paper:cartpole-B --out results/cartpole-B-wrapped"
    seeds = 100                         # the planned seeds ("of N runs")
    written_at = 100                    # whole seeds the reading was written at
    reading = "At the paper's full scale ..."

A folder the readings name but the report is not given (or that does not
exist) is a "not run yet" row of the status table; ``status_only = true``
gives a folder a status row and nothing else. A ``[[compare]]`` entry is a
section after the folders' (:mod:`.compare`): the statements' verdicts and the
cell tables of each folder, every run cut to the same batches and seeds.

>>> from infomotiv.experiments import report
>>> text = report.report(["results/B"], out="report.md")       # doctest: +SKIP
"""

from __future__ import annotations

import base64
import html
import math
import os
import re
import sys
import tempfile
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .._io import write_text
from . import alignment as _alignment
from . import compare as _compare
from . import statements as _statements
from .results import Record, cell_table, table_notes, tables

__all__ = ["Readings", "FolderReading", "CompareReading", "ReportError", "load_readings",
           "read_readings", "compare_section", "report", "write_report", "markdown_to_html",
           "paper_sweep", "statements_sections", "cells_section"]  # fmt: skip


class ReportError(ValueError):
    """A report that cannot be written (bad readings file, no folders)."""


@dataclass(frozen=True)
class FolderReading:
    """What the readings file says of one folder (nothing of it is computed)."""

    title: str | None = None
    command: str | None = None
    scale: str | None = None
    runs: int | None = None
    seeds: int | None = None
    note: str = ""
    reading: str = ""
    written_at: int | None = None
    status_only: bool = False


@dataclass(frozen=True)
class CompareReading:
    """A ``[[compare]]`` entry of a readings file (module docstring)."""

    title: str
    folders: tuple[str, ...]
    batches: int | None = None
    seeds: int | None = None
    reading: str = ""
    written_at: int | None = None


@dataclass(frozen=True)
class Readings:
    """A readings file: the page's hand-written parts (module docstring)."""

    head: str | None = None
    notes: str = ""
    summary: str = ""
    folders: Mapping[str, FolderReading] = field(default_factory=dict)
    compare: tuple[CompareReading, ...] = ()


_FOLDER_KEYS = {"title": str, "command": str, "scale": str, "runs": int, "seeds": int,
                "note": str, "reading": str, "written_at": int, "status_only": bool}  # fmt: skip
_COMPARE_KEYS = {"title": str, "folders": list, "batches": int, "seeds": int, "reading": str,
                 "written_at": int}  # fmt: skip


def _compare_reading(entry: Any, where: str) -> CompareReading:
    if not isinstance(entry, dict):
        raise ReportError(f"{where} must be a table")
    for key, value in entry.items():
        want = _COMPARE_KEYS.get(key)
        if want is None:
            raise ReportError(f"{where}: unknown key {key!r}; known: {sorted(_COMPARE_KEYS)}")
        if not isinstance(value, want) or (want is int and isinstance(value, bool)):
            raise ReportError(f"{where}.{key} must be {want.__name__}, got {value!r}")
    for key in ("title", "folders"):
        if key not in entry:
            raise ReportError(f"{where}: {key} is required")
    names = entry["folders"]
    if len(names) < 2 or not all(isinstance(n, str) for n in names) or len(set(names)) < len(names):
        raise ReportError(f"{where}.folders must name at least two different folders, "
                          f"got {names!r}")  # fmt: skip
    for key in ("batches", "seeds"):
        if key in entry and entry[key] < 1:
            raise ReportError(f"{where}.{key} must be >= 1, got {entry[key]}")
    return CompareReading(**{**entry, "folders": tuple(names)})


def read_readings(text: str, source: str = "<string>") -> Readings:
    """Parse a readings file's TOML text (module docstring)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ReportError(f"{source}: not valid TOML: {exc}") from None
    unknown = sorted(set(doc) - {"head", "notes", "summary", "folders", "compare"})
    if unknown:
        raise ReportError(f"{source}: unknown key(s) {unknown}; known: "
                          "['compare', 'folders', 'head', 'notes', 'summary']")  # fmt: skip
    for key in ("head", "notes", "summary"):
        if key in doc and not isinstance(doc[key], str):
            raise ReportError(f"{source}: {key} must be a string, got {doc[key]!r}")
    folders = {}
    for name, entry in doc.get("folders", {}).items():
        if not isinstance(entry, dict):
            raise ReportError(f"{source}: folders.{name} must be a table")
        for key, value in entry.items():
            want = _FOLDER_KEYS.get(key)
            if want is None:
                raise ReportError(f"{source}: folders.{name}: unknown key {key!r}; known: "
                                  f"{sorted(_FOLDER_KEYS)}")  # fmt: skip
            if not isinstance(value, want) or (want is int and isinstance(value, bool)):
                raise ReportError(f"{source}: folders.{name}.{key} must be "
                                  f"{want.__name__}, got {value!r}")  # fmt: skip
        folders[name] = FolderReading(**entry)
    entries = doc.get("compare", [])
    if not isinstance(entries, list):
        raise ReportError(f"{source}: compare must be an array of tables ([[compare]])")
    compare = tuple(_compare_reading(e, f"{source}: compare[{i}]") for i, e in enumerate(entries))
    return Readings(head=doc.get("head"), notes=doc.get("notes", ""),
                    summary=doc.get("summary", ""), folders=folders,
                    compare=compare)  # fmt: skip


def load_readings(path: str | Path) -> Readings:
    """Read a readings file (module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise ReportError(f"no readings file {path}")
    return read_readings(path.read_text(encoding="utf-8"), str(path))


# -- the matching paper sweep -----------------------------------------------------


def paper_sweep(records: Sequence[Record]) -> tuple[str, Any] | None:
    """(name, SweepSpec) of the shipped paper sweep the runs belong to: the same task
    and every task parameter the sweep fixes; None if none matches."""
    from . import sweepfile

    tasks = {r.config.get("task") for r in records}
    if len(tasks) != 1:
        return None
    shared = _statements._params(records)
    best = None
    for name in sweepfile.paper_names():
        spec = sweepfile.load(name)
        if spec.fixed.get("task") not in tasks:
            continue
        tp = spec.fixed.get("task_params", {}) or {}
        if all(k in shared and _statements._same(shared[k], v) for k, v in tp.items()):
            if best is None or len(tp) > best[0]:
                best = (len(tp), name, spec)
    return None if best is None else (best[1], best[2])


def _named_sweep(command: str | None) -> tuple[str, Any] | None:
    """The paper sweep a command names (``paper:NAME``), if it is a shipped one."""
    from . import sweepfile

    m = re.search(r"paper:[\w.-]+", command or "")
    if m is None or m.group(0) not in sweepfile.paper_names():
        return None
    return m.group(0), sweepfile.load(m.group(0))


def _planned_runs(spec: Any, seeds: int | None) -> tuple[int, int, int | None]:
    """(runs, seeds, batches) of the sweep at ``seeds`` seeds (its own if None),
    with the gamma = 0 runs shared by the IRFs as a sweep computes them."""
    from .sweep import share_gamma0

    if seeds is not None:
        spec = spec.override(seed=list(range(seeds)))
    n_seeds = len(spec.axes.get("seed", [spec.fixed.get("seed", 0)]))
    return len(share_gamma0(spec.configs())), n_seeds, spec.fixed.get("batches")


# -- one folder -------------------------------------------------------------------


@dataclass
class _Folder:
    path: Path
    name: str
    reading: FolderReading
    records: list[Record]
    sweep: tuple[str, Any] | None
    title: str
    command: str
    status: str = ""
    whole: int = 0
    glance: str | None = None
    section: str | None = None


def _title_and_command(path: Path, reading: FolderReading, records, sweep) -> tuple[str, str]:
    title = reading.title
    if title is None:
        title = sweep[1].description.split(":")[0] if sweep and sweep[1].description else path.name
    command = reading.command
    if command is None:
        if sweep is None:
            command = "-"
        else:
            extra = {k: v for k, v in _statements._params(records).items()
                     if k not in (sweep[1].fixed.get("task_params") or {})}  # fmt: skip
            flags = "".join(f" --task-param {k}={v}" for k, v in extra.items())
            command = f"infomotiv sweep {sweep[0]}{flags} --out {path}"
    return title, command


def _status(f: _Folder) -> None:
    """The status cells (run so far | time) and the whole seeds: those with as many runs
    as the readings plan per seed (runs / seeds), else as the most any seed has."""
    records = [r for r in f.records if r.complete]
    planned = None
    if f.reading.runs is not None:
        planned = (f.reading.runs, f.reading.seeds)
    elif f.sweep is not None:
        runs, seeds, _ = _planned_runs(f.sweep[1], f.reading.seeds)
        planned = (runs, seeds)
    per_seed = Counter(r.config.get("seed") for r in records)
    if f.reading.runs is not None and f.reading.seeds:
        per_cell = f.reading.runs // f.reading.seeds
    else:  # the folder's own grid: a whole seed has a run in every cell it has
        per_cell = max(per_seed.values(), default=0)
    whole = sorted(s for s, n in per_seed.items() if n == per_cell and s is not None)
    batches = sorted({r.batches_done for r in records})
    hours = sum(r.wall_time for r in records) / 3600
    cpu = [r.cpu_time for r in records if r.cpu_time is not None]
    of = f" of {planned[0]}" if planned is not None else ""
    text = f"{len(records)}{of} runs, {len(whole)} whole seed{'' if len(whole) == 1 else 's'}"
    if whole and whole == list(range(len(whole))):
        text += " (0)" if len(whole) == 1 else f" (0-{whole[-1]})"
    text += f", {'/'.join(map(str, batches))} batches"
    if planned is not None and len(records) == planned[0]:
        text = "**complete**: " + text
    if f.reading.note:
        text += f" {f.reading.note}"
    time_text = f"{hours:.1f} h summed run wall time"
    if cpu:
        time_text += f"; {sum(cpu) / 3600:.1f} CPU-h ({len(cpu)} of {len(records)} runs kept it)"
    f.status = f"{text} | {time_text}"
    f.whole = len(whole)


def _scale(reading: FolderReading, sweep: tuple[str, Any] | None) -> str:
    if reading.scale is not None:
        return reading.scale
    if sweep is None:
        return "-"
    runs, seeds, batches = _planned_runs(sweep[1], reading.seeds)
    return f"{seeds} seeds x {batches} batches, {runs} runs"


def _num(x: float, big: bool = True) -> str:
    """A value of R_ex: whole numbers where the folder's are large (cart-pole),
    three significant digits where they are small (metres, hexapod)."""
    if x is None or not math.isfinite(x):
        return "-"
    return f"{x:.0f}" if big else f"{x:.3g}"


def _glance(f: _Folder, cells_df: Any, aligned: list[dict]) -> str:
    c = cells_df
    ref = c[c["gamma"] == 0]
    if len(ref) == 0:
        return f"| {f.title} | - | no gamma = 0 cell | - | - | - |"
    ref = ref.iloc[0]
    ts = c.attrs.get("thresholds", ())
    reached = (f"{ref['n_reached'][ts[0]]} of {ref['n_runs']} reach {ts[0]:g}" if ts
               else "no threshold")  # fmt: skip
    on = c[c["gamma"] > 0]
    big = bool((c["r_ex_final_mean"].abs() >= 100).any())
    means = []
    for irf in ("pi", "entropy"):
        m = on[on["irf"] == irf]["r_ex_final_mean"]
        means.append(f"{_num(m.min(), big)}-{_num(m.max(), big)}" if len(m) else "-")
    rho = {r["irf"]: r["rho"] for r in aligned}
    rhos = " / ".join(f"{rho[i]:+.2f}" if i in rho and not math.isnan(rho[i]) else "-"
                      for i in ("pi", "entropy"))  # fmt: skip
    sig = on["p_holm"] < 0.05
    lower = int((sig & (on["effect_size"] < 0)).sum())
    higher = int((sig & (on["effect_size"] > 0)).sum())
    n = sorted(set(c["n_runs"]))
    per_cell = f"{n[0]}" if len(n) == 1 else f"{n[0]}-{n[-1]}"
    return (
        f"| {f.title} | {per_cell} | {_num(ref['r_ex_final_mean'], big)} "
        f"({_num(ref['r_ex_final_median'], big)}), {reached} | {rhos} | "
        f"{means[0]} / {means[1]} | {lower} / {higher} / {len(on) - lower - higher} "
        f"(of {len(on)}) |"
    )


def _figure(folder: Path, png: Path, smooth: int, kind: str = "curves") -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from .plot import plot_sweep

    fig = plot_sweep(folder, out=png, smooth=smooth, kind=kind)
    plt.close(fig)


def _rel(path: Path, base: Path) -> str:
    return Path(os.path.relpath(path, base)).as_posix()


def statements_sections(
    records: Sequence[Record], cells_df: Any, *, where: str = "",
    sets: Sequence[_statements.StatementSet] | None = None,
) -> tuple[list[str], list[dict], bool]:  # fmt: skip
    """The Markdown sections of the paper's statements that apply to ``records``
    (with ``cells_df``, their folder's :func:`~.results.cells`) and of the IRF
    alignment; the alignment rows; whether a batches-to-threshold statement was
    tested (then the thresholds figure belongs beside them)."""
    sets = list(sets) if sets is not None else _statements.statement_sets()
    done = [r for r in records if r.complete]
    parts: list[str] = []
    aligned: list[dict] = []
    smooth = cells_df.attrs.get("smooth", 50)
    analyses = [a for a in (_statements.analyse(s, done, cells_df=cells_df, smooth=smooth,
                                                where=where) for s in sets)
                if a is not None]  # fmt: skip
    want_thresholds = False
    for a in analyses:
        said = a.sset.said_of.replace(" ", "-")
        heading, applied = "The paper's statements, tested", ""
        if a.applied_to is not None:
            heading = f"The paper's {said} statements, tested on {a.applied_to}"
            applied = (f" Here they are applied to {a.applied_to}: whether the finding "
                       f"carries over. {a.sset.applied}").rstrip()  # fmt: skip
        body = [f"### {heading}", "", f"{a.sset.intro}{applied}", "",
                _statements.verdict_table(a), "", a.scale]  # fmt: skip
        for title, table in a.tables:
            body += ["", f"**{title}**", "", table]
        parts.append("\n".join(body))
        want_thresholds |= any(v["kind"] == "batches_to" for v in a.verdicts)
        al = a.sset.alignment
        if al is not None and not aligned:
            aligned = _alignment.alignment(done, threshold=al.get("threshold"),
                                           low=al.get("low"))  # fmt: skip
            if aligned:
                parts.append("### Does the IRF reward what the task rewards?\n\n"
                             f"{al.get('intro', '')}\n\n{_alignment.table(aligned)}")  # fmt: skip
    return parts, aligned, want_thresholds


def cells_section(
    folder: str | Path, png: str | Path, *, out_dir: str | Path = ".", smooth: int = 100,
    thresholds_png: str | Path | None = None, tables_: tuple | None = None,
) -> str:  # fmt: skip
    """The cell table and figure of ``folder`` as Markdown: the learning curves
    drawn to ``png`` (and the batches-to-threshold figure to ``thresholds_png``
    if given and the task has thresholds), linked relative to ``out_dir``."""
    folder, png = Path(folder), Path(png)
    runs_df, cells_df, records = tables_ if tables_ is not None else tables(folder)
    done = [r for r in records if r.complete]
    _figure(folder, png, smooth)
    n = sorted(set(cells_df["n_runs"]))
    seeds = f"{n[0]}" if len(n) == 1 else f"{n[0]}-{n[-1]}"
    batches = sorted({r.batches_done for r in done})
    fig = [f"{len(done)} complete runs in `{folder}` ({len(runs_df) - len(done)} incomplete "
           f"left out): {seeds} seeds per cell, {'/'.join(map(str, batches))} batches per run.",
           "", cell_table(cells_df, markdown=True), "",
           table_notes(cells_df).replace("\n", " "), "",
           f"![learning curves]({_rel(png, Path(out_dir))})"]  # fmt: skip
    if thresholds_png is not None and cells_df.attrs.get("thresholds"):
        tpng = Path(thresholds_png)
        _figure(folder, tpng, cells_df.attrs.get("smooth", 50), kind="thresholds")
        fig += ["", f"![batches to threshold]({_rel(tpng, Path(out_dir))})"]
    return "\n".join(fig) + "\n"


def _section(f: _Folder, out_dir: Path, img: Path, smooth: int,
             sets: Sequence[_statements.StatementSet]) -> tuple[str, str]:  # fmt: skip
    """(at-a-glance row, the folder's section)."""
    got = tables(f.path)
    cells_df = got[1]
    parts, aligned, want_thresholds = statements_sections(got[2], cells_df, where=str(f.path),
                                                          sets=sets)  # fmt: skip
    stem = f.name.replace("-", "_")
    tpng = img / f"{stem}_thresholds.png" if want_thresholds else None
    table = cells_section(f.path, img / f"{stem}_full.png", out_dir=out_dir, smooth=smooth,
                          thresholds_png=tpng, tables_=got)  # fmt: skip
    parts.append("### Cell table and figure\n\n" + table)
    reading = ""
    if f.reading.reading:
        at = f.reading.written_at
        if at is None:
            stale = ""
        elif at != f.whole:
            stale = (f" *(written at {at} whole seeds; the tables below now hold {f.whole}: "
                     "check it against them)*")  # fmt: skip
        else:
            stale = f" *(written at {f.whole} whole seed{'' if f.whole == 1 else 's'})*"
        reading = f"**Reading.**{stale} {f.reading.reading.strip()}\n\n"
    section = (f"## {f.title}\n\nFolder `{f.path}`; command `{f.command}` (a folder written "
               f"seed-major holds whole seeds while it grows).\n\n{reading}"
               + "\n\n".join(parts))  # fmt: skip
    return _glance(f, cells_df, aligned), section


def _setting(values: Mapping[str, Any]) -> str:
    return ", ".join(f"{k.rpartition('.')[2]} {'the default' if v is None else repr(v)}"
                     for k, v in values.items()) or "-"  # fmt: skip


def compare_section(
    reading: CompareReading, loaded: Mapping[str, list[Record]], *,
    sets: Sequence[_statements.StatementSet] | None = None, smooth: int = 50,
) -> str:  # fmt: skip
    """The Markdown section of one ``[[compare]]`` entry: ``loaded`` maps the
    folder names given to the report to their records (:mod:`.compare`)."""
    from .results import _cells_frame, _thresholds, sweep_axes

    sets = list(sets) if sets is not None else _statements.statement_sets()
    head = f"## {reading.title}\n\n"
    missing = [n for n in reading.folders if not any(r.complete for r in loaded.get(n, []))]
    if missing:
        return head + f"Not yet comparable: no complete run in {missing}.\n"
    try:
        c = _compare.comparison({n: loaded[n] for n in reading.folders}, reading.batches,
                                reading.seeds)  # fmt: skip
    except _compare.ComparisonError as exc:
        return head + f"Not yet comparable: {exc}.\n"
    seeds = f"{c.seeds[0]}-{c.seeds[-1]}" if len(c.seeds) > 1 else f"{c.seeds[0]}"
    lines = [f"Every run cut to its first {c.batches} batches; the seeds whose runs reach "
             f"that in every shared cell of every folder: **{len(c.seeds)}** (seeds {seeds}). "
             "The folders, and the setting in which they differ:", "",
             "| folder | setting | runs compared | runs left out |",
             "|---|---|---:|---:|"]  # fmt: skip
    for n in reading.folders:
        lines.append(f"| `{n}` | {_setting(c.differing[n])} | {len(c.records[n])} "
                     f"| {c.left_out[n]} |")  # fmt: skip
    if reading.reading:
        at = reading.written_at
        seeds = "seed" if at == 1 else "seeds"
        stale = ("" if at is None else f" *(written at {at} {seeds})*" if at == len(c.seeds)
                 else f" *(written at {at} {seeds}; the tables below now hold {len(c.seeds)}: "
                 "check it against them)*")  # fmt: skip
        lines += ["", f"**Reading.**{stale} {reading.reading.strip()}"]
    verdicts: dict[str, dict[str, list]] = {}
    texts: dict[str, str] = {}
    per_folder = []
    for n in reading.folders:
        recs = c.records[n]
        axes = [a for a in sweep_axes(n, recs) if a not in c.differing[n]]
        ts = _thresholds(recs, None)
        cells_df = _cells_frame(recs, axes, 0.1, ts, smooth, 2000, 0)
        body = [f"### `{n}` ({_setting(c.differing[n])})", ""]
        for sset in sets:
            a = _statements.analyse(sset, recs, cells_df=cells_df, smooth=smooth)
            if a is None:
                continue
            for v in a.verdicts:
                verdicts.setdefault(v["id"], {})[n] = [col[1] for col in v["columns"]]
                texts[v["id"]] = v["text"]
            for title, table in a.tables:
                body += [f"**{title}**", "", table, ""]
        body += [cell_table(cells_df, markdown=True), "",
                 table_notes(cells_df).replace("\n", " ")]  # fmt: skip
        per_folder.append("\n".join(body))
    if verdicts:
        cols = " | ".join(f"`{n}`" for n in reading.folders)
        lines += ["", "The paper's statements on each folder's cut runs (two verdicts each: "
                  "the typical run, then the second test of the statement's kind), and "
                  "whether they agree:", "",
                  f"| the paper's statement | {cols} | the same? |",
                  "|---|" + "---|" * len(reading.folders) + "---|"]  # fmt: skip
        for sid, per in verdicts.items():
            got = [per.get(n) for n in reading.folders]
            cells_ = " | ".join(" / ".join(v) if v else "-" for v in got)
            same = "yes" if all(v == got[0] for v in got) and got[0] else "no"
            lines.append(f"| {texts[sid]} | {cells_} | {same} |")
    return head + "\n".join(lines) + "\n\n" + "\n\n".join(per_folder) + "\n"


DEFAULT_HEAD = """\
# Results report

Written by `infomotiv report` from the results folders below: every number on
it comes from their records. For each folder: its status, the paper's
statements tested on it (`infomotiv/experiments/paper/statements/`), whether
the IRF rewards what the task rewards, the cell table and the figure.
"""

STATUS_HEAD = """\
## Status

| experiment | command | paper's scale | run so far | time |
|---|---|---|---|---|
"""

GLANCE_HEAD = """\
## At a glance

Final R_ex (mean over the last 10 % of a run's batches) per cell; "typical
run" counts the gamma > 0 cells whose final R_ex differs from gamma = 0 by the
two-sided Mann-Whitney U with p_Holm < 0.05 (Holm over the folder's gamma > 0
cells; the statement tests below use their own windows and families). Runs
reaching t: the 50-batch moving mean of R_ex reaches the task's first
threshold (cart-pole 1000: swung up and balanced; self-rescue 5 m). Spearman
rho: over the gamma = 0 runs, which learn from R_ex alone and only log R_in
(see "Does the IRF reward what the task rewards?").

| experiment | runs per cell | gamma = 0: final R_ex mean (median), runs reaching t | gamma = 0: Spearman rho of final R_ex and R_in, PI / entropy | gamma > 0 cells: final R_ex means, PI / entropy | typical run with the IRF: lower / higher / no difference |
|---|---|---|---|---|---|
"""  # noqa: E501


def report(
    folders: Iterable[str | Path], *, out: str | Path = "report.md",
    readings: Readings | str | Path | None = None, img: str | Path | None = None,
    smooth: int = 100, statements: Sequence[_statements.StatementSet] | None = None,
) -> str:  # fmt: skip
    """The report of ``folders`` as Markdown (read-only on them).

    Parameters
    ----------
    folders : results folders; a folder with no complete run is a status row.
    out : where the page will be written (figure links are relative to it).
    readings : a :class:`Readings` or a readings file (module docstring).
    img : folder of the PNGs (default ``img`` beside ``out``).
    smooth : moving-mean window (batches) of the learning-curve figures.
    statements : the statement sets to test (default the shipped ones).
    """
    if isinstance(readings, (str, Path)):
        readings = load_readings(readings)
    readings = readings or Readings()
    sets = list(statements) if statements is not None else _statements.statement_sets()
    out = Path(out)
    out_dir = out.parent
    img = Path(img) if img is not None else out_dir / "img"
    given = [Path(p) for p in folders]
    for p in given:
        if not p.is_dir():
            raise ReportError(f"no results folder {p}")
    names = [p.name for p in given]
    repeated = sorted(n for n, k in Counter(names).items() if k > 1)
    if repeated:
        raise ReportError(f"folders with the same name {repeated}: their figures would collide")
    order = list(readings.folders) + [n for n in names if n not in readings.folders]
    by_name = dict(zip(names, given, strict=True))
    rows, glance, sections = [], [], []
    loaded: dict[str, list[Record]] = {}
    for name in order:
        reading = readings.folders.get(name, FolderReading())
        path = by_name.get(name)
        records = []
        if path is not None:
            from .results import load_records

            records = load_records(path)
            loaded[name] = records
        done = [r for r in records if r.complete]
        sweep = paper_sweep(done) if done else _named_sweep(reading.command)
        title, command = _title_and_command(path or Path(name), reading, done, sweep)
        scale = _scale(reading, sweep)
        if not done:
            status = f"none complete yet ({len(records)} in progress)" if records else "not run yet"
            rows.append(f"| {title} | `{command}` | {scale} | {status} | - |")
            continue
        f = _Folder(path=path, name=name, reading=reading, records=records, sweep=sweep,
                    title=title, command=command)  # fmt: skip
        _status(f)
        rows.append(f"| {title} | `{command}` | {scale} | {f.status} |")
        if reading.status_only or f.whole == 0:
            continue
        row, section = _section(f, out_dir, img, smooth, sets)
        glance.append(row)
        sections.append(section)
    if not rows:
        raise ReportError("nothing to report: give results folders (or a readings file)")
    head = readings.head if readings.head is not None else DEFAULT_HEAD
    page = head.rstrip("\n") + "\n\n" + STATUS_HEAD + "\n".join(rows) + "\n"
    if readings.notes:
        page += "\n" + readings.notes.strip() + "\n"
    if glance:
        page += "\n" + GLANCE_HEAD + "\n".join(glance) + "\n"
        if readings.summary:
            page += "\n" + readings.summary.strip() + "\n"
    for comp in readings.compare:
        for n in comp.folders:
            if n not in loaded and n in by_name:
                from .results import load_records

                loaded[n] = load_records(by_name[n])
        sections.append(compare_section(comp, loaded, sets=sets))
    if sections:
        page += "\n" + "\n\n".join(sections)
    return page


def write_report(
    folders: Iterable[str | Path], out: str | Path, *, html_page: bool = False, **kwargs: Any
) -> Path:
    """Write :func:`report` to ``out``: Markdown with the PNGs beside it, or (with
    ``html_page``) one self-contained HTML file, the figures embedded as base64
    PNGs (no file but ``out`` is written). Written atomically."""
    out = Path(out)
    if not html_page:
        return write_text(out, report(folders, out=out, **kwargs))
    if kwargs.pop("img", None) is not None:
        raise ReportError("img is for the Markdown report; the HTML one embeds its figures")
    with tempfile.TemporaryDirectory(prefix="infomotiv-report-") as tmp:
        page = report(folders, out=Path(tmp) / "report.md", img=Path(tmp) / "img", **kwargs)
        text = markdown_to_html(page, base=Path(tmp))
    return write_text(out, text)


# -- Markdown to self-contained HTML ------------------------------------------------

_CSS = """\
body{font-family:system-ui,sans-serif;max-width:72rem;margin:2rem auto;padding:0 1rem;\
line-height:1.45;color:#222}
table{border-collapse:collapse;margin:1rem 0;font-size:.85rem}
th,td{border:1px solid #ccc;padding:.2rem .45rem;vertical-align:top}
th{background:#f3f3f3}
td.r,th.r{text-align:right}
code{background:#f5f5f5;padding:0 .2rem}
pre{background:#f5f5f5;padding:.6rem;overflow-x:auto}
img{max-width:100%}
"""

_INLINE = [
    (re.compile(r"!\[([^\]]*)\]\(([^)\s]+)\)"), None),  # images: handled apart
    (re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)"), r'<a href="\2">\1</a>'),
    (re.compile(r"\*\*(.+?)\*\*"), r"<strong>\1</strong>"),
    (re.compile(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])"), r"<em>\1</em>"),
]


def _inline(text: str, image: Any) -> str:
    """Inline Markdown of the report (code, images, links, bold, italics) as HTML."""
    pieces = re.split(r"(`[^`]*`)", text)
    out = []
    for piece in pieces:
        if len(piece) >= 2 and piece.startswith("`") and piece.endswith("`"):
            out.append(f"<code>{html.escape(piece[1:-1])}</code>")
            continue
        s = html.escape(piece, quote=False)
        s = _INLINE[0][0].sub(lambda m: image(m.group(1), m.group(2)), s)
        for pattern, repl in _INLINE[1:]:
            s = pattern.sub(repl, s)
        out.append(s)
    return "".join(out)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def markdown_to_html(text: str, base: str | Path = ".", title: str | None = None) -> str:
    """The report's Markdown (headings, paragraphs, pipe tables, fenced code, images,
    links, bold, italics, code) as one self-contained HTML page: each image file
    (relative to ``base``) embedded as a base64 data URI, no external reference."""
    base = Path(base)

    def image(alt: str, src: str) -> str:
        path = base / html.unescape(src)
        if not path.is_file():
            raise ReportError(f"figure {path} not found")
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        return f'<img alt="{alt}" src="data:image/png;base64,{data}">'

    lines = text.splitlines()
    body: list[str] = []
    para: list[str] = []

    def flush() -> None:
        if para:
            body.append(f"<p>{_inline(' '.join(para), image)}</p>")
            para.clear()

    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("```"):
            flush()
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            body.append(f"<pre><code>{html.escape(chr(10).join(lines[i + 1 : j]))}</code></pre>")
            i = j + 1
            continue
        m = re.match(r"^(#{1,6})\s+(.*)$", line)
        if m:
            flush()
            level = len(m.group(1))
            title = title or m.group(2)
            body.append(f"<h{level}>{_inline(m.group(2), image)}</h{level}>")
            i += 1
            continue
        if (
            line.startswith("|")
            and i + 1 < len(lines)
            and re.match(r"^\|[\s:|-]+\|$", lines[i + 1].strip())
        ):
            flush()
            head = _cells(line)
            align = ["r" if c.endswith(":") else "" for c in _cells(lines[i + 1])]
            align += [""] * (len(head) - len(align))

            def cell(tag: str, k: int, c: str, align: list[str] = align) -> str:
                cls = f' class="{align[k]}"' if k < len(align) and align[k] else ""
                return f"<{tag}{cls}>{_inline(c, image)}</{tag}>"

            rows = ["<tr>" + "".join(cell("th", k, c) for k, c in enumerate(head)) + "</tr>"]
            j = i + 2
            while j < len(lines) and lines[j].startswith("|"):
                rows.append(
                    "<tr>"
                    + "".join(cell("td", k, c) for k, c in enumerate(_cells(lines[j])))
                    + "</tr>"
                )
                j += 1
            body.append("<table>\n" + "\n".join(rows) + "\n</table>")
            i = j
            continue
        if not line.strip():
            flush()
        else:
            para.append(line.strip())
        i += 1
    flush()
    head = html.escape(re.sub(r"<[^>]+>", "", title or "infomotiv report"))
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{head}</title>\n<style>\n{_CSS}</style>\n</head>\n<body>\n"
            + "\n".join(body) + "\n</body>\n</html>\n")  # fmt: skip
