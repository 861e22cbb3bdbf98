r"""A results folder as tables: one row per run, one row per grid cell, with the
statistics the paper did not report.

>>> from infomotiv import experiments
>>> runs = experiments.results("results/B")                       # doctest: +SKIP
>>> table = experiments.cells("results/B", thresholds=[1000])      # doctest: +SKIP

A folder holds ``<run_id>.npz`` + ``<run_id>.json`` per run (written by
:func:`~infomotiv.experiments.run`). The grid axes are those of
``DIR/sweep.json`` (``{"axes": [...]}``) when a sweep wrote one, otherwise the
flattened config keys (``task_params.angle_input``, ...) that differ between the
runs, less those that follow from (irf, gamma) alone (e.g.
``combiner_params.gamma``), plus "irf", "gamma" and "seed" always.

Per run: ``r_ex_final`` = mean R_ex over the last ``final_window`` (10 %) of its
batches; ``batches_to[t]``: its first batch n at which the trailing moving mean
of R_ex over the ``smooth`` batches up to n reaches t (None if it has not).
Per cell (the grid values less the seed; complete runs only):

* ``ci95``: percentile bootstrap of the mean of ``r_ex_final`` over the cell's
  runs (``n_boot`` resamples, seeded; the same seed in every cell, so a cell's
  interval does not depend on the others);
* ``batches_to[t]``: the median over runs of the first batch n at which the
  trailing moving mean of R_ex over the ``smooth`` batches up to n reaches t,
  a run that never does counting as infinite, so the median is finite (not
  null) only when more than half of the runs reach t;
* ``n_reached[t]``: the runs of the cell that reach t;
* ``p_logrank[t]``: two-sided log-rank test (Mantel 1966; ``scipy.stats.logrank``)
  of the cell's batches to t against those of its gamma = 0 reference cell (as
  for ``p_value``), a run that never reaches t being right-censored at its last
  batch: batches-to-threshold is a time to an event, and a run that has not
  reached it by its end is not "reached at its end"; 1 where no run of either
  cell reaches t (the statistic is 0 / 0: no evidence of a difference);
  ``p_logrank_holm[t]``: Holm-adjusted over the tested cells, per threshold;
* ``p_value``: two-sided Mann-Whitney U test of the cell's ``r_ex_final``
  against the gamma = 0 cell with the same other grid values (a gamma = 0 run
  whose ``config["irf"]`` is a list belongs to the gamma = 0 cell of every IRF
  it lists; where the cell's IRF has no gamma = 0 cell, the irf = None one
  serves: with gamma = 0 the learning does not depend on the IRF; a run with
  the same seed and bit-identical R_ex as one already in the cell counts once);
* ``p_holm``: Holm's step-down adjustment over the folder's gamma > 0 cells,
  p_(i) -> max_{j <= i} min(1, (m - j + 1) p_(j)) for p sorted ascending
  (Holm 1979), which controls the family-wise error rate;
* ``effect_size``: Cliff's delta, P(X > Y) - P(X < Y) for X a run of the cell
  and Y one of its gamma = 0 reference (Cliff 1993), in [-1, 1].
"""

from __future__ import annotations

import json
import math
import warnings
import zipfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import store

__all__ = [
    "Record", "load_records", "sweep_axes", "results", "cells", "tables", "to_json",
    "cell_table", "table_notes", "holm", "cliffs_delta", "bootstrap_ci", "first_reach",
    "median_inf", "task_thresholds", "final_mean", "logrank_p", "small_cells",
    "DamagedRecordWarning", "MIN_RUNS",
]  # fmt: skip

#: the grid axes every folder has
BASE_AXES = ("irf", "gamma", "seed")
#: JSON keys of a run object and a cell object, besides the grid values
RUN_KEYS = ("run_id", "complete", "batches_done", "r_ex_final", "batches_to")
CELL_KEYS = ("n_runs", "r_ex_final_mean", "r_ex_final_median", "ci95", "batches_to",
             "n_reached", "p_logrank", "p_logrank_holm", "p_value", "p_holm",
             "effect_size")  # fmt: skip
#: extra cell columns of the DataFrame (not in the JSON)
_CELL_EXTRAS = ("batches_to_ci95", "n_reference")
#: a cell with fewer complete runs than this gets a warning (:func:`small_cells`)
MIN_RUNS = 5


