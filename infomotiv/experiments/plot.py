"""Figures of a sweep: learning curves and batches-to-threshold.

:func:`plot_sweep` draws a results folder in the paper's layout (Zahedi,
Martius & Ay 2013, Figs. "Results for cart-pole experiments" and
"Performance in the self-rescue task"): per IRF a column with an R_ex and an
R_in panel over batches, one curve per gamma in a sequential colour map. The
paper plots only the mean over its 100 runs (the extrinsic reward is
all-or-nothing, so the standard deviation is huge); here the inter-quartile
range over seeds is shaded as well, and the figure states the band, the
smoothing and the number of seeds. Each IRF has its own R_in axis (normalised
PI and entropy are different quantities). ``kind="thresholds"`` draws the
median number of batches until R_ex reaches each threshold, per gamma, with
bootstrap intervals, and marks the cells whose final R_ex differs from
gamma = 0 (Holm-adjusted Mann-Whitney p < 0.05).

:func:`plot_results` is the older, simpler entry point: one panel per
metric, one curve per group of runs.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write
from .run import RunResult

__all__ = ["group_results", "curves", "moving_mean", "plot_results", "plot_sweep", "METRICS"]

METRICS = {"r_ex": "R_ex (extrinsic)", "r_in": "R_in (intrinsic, normalised)",
           "reward": "combined reward", "beta": "beta"}  # fmt: skip


def _key(res: RunResult, by: Sequence[str]) -> tuple:
    cfg = res.config
    out = []
    for name in by:
        if name in cfg:
            out.append(cfg[name])
        else:  # look inside the *_params dicts (e.g. "controller", "angle_input")
            out.append(next((p[name] for k, p in cfg.items()
                             if k.endswith("_params") and isinstance(p, dict) and name in p),
                            None))  # fmt: skip
    return tuple(out)


def group_results(
    results: Sequence[RunResult], by: Sequence[str] = ("irf", "gamma")
) -> dict[tuple, list[RunResult]]:
    """Runs grouped by the values of config entries ``by`` (seeds pooled)."""
    groups: dict[tuple, list[RunResult]] = {}
    for res in results:
        groups.setdefault(_key(res, by), []).append(res)
    return dict(sorted(groups.items(), key=lambda kv: tuple(map(str, kv[0]))))


def _smooth(y: np.ndarray, window: int) -> np.ndarray:
    if window <= 1 or y.shape[-1] < window:
        return y
    k = np.ones(window) / window
    pad = (window // 2, window - 1 - window // 2)
    return np.apply_along_axis(
        lambda r: np.convolve(np.pad(r, pad, mode="edge"), k, mode="valid"), -1, y
    )


def moving_mean(y: np.ndarray, window: int) -> np.ndarray:
    """Centred moving mean over ``window`` batches along the last axis; near the
    ends the window shrinks to the batches there are (no padding, so a last
    batch's value is not repeated)."""
    y = np.asarray(y, dtype=np.float64)
    n = y.shape[-1]
    if window <= 1 or n == 0:
        return y
    c = np.concatenate([np.zeros(y.shape[:-1] + (1,)), np.cumsum(y, axis=-1)], axis=-1)
    i = np.arange(n)
    lo = np.clip(i - window // 2, 0, n)
    hi = np.clip(i + window - window // 2, 0, n)
    return (c[..., hi] - c[..., lo]) / (hi - lo)


def curves(
    runs: Sequence[RunResult], metric: str = "r_ex", smooth: int = 1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, 25th percentile, 75th percentile) per batch over ``runs``.

    Runs of different lengths are cut to the shortest.
    """
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {sorted(METRICS)}, got {metric!r}")
    if not runs:
        raise ValueError("no runs to plot")
    n = min(len(getattr(r, metric)) for r in runs)
    Y = _smooth(np.stack([np.asarray(getattr(r, metric))[:n] for r in runs]), smooth)
    return Y.mean(axis=0), np.percentile(Y, 25, axis=0), np.percentile(Y, 75, axis=0)


def plot_results(
    results: Sequence[RunResult],
    out: str | Path | None = None,
    metrics: Sequence[str] = ("r_ex", "r_in"),
    by: Sequence[str] = ("irf", "gamma"),
    smooth: int = 50,
    title: str | None = None,
) -> Any:
    """One panel per metric, one curve per group; returns the matplotlib Figure.

    With ``out`` the figure is written there (PNG/PDF/SVG by suffix), atomically.
    """
    import matplotlib

    if out is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    groups = group_results(results, by)
    if not groups:
        raise ValueError("no complete runs to plot")
    fig, axes = plt.subplots(1, len(metrics), figsize=(5.5 * len(metrics), 4), squeeze=False)
    for ax, metric in zip(axes[0], metrics, strict=True):
        for key, runs in groups.items():
            mean, q25, q75 = curves(runs, metric, smooth)
            x = np.arange(1, len(mean) + 1)
            label = ", ".join(f"{b}={v}" for b, v in zip(by, key, strict=True))
            (line,) = ax.plot(x, mean, label=f"{label} (n={len(runs)})", lw=1.2)
            ax.fill_between(x, q25, q75, color=line.get_color(), alpha=0.15, lw=0)
        ax.set_xlabel("batch")
        ax.set_ylabel(METRICS[metric])
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    if out is not None:
        out = Path(out)
        buf = io.BytesIO()
        fig.savefig(buf, format=out.suffix.lstrip(".") or "png", dpi=120)
        atomic_write(out, lambda f: f.write(buf.getvalue()))
        plt.close(fig)
    return fig


def _save(fig: Any, out: str | Path) -> None:
    import matplotlib.pyplot as plt

    out = Path(out)
    buf = io.BytesIO()
    fig.savefig(buf, format=out.suffix.lstrip(".") or "png", dpi=110)
    atomic_write(out, lambda f: f.write(buf.getvalue()))
    plt.close(fig)


def _resolve_axes(names: Sequence[str], axes: Sequence[str], directory: Any) -> list[str]:
    """Grid axis names, a ``*_params`` key also by its short name; clear errors."""
    out = []
    for name in names:
        if name in axes:
            out.append(name)
            continue
        hits = [a for a in axes if a.rpartition(".")[2] == name]
        if len(hits) != 1:
            raise ValueError(
                f"by={name!r} is not a grid axis of {directory} (its axes: {', '.join(axes)})"
            )
        out.append(hits[0])
    return out


def _order(k: tuple) -> tuple:
    """Sort key of grid values: numbers by value, PI before entropy (the paper's order)."""
    rank = {"pi": "0", "entropy": "1"}
    return tuple((v is None, v if isinstance(v, (int, float)) else rank.get(v, str(v))) for v in k)


def _fmt_value(axis: str, value: Any) -> str:
    if axis == "gamma" and isinstance(value, (int, float)):
        return f"gamma = {100 * value:g} %"
    if axis == "irf":
        return {"pi": "IRF = PI", "entropy": "IRF = entropy", None: "no IRF"}.get(value, str(value))
    return f"{axis.rpartition('.')[2]} = {value}"


def _describe(records: Sequence[Any], axes: Sequence[str]) -> str:
    """Task and the fixed task parameters, e.g. "cartpole-swingup, controller B"."""
    tasks = sorted({str(r.config.get("task")) for r in records})
    fixed = []
    for k in sorted({k for r in records for k in (r.config.get("task_params") or {})}):
        vals = {str((r.config.get("task_params") or {}).get(k)) for r in records}
        if (
            len(vals) == 1
            and f"task_params.{k}" not in axes
            and k in ("controller", "angle_input", "wall_height")
        ):
            fixed.append(f"{k} {vals.pop()}")
    return ", ".join(["/".join(tasks), *fixed])


def _seeds_text(counts: Sequence[int]) -> str:
    lo, hi = min(counts), max(counts)
    return f"{lo} seeds" if lo == hi else f"{lo}-{hi} seeds"


def plot_sweep(
    directory: str | Path,
    out: str | Path | None = None,
    *,
    kind: str = "curves",
    by: str | Sequence[str] = "gamma",
    metrics: Sequence[str] = ("r_ex", "r_in"),
    smooth: int = 50,
    thresholds: Sequence[float] | None = None,
    final_window: float = 0.1,
    n_boot: int = 2000,
    seed: int = 0,
    title: str | None = None,
) -> Any:
    """Draw a results folder's complete runs; returns the matplotlib Figure.

    Parameters
    ----------
    directory : results folder (records as written by :func:`~.run.run`).
    out : image file (PNG/PDF/SVG by suffix), written atomically.
    kind : "curves" (per IRF: a panel per metric over batches, one curve per
        value of ``by``; line: mean over seeds of each run's centred
        ``smooth``-batch moving mean, band: inter-quartile range over seeds)
        or "thresholds" (per threshold and IRF: the median over runs of the
        first batch whose trailing ``smooth``-batch moving mean of R_ex reaches
        the threshold, per value of ``by``, bars the 95 % percentile bootstrap
        interval of that median, one series per value of the other grid axes,
        e.g. wall height; "*" marks a cell whose batches to that threshold
        differ from gamma = 0's, log-rank p_Holm < 0.05, ``p_logrank_holm``
        of :func:`~.results.cells`).
    by : grid axis (or axes) whose values are the curves / the x positions,
        default "gamma"; a name that is not a grid axis is a ValueError.
    metrics : panels of "curves": "r_ex", "r_in", "reward", "beta".
    smooth : moving-mean window in batches, >= 1.
    thresholds, final_window, n_boot, seed : as for :func:`~.results.cells`.
    """
    from .results import _cells_frame, _check_window, load_records, sweep_axes

    if kind not in ("curves", "thresholds"):
        raise ValueError(f"kind must be 'curves' or 'thresholds', got {kind!r}")
    if isinstance(smooth, bool) or int(smooth) != smooth or smooth < 1:
        raise ValueError(f"smooth (the moving-mean window, in batches) must be >= 1, got {smooth}")
    smooth = int(smooth)
    bad = [m for m in metrics if m not in METRICS]
    if bad or not metrics:
        raise ValueError(f"metrics must be some of {sorted(METRICS)}, got {list(metrics)}")
    records = load_records(directory, complete_only=True)
    if not records:
        raise ValueError(f"no complete run records in {directory}")
    axes = sweep_axes(directory, records)
    by_axes = _resolve_axes([by] if isinstance(by, str) else list(by), axes, directory)
    if not by_axes:
        raise ValueError("by names no grid axis")
    if "seed" in by_axes:
        raise ValueError("by='seed' is not allowed: the seeds are pooled (the band is over them)")
    import matplotlib

    if out is not None:
        matplotlib.use("Agg", force=False)
    if kind == "curves":
        if "irf" in by_axes and "r_in" in metrics:
            raise ValueError("by='irf' would put PI and entropy on one R_in axis; "
                             "plot metrics=('r_ex',) for that")  # fmt: skip
        fig = _plot_curves(records, axes, by_axes, list(metrics), smooth, title)
    else:
        cells_df = _cells_frame(records, axes, _check_window(final_window),
                                        thresholds, smooth, n_boot, seed)  # fmt: skip
        if not cells_df.attrs["thresholds"]:
            raise ValueError(
                "no thresholds: the task defines none; give thresholds=[...] (--threshold X)"
            )
        fig = _plot_thresholds(records, cells_df, axes, by_axes, smooth, title)
    if out is not None:
        _save(fig, out)
    return fig


def _plot_curves(records, axes, by_axes, metrics, smooth, title) -> Any:
    """The paper's layout: a row per value of the other grid axes (controller,
    wall height), per IRF a column for each metric, a curve per value of ``by``."""
    import matplotlib.pyplot as plt

    from .results import _flatten, _grid_value, _hashable

    panel_axes = [a for a in axes if a not in ("seed", *by_axes)]
    col_axes = ["irf"] if "irf" in panel_axes else []
    row_axes = [a for a in panel_axes if a != "irf"]
    # (row key, column key) -> curve key -> [(record, irf of the panel)]
    groups: dict[tuple, dict[tuple, list]] = {}
    for rec in records:
        flat = _flatten(rec.config)
        for irf in rec.irfs:
            vals = {a: (irf if a == "irf" else _hashable(_grid_value(flat, a))) for a in axes}
            pkey = (tuple(vals[a] for a in row_axes), tuple(vals[a] for a in col_axes))
            ckey = tuple(vals[a] for a in by_axes)
            groups.setdefault(pkey, {}).setdefault(ckey, []).append((rec, irf))

    rkeys = sorted({k[0] for k in groups}, key=_order)
    ikeys = sorted({k[1] for k in groups}, key=_order)
    ckeys = sorted({c for g in groups.values() for c in g}, key=_order)
    cmap = plt.get_cmap("viridis")
    colours = {c: cmap(0.85 * i / max(1, len(ckeys) - 1)) for i, c in enumerate(ckeys)}
    nrow, ncol = len(rkeys), len(ikeys) * len(metrics)
    fig, grid_ax = plt.subplots(nrow, ncol, figsize=(3.9 * ncol + 0.4, 3.0 * nrow + 1.2),
                                squeeze=False, sharex=True)  # fmt: skip
    counts = []
    for i, rkey in enumerate(rkeys):
        for j0, ikey in enumerate(ikeys):
            group = groups.get((rkey, ikey), {})
            irf = ikey[0] if ikey else None
            for ckey in ckeys:
                members = group.get(ckey)
                if not members:
                    continue
                counts.append(len(members))
                label = ", ".join(_fmt_value(a, v) for a, v in zip(by_axes, ckey, strict=True))
                for m, metric in enumerate(metrics):
                    ys = []
                    for rec, r_irf in members:
                        if metric == "r_ex":
                            ys.append(rec.r_ex)
                        elif metric == "r_in":
                            ys.append(rec.r_in.get(r_irf, np.full(len(rec.r_ex), np.nan)))
                        else:
                            ys.append(_load_metric(rec, metric))
                    n = min(len(y) for y in ys)
                    Y = moving_mean(np.stack([np.asarray(y)[:n] for y in ys]), smooth)
                    x = np.arange(1, n + 1)
                    ax = grid_ax[i, j0 * len(metrics) + m]
                    ax.plot(x, Y.mean(axis=0), color=colours[ckey], lw=1.3,
                            label=f"{label} (n={len(members)})")  # fmt: skip
                    ax.fill_between(x, np.percentile(Y, 25, axis=0),
                                    np.percentile(Y, 75, axis=0), color=colours[ckey],
                                    alpha=0.15, lw=0)  # fmt: skip
            named = [*zip(col_axes, ikey, strict=True), *zip(row_axes, rkey, strict=True)]
            head = ", ".join(_fmt_value(a, v) for a, v in named)
            for m, metric in enumerate(metrics):
                ax = grid_ax[i, j0 * len(metrics) + m]
                if metric == "r_in":
                    norm = _normalised(group)
                    what = {"pi": "PI, I(S_t+1; S_t)", "entropy": "entropy, H(S_t)"}.get(
                        irf, "none"
                    )
                    ax.set_ylabel(f"R_in: {what}" + (" / log|S|" if norm else ""))
                else:
                    ax.set_ylabel(METRICS[metric].replace(" (intrinsic, normalised)", ""))
                ax.set_title(head or "all runs", fontsize=9)
                ax.grid(alpha=0.3)
                if i == nrow - 1:
                    ax.set_xlabel("batch")
        if "r_ex" in metrics and len(ikeys) > 1:  # one R_ex scale across the IRFs of a row
            row = [
                grid_ax[i, j0 * len(metrics) + metrics.index("r_ex")] for j0 in range(len(ikeys))
            ]
            lo = min(a.get_ylim()[0] for a in row)
            hi = max(a.get_ylim()[1] for a in row)
            for a in row:
                a.set_ylim(lo, hi)
    grid_ax[0, 0].legend(fontsize=7, loc="best")
    batches = max(len(r.r_ex) for r in records)
    fig.suptitle(title or f"{_describe(records, axes)}: {_seeds_text(counts)} per curve, "
                          f"{batches} batches", fontsize=11)  # fmt: skip
    fig.text(0.5, 0.01, f"line: mean over seeds; band: inter-quartile range over seeds; each run "
                        f"smoothed by a centred moving mean over {smooth} batches",
             ha="center", fontsize=8)  # fmt: skip
    fig.tight_layout(rect=(0, 0.03, 1, 0.96))
    return fig


def _normalised(group: dict[tuple, list]) -> bool:
    recs = [rec for members in group.values() for rec, _ in members]
    return all((rec.config.get("estimator_params") or {}).get("normalise") for rec in recs)


def _load_metric(rec: Any, metric: str) -> np.ndarray:
    with np.load(rec.path.with_suffix(".npz"), allow_pickle=False) as z:
        return np.asarray(z[metric], dtype=np.float64)[: rec.batches_done]


def _plot_thresholds(records, cells_df, axes, by_axes, smooth, title) -> Any:
    import matplotlib.pyplot as plt

    thresholds = cells_df.attrs["thresholds"]
    cell_axes = [a for a in axes if a != "seed"]
    col_axes = ["irf"] if "irf" in cell_axes and "irf" not in by_axes else []
    series_axes = [a for a in cell_axes if a not in (*by_axes, *col_axes)]

    def key(row: dict, names: Sequence[str]) -> tuple:
        return tuple(tuple(row[a]) if isinstance(row[a], list) else row[a] for a in names)

    order = _order

    rows = cells_df.to_dict("records")
    cols = sorted({key(r, col_axes) for r in rows}, key=order)
    xs = sorted({key(r, by_axes) for r in rows}, key=order)
    series = sorted({key(r, series_axes) for r in rows}, key=order)
    cmap = plt.get_cmap("viridis")
    colours = {s: cmap(0.85 * i / max(1, len(series) - 1)) for i, s in enumerate(series)}
    width = 0.6 / max(1, len(series))
    size = (4.6 * len(cols) + 0.6, 3.2 * len(thresholds) + 1.3)
    fig, grid_ax = plt.subplots(len(thresholds), len(cols), squeeze=False, figsize=size)
    finite = [v for r in rows for t in thresholds for v in (r["batches_to"][t],
              *r["batches_to_ci95"][t]) if math.isfinite(v)]  # fmt: skip
    # the y range ends at the runs' length: an open triangle there is "not reached"
    top = max([*finite, max(len(r.r_ex) for r in records)])
    for i, t in enumerate(thresholds):
        for j, ckey in enumerate(cols):
            ax = grid_ax[i, j]
            for k, skey in enumerate(series):
                label = ", ".join(_fmt_value(a, v) for a, v in zip(series_axes, skey, strict=True))
                first = True
                for xi, xkey in enumerate(xs):
                    match = [r for r in rows if key(r, col_axes) == ckey and key(r, by_axes) == xkey
                             and key(r, series_axes) == skey]  # fmt: skip
                    if not match:
                        continue
                    r = match[0]
                    pos = xi + (k - (len(series) - 1) / 2) * width
                    med = r["batches_to"][t]
                    lo, hi = r["batches_to_ci95"][t]
                    lab = (label or None) if first else None
                    first = False
                    if math.isfinite(med):
                        hi_c = min(hi, top)
                        ax.errorbar(pos, med, yerr=[[med - lo], [hi_c - med]], fmt="o",
                                    color=colours[skey], capsize=3, label=lab)  # fmt: skip
                        if not math.isfinite(hi):
                            ax.annotate("", (pos, top), (pos, med), arrowprops={"arrowstyle": "->",
                                        "color": colours[skey], "lw": 0.8})  # fmt: skip
                    else:
                        ax.plot(pos, top, marker="^", mfc="white", color=colours[skey], label=lab)
                    p = (r.get("p_logrank_holm") or {}).get(t)
                    if p is not None and math.isfinite(p) and p < 0.05:
                        y = med if math.isfinite(med) else top
                        ax.annotate("*", (pos, y), xytext=(4, 2), textcoords="offset points",
                                    fontsize=13, color="crimson")  # fmt: skip
                    ax.annotate(f"{r['n_reached'][t]}/{r['n_runs']}", (pos, 0), xytext=(0, 2),
                                textcoords="offset points", ha="center", fontsize=6,
                                color="0.4")  # fmt: skip
            ax.set_ylim(0, top * 1.05)
            ax.set_xlim(-0.6, len(xs) - 0.4)
            ax.set_xticks(range(len(xs)))
            ax.set_xticklabels([", ".join(_fmt_value(a, v) for a, v in zip(by_axes, x, strict=True))
                                for x in xs], fontsize=8, rotation=20)  # fmt: skip
            head = ", ".join(_fmt_value(a, v) for a, v in zip(col_axes, ckey, strict=True))
            ax.set_title(f"{head + ': ' if head else ''}R_ex reaches {t:g}", fontsize=10)
            ax.set_ylabel("batches (median over runs)")
            ax.grid(alpha=0.3, axis="y")
            if series_axes and i == 0 and j == 0:
                ax.legend(fontsize=7)
    counts = list(cells_df["n_runs"])
    fig.suptitle(title or f"{_describe(records, axes)}: batches to threshold, "
                          f"{_seeds_text(counts)} per cell", fontsize=11)  # fmt: skip
    fig.text(0.5, 0.01,
             f"first batch whose trailing {smooth}-batch moving mean of R_ex reaches the "
             "threshold, median over runs (open triangle: not reached by more than half; "
             "k/n: runs that reach it); bars: 95 % bootstrap interval of the median "
             "(arrow: unbounded); *: batches to the threshold differ from gamma = 0, "
             "log-rank p_Holm < 0.05 (runs not reaching it censored)", ha="center", fontsize=7,
             wrap=True)  # fmt: skip
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    return fig
