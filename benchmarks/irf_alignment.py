"""Does the IRF reward what the task rewards? R_in against R_ex over the gamma = 0 runs.

A gamma = 0 run learns from R_ex alone and only logs R_in (of every IRF of its
sweep), so its final R_in describes the behaviour it learned without pulling
on it. Over a folder's gamma = 0 runs, per IRF: Spearman's rank correlation
rho between the final R_ex and the final R_in (means over the last 10 % of the
batches, as ``experiments.results``), its two-sided p-value, and the mean final
R_in of the runs whose final R_ex reaches the threshold (cart-pole: 1000, swung
up and balanced), of those between ``low`` and it, and of those below ``low``
(cart-pole: 10, the pole left hanging; a turning pole earns 200-600). A negative
rho says the IRF pays most for the behaviour the task has to leave, so adding it
with gamma > 0 pulls against the task (Zahedi, Martius & Ay 2013, Discussion: the cart-pole task
"contradicted the maximisation of the entropy and PI", not measured there).

Run:  python benchmarks/irf_alignment.py /work/runs/cartpole-B-wrapped
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from infomotiv.experiments.results import Record, final_mean, load_records


def alignment(records: list[Record], threshold: float = 1000.0, low: float = 10.0) -> list[dict]:
    """One row per IRF logged by the complete gamma = 0 runs among ``records`` (rho NaN
    where R_ex or R_in is constant over them); R_in means of the runs with final R_ex
    >= ``threshold``, in [``low``, ``threshold``) and < ``low`` (NaN where none)."""
    from scipy.stats import spearmanr

    runs = [r for r in records if r.complete and r.config["gamma"] == 0]
    if not runs:
        return []

    # the final window of the cell tables (experiments.cells)
    r_ex = np.array([final_mean(r.r_ex) for r in runs])
    reached = r_ex >= threshold
    below = r_ex < low
    between = ~reached & ~below
    rows = []
    for irf in sorted(set.intersection(*(set(r.r_in) for r in runs)) - {None}):
        r_in = np.array([final_mean(r.r_in[irf]) for r in runs])
        rho, p = spearmanr(r_ex, r_in) if np.ptp(r_ex) and np.ptp(r_in) else (math.nan, math.nan)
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


def table(rows: list[dict]) -> str:
    """The markdown table of :func:`alignment`'s rows."""
    lines = [
        "| IRF | gamma = 0 runs | Spearman rho (final R_ex, final R_in) | p | "
        "runs with final R_ex >= t | their mean final R_in | the others' "
        "| final R_ex in [l, t): runs, mean final R_in | final R_ex < l: runs, mean final R_in |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        rho, p = ("-", "-") if math.isnan(r["rho"]) else (f"{r['rho']:+.2f}", f"{r['p']:.2g}")
        lines.append(
            f"| {r['irf']} | {r['runs']} | {rho} | {p} | "
            f"{r['n_reached']} (t = {r['threshold']:g}) | {_f(r['r_in_reached'])} | "
            f"{_f(r['r_in_others'])} | {r['n_between']}: {_f(r['r_in_between'])} | "
            f"{r['n_below']} (l = {r['low']:g}): {_f(r['r_in_below'])} |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("directory", type=Path)
    ap.add_argument("--threshold", type=float, default=1000.0)
    args = ap.parse_args()
    print(table(alignment(load_records(args.directory, complete_only=True), args.threshold)))


if __name__ == "__main__":
    main()