class DamagedRecordWarning(UserWarning):
    """A run record that cannot be read (truncated npz, bad JSON); it is skipped."""


@dataclass
class Record:
    """One run as read from a results folder.

    ``r_in`` maps each IRF the run logged to its per-batch R_in (a shared
    gamma = 0 run logs several, as ``r_in_<irf>`` arrays).
    """

    run_id: str
    path: Path
    config: dict[str, Any]
    complete: bool
    batches_done: int
    wall_time: float
    r_ex: np.ndarray
    r_in: dict[str, np.ndarray] = field(default_factory=dict)
    cpu_time: float | None = None

    @property
    def irfs(self) -> list[str | None]:
        irf = self.config.get("irf")
        return list(irf) if isinstance(irf, (list, tuple)) else [irf]


def _is_record_name(path: Path) -> bool:
    name = path.name
    return not (name.startswith(".") or name == "sweep.json" or name.endswith(".ckpt.json"))


def _read_record(meta_path: Path) -> Record | None:
    """The record of ``meta_path`` (None if it is no run record); raises on damage.

    Reading is the results store's (:func:`.store.load_result`); this only
    maps each logged IRF to its R_in.
    """
    meta = json.loads(meta_path.read_text())
    if not isinstance(meta, dict) or "config" not in meta or "batches_done" not in meta:
        return None
    res = store.load_result(meta_path)
    irfs = sorted(res.config["irf"]) if isinstance(res.config.get("irf"), list) else None
    first = irfs[0] if irfs else res.config.get("irf")
    r_in = dict(res.r_in_by_irf)
    if first is not None:
        r_in.setdefault(first, res.r_in)  # r_in is the first IRF's (sorted order)
    return Record(
        run_id=meta_path.stem, path=meta_path, config=res.config, complete=res.complete,
        batches_done=res.batches_done, wall_time=res.wall_time, r_ex=res.r_ex, r_in=r_in,
        cpu_time=res.cpu_time,
    )  # fmt: skip


def load_records(directory: str | Path, *, complete_only: bool = False) -> list[Record]:
    """Every run record in ``directory``, sorted by run_id.

    A damaged record (bad JSON, truncated or missing npz) gives one
    :class:`DamagedRecordWarning` naming the file and is skipped; JSON files
    that are no run record (``sweep.json``, checkpoints) are ignored.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise FileNotFoundError(f"no results folder {directory}")
    found = []
    for meta_path in sorted(directory.glob("*.json")):
        if not _is_record_name(meta_path):
            continue
        try:
            rec = _read_record(meta_path)
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            warnings.warn(
                f"skipping damaged record {meta_path}: {reason}", DamagedRecordWarning, stacklevel=2
            )
            continue
        if rec is not None and (rec.complete or not complete_only):
            found.append(rec)
    return found


def _hashable(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_hashable(v) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((k, _hashable(v)) for k, v in value.items()))
    return value


def _flatten(config: dict[str, Any]) -> dict[str, Any]:
    """Config keys, with the ``*_params`` dicts' entries as ``name.key``."""
    out: dict[str, Any] = {}
    for k, v in config.items():
        if k.endswith("_params") and isinstance(v, dict):
            out.update({f"{k}.{kk}": vv for kk, vv in v.items()})
        else:
            out[k] = v
    return out


def sweep_axes(directory: str | Path, records: Sequence[Record] | None = None) -> list[str]:
    """The grid axes of a folder: ``sweep.json``'s, else inferred (module docstring)."""
    manifest = Path(directory) / "sweep.json"
    if manifest.exists():
        try:
            axes = json.loads(manifest.read_text()).get("axes")
        except (OSError, ValueError, AttributeError) as exc:
            warnings.warn(
                f"ignoring unreadable {manifest}: {exc}", DamagedRecordWarning, stacklevel=2
            )
        else:
            if isinstance(axes, list) and all(isinstance(a, str) for a in axes):
                return list(dict.fromkeys([*axes, *BASE_AXES]))
    if records is None:
        records = load_records(directory)
    flat = [_flatten(r.config) for r in records]
    keys = sorted(set().union(*flat)) if flat else []
    axes = []
    for k in keys:
        if k in BASE_AXES:
            continue
        values = [_hashable(f.get(k)) for f in flat]
        if len(set(values)) < 2:
            continue
        # a key that follows from (irf, gamma) does not split any cell further
        by_base: dict[tuple, set] = {}
        for f, v in zip(flat, values, strict=True):
            by_base.setdefault((_hashable(f.get("irf")), f.get("gamma")), set()).add(v)
        if all(len(s) == 1 for s in by_base.values()):
            continue
        axes.append(k)
    return ["irf", "gamma", *axes, "seed"]


