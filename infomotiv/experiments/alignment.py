"""Does the IRF reward what the task rewards? R_in against R_ex over the gamma = 0 runs.

A gamma = 0 run learns from R_ex alone and only logs R_in (of every IRF of its
sweep), so its final R_in describes the behaviour it learned without pulling
on it. Over a folder's gamma = 0 runs, per IRF: Spearman's rank correlation
rho between the final R_ex and the final R_in (means over the last 10 % of the
batches, :func:`~.results.final_mean`), its two-sided p-value, and the mean
final R_in of the runs whose final R_ex reaches ``threshold`` (cart-pole: 1000,
swung up and balanced), of those between ``low`` and it, and of those below
``low`` (cart-pole: 10, the pole left hanging; a turning pole earns 200-600).
A negative rho says the IRF pays most for the behaviour the task has to leave,
so adding it with gamma > 0 pulls against the task (Zahedi, Martius & Ay 2013,
Discussion: the cart-pole task "contradicted the maximisation of the entropy
and PI", not measured there).

>>> from infomotiv.experiments import alignment, results
>>> rows = alignment.alignment(results.load_records("results/B"))   # doctest: +SKIP
>>> print(alignment.table(rows))                                     # doctest: +SKIP
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .results import Record, final_mean

__all__ = ["alignment", "table"]


def alignment(
    records: Sequence[Record], threshold: float | None = 1000.0, low: float | None = 10.0,
    final_window: float = 0.1,
) -> list[dict]:  # fmt: skip
    """One row per IRF logged by every complete gamma = 0 run among ``records``.

    rho and p are NaN where R_ex or R_in is constant over the runs; the R_in
    means of the runs with final R_ex >= ``threshold``, in [``low``,
    ``threshold``) and < ``low`` are NaN where there are none (``threshold`` or
    ``low`` None: no such split).
    """
    from scipy.stats import spearmanr

    runs = [r for r in records if r.complete and r.config.get("gamma") == 0]
    if not runs:
        return []
    r_ex = np.array([final_mean(r.r_ex, final_window) for r in runs])
    t = math.inf if threshold is None else float(threshold)
    lo = -math.inf if low is None else float(low)
    reached = r_ex >= t
    below = r_ex < lo
    between = ~reached & ~below
    rows = []
    for irf in sorted(set.intersection(*(set(r.r_in) for r in runs)) - {None}):
        r_in = np.array([final_mean(r.r_in[irf], final_window) for r in runs])
        if np.ptp(r_ex) and np.ptp(r_in):
            rho, p = spearmanr(r_ex, r_in)
        else:
            rho, p = math.nan, math.nan
        rows.append({
            "irf": irf, "runs": len(runs), "rho": float(rho), "p": float(p),
            "n_reached": int(reached.sum()), "threshold": threshold,
            "r_in_reached": _mean(r_in[reached]), "r_in_others": _mean(r_in[~reached]),
            "low": low, "n_between": int(between.sum()), "r_in_between": _mean(r_in[between]),
            "n_below": int(below.sum()), "r_in_below": _mean(r_in[below]),
        })  # fmt: skip
    return rows


def _mean(x: np.ndarray) -> float:
    return float(x.mean()) if x.size else math.nan


def _f(x: float) -> str:
    return "-" if math.isnan(x) else f"{x:.3f}"


def table(rows: Sequence[dict]) -> str:
    """The markdown table of :func:`alignment`'s rows."""
    split_t = any(r["threshold"] is not None for r in rows)
    split_l = any(r["low"] is not None for r in rows)
    head = "| IRF | gamma = 0 runs | Spearman rho (final R_ex, final R_in) | p |"
    sep = "|---|---:|---:|---:|"
    if split_t:
        head += " runs with final R_ex >= t | their mean final R_in | the others' |"
        sep += "---:|---:|---:|"
    if split_l:
        head += (" final R_ex in [l, t): runs, mean final R_in | final R_ex < l: runs, mean "
                 "final R_in |")  # fmt: skip
        sep += "---:|---:|"
    lines = [head, sep]
    for r in rows:
        rho = "-" if math.isnan(r["rho"]) else f"{r['rho']:+.2f}"
        p = "-" if math.isnan(r["p"]) else f"{r['p']:.2g}"
        line = f"| {r['irf']} | {r['runs']} | {rho} | {p} |"
        if split_t:
            line += (f" {r['n_reached']} (t = {r['threshold']:g}) | {_f(r['r_in_reached'])} | "
                     f"{_f(r['r_in_others'])} |")  # fmt: skip
        if split_l:
            line += (f" {r['n_between']}: {_f(r['r_in_between'])} | "
                     f"{r['n_below']} (l = {r['low']:g}): {_f(r['r_in_below'])} |")  # fmt: skip
        lines.append(line)
    return "\n".join(lines)