def final_mean(values: np.ndarray, final_window: float = 0.1) -> float:
    """Mean of a per-batch series over its last ``final_window`` fraction.

    ``mean(values[-n:])`` with ``n = max(1, ceil(final_window * len(values)))``:
    the ``r_ex_final`` of the run table, applicable to any logged series (R_in too).
    NaN for an empty series.
    """
    return _final(np.asarray(values, dtype=float), _check_window(final_window))


def _final(r_ex: np.ndarray, final_window: float) -> float:
    if len(r_ex) == 0:
        return math.nan
    n = max(1, int(math.ceil(final_window * len(r_ex) - 1e-9)))
    return float(np.mean(r_ex[-n:]))


def _check_window(final_window: float) -> float:
    fw = float(final_window)
    if not (0.0 < fw <= 1.0):
        raise ValueError(f"final_window must be in (0, 1], got {final_window!r}")
    return fw


def _grid_value(flat: dict[str, Any], axis: str) -> Any:
    if axis in flat:
        return flat[axis]
    # a short name for a *_params key ("angle_input" for "task_params.angle_input")
    hits = [v for k, v in flat.items() if k.rpartition(".")[2] == axis]
    return hits[0] if len(hits) == 1 else None


def _thresholds(records: Sequence[Record], thresholds: Iterable[float] | None) -> list[float]:
    """The thresholds sorted and checked; None: those of the complete runs' tasks."""
    if thresholds is None:
        done = [r for r in records if r.complete]
        thresholds = sorted({t for r in done for t in task_thresholds(str(r.config.get("task")))})
    thresholds = [float(t) for t in thresholds]
    if any(not math.isfinite(t) for t in thresholds):
        raise ValueError(f"thresholds must be finite numbers, got {thresholds}")
    return sorted(set(thresholds))


def _check_smooth(smooth: int) -> int:
    s = int(smooth)
    if s < 1:
        raise ValueError(f"smooth (the moving-mean window) must be >= 1, got {smooth}")
    return s


def _runs_frame(
    records: Sequence[Record], axes: Sequence[str], final_window: float,
    thresholds: Sequence[float] = (), smooth: int = 50,
) -> Any:  # fmt: skip
    import pandas as pd

    rows = []
    for rec in records:
        flat = _flatten(rec.config)
        row: dict[str, Any] = {"run_id": rec.run_id}
        row.update({a: _grid_value(flat, a) for a in axes})
        row.update(complete=rec.complete, batches_done=rec.batches_done,
                   r_ex_final=_final(rec.r_ex, final_window),
                   batches_to={t: _not_reached_nan(first_reach(rec.r_ex, t, smooth))
                               for t in thresholds},
                   wall_time=rec.wall_time)  # fmt: skip
        rows.append(row)
    columns = ["run_id", *axes, "complete", "batches_done", "r_ex_final", "batches_to",
               "wall_time"]  # fmt: skip
    df = pd.DataFrame(rows, columns=columns)
    df.attrs["thresholds"] = tuple(thresholds)
    df.attrs["smooth"] = smooth
    return df


def results(
    directory: str | Path, final_window: float = 0.1, thresholds: Iterable[float] | None = None,
    smooth: int = 50,
) -> Any:  # fmt: skip
    """One row per run: run_id, its grid values, complete, batches_done,
    r_ex_final (mean R_ex over the last ``final_window`` of its batches),
    batches_to (threshold -> the first batch at which the trailing ``smooth``-batch
    moving mean of R_ex reaches it, NaN where it has not; thresholds default
    the tasks', as for :func:`cells`) and wall_time, as a pandas DataFrame
    (incomplete runs included)."""
    fw = _check_window(final_window)
    smooth = _check_smooth(smooth)
    records = load_records(directory)
    axes = sweep_axes(directory, records)
    return _runs_frame(records, axes, fw, _thresholds(records, thresholds), smooth)


# -- statistics -------------------------------------------------------------------


def holm(p: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values (Holm 1979), in the input's order.

    For the m p-values sorted ascending, p_(i) -> max_{j <= i} min(1, (m - j + 1) p_(j)).
    """
    p = np.asarray(p, dtype=np.float64)
    if p.ndim != 1:
        raise ValueError(f"p must be one-dimensional, got shape {p.shape}")
    if np.isnan(p).any() or ((p < 0) | (p > 1)).any():
        raise ValueError("p-values must lie in [0, 1] (no NaN)")
    m = len(p)
    order = np.argsort(p, kind="stable")
    adj = np.minimum(1.0, (m - np.arange(m)) * p[order])
    out = np.empty(m)
    out[order] = np.maximum.accumulate(adj)
    return out


def cliffs_delta(x: Sequence[float], y: Sequence[float]) -> float:
    """Cliff's delta P(X > Y) - P(X < Y) over all pairs (Cliff 1993), in [-1, 1]."""
    x = np.asarray(x, dtype=np.float64)
    ys = np.sort(np.asarray(y, dtype=np.float64))
    if x.size == 0 or ys.size == 0:
        raise ValueError("Cliff's delta needs two non-empty samples")
    greater = np.searchsorted(ys, x, side="left").sum()  # pairs with y < x
    less = (ys.size - np.searchsorted(ys, x, side="right")).sum()  # pairs with y > x
    return float((greater - less) / (x.size * ys.size))


def bootstrap_ci(
    x: Sequence[float], statistic: Any = np.mean, n_boot: int = 2000, seed: int = 0,
    level: float = 0.95, method: str = "linear",
) -> tuple[float, float]:  # fmt: skip
    """Percentile bootstrap interval of ``statistic`` over resamples of ``x``.

    ``n_boot`` resamples with replacement from ``np.random.default_rng(seed)``;
    ``statistic`` is applied along axis 1 of the (n_boot, n) resample matrix;
    ``method`` is :func:`numpy.quantile`'s (``"inverted_cdf"`` for values
    that may be infinite).
    """
    x = np.asarray(x, dtype=np.float64)
    if x.size == 0:
        return (math.nan, math.nan)
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")
    rng = np.random.default_rng(seed)
    stats = statistic(x[rng.integers(0, x.size, size=(n_boot, x.size))], axis=1)
    alpha = (1.0 - level) / 2.0
    lo, hi = np.quantile(stats, [alpha, 1.0 - alpha], method=method)
    return (float(lo), float(hi))


def first_reach(r_ex: np.ndarray, threshold: float, window: int) -> float:
    """First batch n (1-based) at which the mean of R_ex over batches
    n - window + 1 .. n reaches ``threshold``; inf if none does.

    A run shorter than ``window`` uses its whole length as the window.
    """
    r_ex = np.asarray(r_ex, dtype=np.float64)
    w = min(int(window), len(r_ex))
    if w < 1:
        return math.inf
    c = np.concatenate([[0.0], np.cumsum(r_ex)])
    means = (c[w:] - c[:-w]) / w
    hit = np.flatnonzero(means >= threshold)
    return float(hit[0] + w) if hit.size else math.inf


def task_thresholds(task: str) -> tuple[float, ...]:
    """The registered task's ``thresholds`` (empty if it has none or is unknown)."""
    from .. import tasks

    try:
        factory = tasks.registry.factory(task)
    except Exception:  # an unknown or unloadable plugin: no default thresholds
        return ()
    return tuple(float(t) for t in getattr(factory, "thresholds", ()))


def median_inf(v: np.ndarray, axis: int = -1) -> np.ndarray:
    """Median along ``axis`` of values that may be +inf (no inf - inf)."""
    v = np.sort(np.asarray(v, dtype=np.float64), axis=axis)
    n = v.shape[axis]
    lo = np.take(v, (n - 1) // 2, axis=axis)
    hi = np.take(v, n // 2, axis=axis)
    return (lo + hi) / 2  # lo finite, hi inf: inf


def _not_reached_nan(x: float) -> float:
    return float(x) if math.isfinite(x) else math.nan


def logrank_p(
    x: Sequence[float], x_last: Sequence[float], y: Sequence[float], y_last: Sequence[float]
) -> float:
    r"""Two-sided log-rank p-value of two samples of times to an event, right-censored.

    ``x[i]`` is the batch at which run i reached the threshold (inf: never),
    ``x_last[i]`` its last batch, where a run that never reaches it is censored;
    likewise ``y``. With, at each distinct event time t, :math:`n_t` runs at
    risk (no event and not censored before t), :math:`n_{x,t}` of them in x,
    :math:`d_t` events, :math:`d_{x,t}` of them in x,

    .. math:: Z = \frac{\sum_t (d_{x,t} - d_t n_{x,t} / n_t)}
                {\sqrt{\sum_t d_t \frac{n_{x,t}}{n_t} (1 - \frac{n_{x,t}}{n_t})
                 \frac{n_t - d_t}{n_t - 1}}},
       \quad p = 2 \Phi(-|Z|)

    (Mantel 1966; ``scipy.stats.logrank`` with ``scipy.stats.CensoredData``).
    Where the variance is 0 (no run of either sample reaches the threshold, or
    every event falls where one sample alone is at risk or all at risk have it)
    the numerator is 0 too and p = 1: no evidence of a difference.
    """
    from scipy.stats import CensoredData, logrank

    def censored(times: Sequence[float], last: Sequence[float], name: str) -> Any:
        t = np.asarray(times, dtype=np.float64)
        end = np.asarray(last, dtype=np.float64)
        if t.ndim != 1 or t.shape != end.shape or t.size == 0:
            raise ValueError(f"{name} and {name}_last must be non-empty 1-d arrays of one length, "
                             f"got shapes {t.shape} and {end.shape}")  # fmt: skip
        if np.isnan(t).any() or not np.isfinite(end).all():
            raise ValueError(f"{name}: times must not be NaN (inf: never reached), last finite")
        hit = np.isfinite(t)
        if (t[hit] > end[hit]).any():
            raise ValueError(f"{name}: a run reaches the threshold after its last batch")
        return CensoredData(uncensored=t[hit], right=end[~hit])

    cx, cy = censored(x, x_last, "x"), censored(y, y_last, "y")
    with np.errstate(invalid="ignore", divide="ignore"):
        p = float(logrank(cx, cy, alternative="two-sided").pvalue)
    return 1.0 if math.isnan(p) else p


def _mwu(x: np.ndarray, y: np.ndarray) -> float:
    from scipy.stats import mannwhitneyu

    if x.size == 0 or y.size == 0:
        return math.nan
    if np.unique(np.concatenate([x, y])).size == 1:
        return 1.0  # every value tied: U = nm/2 exactly, no evidence of a difference
    return float(mannwhitneyu(x, y, alternative="two-sided").pvalue)


def _cells_frame(
    records: Sequence[Record], axes: Sequence[str], final_window: float,
    thresholds: Iterable[float] | None, smooth: int, n_boot: int, seed: int,
) -> Any:  # fmt: skip
    import pandas as pd

    smooth = _check_smooth(smooth)
    n_boot = int(n_boot)
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")
    done = [r for r in records if r.complete]
    thresholds = _thresholds(records, thresholds)
    cell_axes = [a for a in axes if a != "seed"]
    irf_at = cell_axes.index("irf") if "irf" in cell_axes else None

    members: dict[tuple, list[Record]] = {}
    duplicates = 0
    for rec in done:
        flat = _flatten(rec.config)
        key = [_hashable(_grid_value(flat, a)) for a in cell_axes]
        for irf in rec.irfs if irf_at is not None else [None]:
            if irf_at is not None:
                key[irf_at] = irf
            # a shared gamma = 0 run and an older one-IRF gamma = 0 run of the
            # same seed are the same learning (bit-identical R_ex): count it once
            cell = members.setdefault(tuple(key), [])
            if any(r.config.get("seed") == rec.config.get("seed")
                   and np.array_equal(r.r_ex, rec.r_ex) for r in cell):  # fmt: skip
                duplicates += 1
                continue
            cell.append(rec)
    if duplicates:
        warnings.warn(
            f"{duplicates} run(s) repeat the R_ex of a run of the same seed in their cell "
            "(the same learning); each is counted once",
            stacklevel=3,
        )

    rank = {"pi": "0", "entropy": "1"}  # the paper's order

    def sort_key(kv: tuple) -> tuple:
        return tuple((v is None, isinstance(v, (int, float)),
                      v if isinstance(v, (int, float)) else rank.get(v, str(v)))
                     for v in kv[0])  # fmt: skip

    groups = sorted(members.items(), key=sort_key)
    finals = {k: np.array([_final(r.r_ex, final_window) for r in rs]) for k, rs in groups}
    # batches to each threshold (inf: never) and the last batch (where such a run is censored)
    reaches = {k: {t: np.array([first_reach(r.r_ex, t, smooth) for r in rs]) for t in thresholds}
               for k, rs in groups}  # fmt: skip
    lasts = {k: np.array([float(len(r.r_ex)) for r in rs]) for k, rs in groups}
    gamma_at = cell_axes.index("gamma") if "gamma" in cell_axes else None

    def reference(key: tuple) -> tuple | None:
        if gamma_at is None:
            return None
        ref = list(key)
        ref[gamma_at] = 0.0
        if tuple(ref) in finals:
            return tuple(ref)
        if irf_at is not None:
            ref[irf_at] = None
            if tuple(ref) in finals:
                return tuple(ref)
        return None

    rows = []
    for key, rs in groups:
        x = finals[key]
        reach = reaches[key]
        row = dict(zip(cell_axes, [list(v) if isinstance(v, tuple) else v for v in key],
                       strict=True))  # fmt: skip
        row.update(
            n_runs=len(rs), r_ex_final_mean=float(x.mean()), r_ex_final_median=float(np.median(x)),
            ci95=list(bootstrap_ci(x, np.mean, n_boot, seed)),
            batches_to={t: _not_reached_nan(median_inf(v)) for t, v in reach.items()},
            batches_to_ci95={t: list(bootstrap_ci(v, median_inf, n_boot, seed,
                                                  method="inverted_cdf"))
                             for t, v in reach.items()},
            n_reached={t: int(np.isfinite(v).sum()) for t, v in reach.items()},
        )  # fmt: skip
        gamma = key[gamma_at] if gamma_at is not None else None
        ref = reference(key) if gamma is not None and gamma != 0 else None
        if ref is not None:
            row.update(p_value=_mwu(x, finals[ref]), effect_size=cliffs_delta(x, finals[ref]),
                       n_reference=len(finals[ref]),
                       p_logrank={t: logrank_p(reach[t], lasts[key], reaches[ref][t], lasts[ref])
                                  for t in thresholds})  # fmt: skip
        else:
            row.update(p_value=math.nan, effect_size=math.nan, n_reference=0,
                       p_logrank={t: math.nan for t in thresholds})  # fmt: skip
        rows.append(row)
    columns = [*cell_axes, "n_runs", "r_ex_final_mean", "r_ex_final_median", "ci95",
               "batches_to", "batches_to_ci95", "n_reached", "p_logrank", "p_logrank_holm",
               "p_value", "p_holm", "effect_size", "n_reference"]  # fmt: skip
    df = pd.DataFrame(rows, columns=columns)
    df["p_holm"] = math.nan
    tested = df["p_value"].notna().to_numpy()
    if tested.any():
        df.loc[tested, "p_holm"] = holm(df.loc[tested, "p_value"].to_numpy(dtype=float))
    # Holm over the tested cells, per threshold (a family per threshold, as per p_value)
    adj_lr = [dict.fromkeys(thresholds, math.nan) for _ in range(len(df))]
    at = np.flatnonzero(tested)
    for t in thresholds:
        if at.size:
            adjusted = holm([df["p_logrank"].iloc[i][t] for i in at])
            for i, a in zip(at, adjusted, strict=True):
                adj_lr[i][t] = float(a)
    df["p_logrank_holm"] = adj_lr
    df.attrs["thresholds"] = tuple(thresholds)
    df.attrs["smooth"] = smooth
    df.attrs["final_window"] = final_window
    return df


def tables(
    directory: str | Path, final_window: float = 0.1, thresholds: Iterable[float] | None = None,
    smooth: int = 50, n_boot: int = 2000, seed: int = 0,
) -> tuple[Any, Any, list[Record]]:  # fmt: skip
    """(:func:`results`, :func:`cells`, the records) from one reading of the folder."""
    fw = _check_window(final_window)
    smooth = _check_smooth(smooth)
    records = load_records(directory)
    axes = sweep_axes(directory, records)
    ts = _thresholds(records, thresholds)
    return (
        _runs_frame(records, axes, fw, ts, smooth),
        _cells_frame(records, axes, fw, ts, smooth, n_boot, seed),
        records,
    )


def cells(
    directory: str | Path, final_window: float = 0.1, thresholds: Iterable[float] | None = None,
    smooth: int = 50, n_boot: int = 2000, seed: int = 0,
) -> Any:  # fmt: skip
    """One row per grid cell (the grid values less the seed), complete runs only.

    Parameters
    ----------
    directory : the results folder.
    final_window : fraction of the last batches whose mean R_ex is ``r_ex_final``.
    thresholds : R_ex levels for ``batches_to``; default the task's
        ``thresholds`` (cart-pole 1000, hexapod-rescue 5 and 20).
    smooth : window (batches) of the trailing moving mean for ``batches_to``.
    n_boot, seed : bootstrap resamples and their seed (for ``ci95``).

    Returns
    -------
    pandas.DataFrame with the grid values, n_runs, r_ex_final_mean,
    r_ex_final_median, ci95 ([lo, hi] of the mean), batches_to (threshold ->
    median first batch, NaN where not reached by more than half the runs),
    n_reached (threshold -> runs that reach it), p_logrank and p_logrank_holm
    (threshold -> log-rank p-value against gamma = 0, raw and Holm-adjusted),
    p_value, p_holm, effect_size (see the module docstring), and the extras
    batches_to_ci95 (bootstrap interval of that median; inf where the
    resampled median is not reached) and n_reference (runs of the gamma = 0
    cell compared against).
    """
    return tables(directory, final_window, thresholds, smooth, n_boot, seed)[1]


# -- output -----------------------------------------------------------------------


def _clean(value: Any) -> Any:
    if isinstance(value, dict):
        return {(f"{k:g}" if isinstance(k, float) else str(k)): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_clean(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def to_json(runs: Any, cells_df: Any) -> dict[str, list[dict[str, Any]]]:
    """``{"runs": [...], "cells": [...]}``: each run with its grid values and
    :data:`RUN_KEYS`; each cell with its grid values and :data:`CELL_KEYS`.
    Per-threshold values are objects keyed by the threshold as text
    (``"1000"``); NaN and inf become None (JSON null)."""
    run_axes = [c for c in runs.columns if c not in (*RUN_KEYS, "wall_time")]
    cell_axes = [c for c in cells_df.columns if c not in (*CELL_KEYS, *_CELL_EXTRAS)]
    out_runs = [_clean({k: row[k] for k in (*RUN_KEYS[:1], *run_axes, *RUN_KEYS[1:])})
                for row in runs.to_dict("records")]  # fmt: skip
    out_cells = [_clean({k: row[k] for k in (*cell_axes, *CELL_KEYS)})
                 for row in cells_df.to_dict("records")]  # fmt: skip
    return {"runs": out_runs, "cells": out_cells}


def _fmt(v: float, digits: int = 0) -> str:
    return "-" if v is None or not math.isfinite(v) else f"{v:.{digits}f}"


def _fmt_p(p: float) -> str:
    if p is None or not math.isfinite(p):
        return "-"
    return f"{p:.2g}" if p >= 1e-3 else f"{p:.1e}"


def cell_table(cells_df: Any, markdown: bool = False) -> str:
    """The cell table as aligned text (or a markdown table): grid values, runs,
    final R_ex (mean [95 % CI], median), per threshold how many runs reach it,
    the median batch and the log-rank p vs gamma = 0, then p (Mann-Whitney U of
    final R_ex vs gamma = 0), Holm's p and Cliff's delta."""
    thresholds = cells_df.attrs.get("thresholds", ())
    cell_axes = [c for c in cells_df.columns if c not in (*CELL_KEYS, *_CELL_EXTRAS)]
    head = [*cell_axes, "runs", "R_ex final mean [95% CI]", "median"]
    for t in thresholds:
        head += [f"reached {t:g}", f"batches to {t:g}", f"p log-rank {t:g}"]
    head += ["p vs gamma=0", "p Holm", "Cliff's delta"]
    rows = []
    for r in cells_df.to_dict("records"):
        line = []
        for a in cell_axes:
            v = r[a]
            if a == "gamma" and isinstance(v, (int, float)):
                line.append(f"{100 * v:g} %")
            else:
                line.append("-" if v is None else (",".join(v) if isinstance(v, list) else str(v)))
        lo, hi = r["ci95"]
        line += [str(r["n_runs"]),
                 f"{_fmt(r['r_ex_final_mean'])} [{_fmt(lo)}, {_fmt(hi)}]",
                 _fmt(r["r_ex_final_median"])]  # fmt: skip
        for t in thresholds:
            line += [
                f"{r['n_reached'][t]}/{r['n_runs']}",
                _fmt(r["batches_to"][t]),
                _fmt_p(r["p_logrank"][t]),
            ]
        line += [_fmt_p(r["p_value"]), _fmt_p(r["p_holm"]), _fmt(r["effect_size"], 2)]
        rows.append(line)
    if markdown:
        out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        out += ["| " + " | ".join(r) + " |" for r in rows]
        return "\n".join(out)
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h)
              for i, h in enumerate(head)]  # fmt: skip
    fmt = "  ".join(f"{{:>{w}}}" for w in widths)
    return "\n".join([fmt.format(*head)] + [fmt.format(*r) for r in rows])


def table_notes(cells_df: Any, runs: Any | None = None) -> str:
    """What the columns of :func:`cell_table` are, and which runs it counts."""
    smooth = cells_df.attrs.get("smooth", "?")
    fw = cells_df.attrs.get("final_window", 0.1)
    m = int(cells_df["p_value"].notna().sum()) if len(cells_df) else 0
    lines = []
    if runs is not None:
        n, done = len(runs), int(runs["complete"].sum())
        lines.append(f"{done} complete runs of {n} in the folder (incomplete ones not counted).")
    lines.append(
        f"R_ex final: mean R_ex over the last {100 * fw:g} % of a run's batches; CI: percentile "
        "bootstrap of the mean over runs. reached t: runs whose "
        f"{smooth}-batch moving mean of R_ex reaches t; batches to t: the median first batch "
        "('-': not reached by more than half of the runs); p log-rank t: two-sided log-rank "
        "test of the batches to t against the gamma = 0 cell, a run that never reaches t "
        "censored at its last batch."
    )
    if m:
        lines.append(
            "p: two-sided Mann-Whitney U of final R_ex against the gamma = 0 cell with the same "
            f"other grid values; p Holm: Holm-adjusted over the {m} tested gamma > 0 cells; "
            "Cliff's delta: P(X > Y) - P(X < Y), X a run of the cell, Y one at gamma = 0."
        )
    else:
        lines.append("p, p Holm, Cliff's delta: no gamma = 0 cell to compare with (yet).")
    return "\n".join(lines)


def small_cells(cells_df: Any, min_runs: int = MIN_RUNS) -> str | None:
    """One line naming the cells with fewer than ``min_runs`` runs (None if there are none):
    their bootstrap intervals and p-values rest on too few runs to be read."""
    if len(cells_df) == 0:
        return None
    cell_axes = [c for c in cells_df.columns if c not in (*CELL_KEYS, *_CELL_EXTRAS)]
    few = []
    for r in cells_df.to_dict("records"):
        if r["n_runs"] < min_runs:
            vals = []
            for a in cell_axes:
                v = r[a]
                if a == "gamma" and isinstance(v, (int, float)):
                    v = f"{100 * v:g} %"
                elif isinstance(v, list):
                    v = ",".join(map(str, v))
                vals.append(f"{a}={v}")
            few.append(f"{' '.join(vals)} ({r['n_runs']})")
    if not few:
        return None
    shown = "; ".join(few[:6]) + (f"; and {len(few) - 6} more" if len(few) > 6 else "")
    return (f"{len(few)} of {len(cells_df)} cells have fewer than {min_runs} runs, so their "
            f"CIs and p-values are unreliable: {shown}")  # fmt: skip
