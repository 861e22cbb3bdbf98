"""Batches until R_ex reaches 5 and 20 m in the self-rescue task, gamma = 0 vs 1 %.

The paper (section "Hexapod self-rescue") compares gamma = 0 and 1 % by the
number of batches until R_ex reaches 5 m and 20 m: 500 vs 250 (h = 0),
1100 vs 350 (h = 0.1), 5000 vs 1000 (h = 0.2), over 30 runs. Here: one
:func:`infomotiv.experiments.sweep` of ``experiments.run`` on
"hexapod-rescue" with the task's defaults (PGPE with the paper's settings,
IRF = the task's pairwise PI), ``--seeds`` runs per (h, gamma) and
``--batches`` batches each. Batches-to-threshold of one run: the first batch
b at which the trailing moving mean of R_ex over ``--window`` batches
(batches b - window + 1 .. b) reaches the threshold; a run that never gets
there counts as > ``--batches``. The table gives the median over runs (a
censored median "> B" when half of them or more did not get there) and how
many runs reached it. The best controller of all runs per wall height is
saved as ``<out>_h<h>_best.npy`` (for ``infomotiv render``).

Run: ``nice -n 5 python benchmarks/rescue_thresholds.py --wall-heights 0 0.1
--seeds 3 2 --batches 150 --out docs/hexapod_rescue_thresholds``; the paper's
scale: ``--wall-heights 0 0.1 0.2 --gammas 0 0.0005 0.01 0.05 0.25 --seeds 30
--batches 5000 7000 35000 --engine dask``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from infomotiv import experiments
from infomotiv._io import atomic_write, write_text

#: the paper's batches to reach R_ex = 5 (gamma = 0 %, gamma = 1 %)
PAPER = {0.0: (500, 250), 0.1: (1100, 350), 0.2: (5000, 1000)}


def batches_to(r_ex: np.ndarray, threshold: float, window: int) -> float:
    """First batch (1-based) whose trailing ``window``-batch mean of R_ex reaches threshold."""
    r = np.asarray(r_ex, dtype=float)
    if r.size < window:
        return np.inf
    mean = np.convolve(r, np.ones(window) / window, mode="valid")  # mean[k]: batches k..k+w-1
    hit = np.flatnonzero(mean >= threshold)
    return float(hit[0] + window) if hit.size else np.inf


def median_cell(values: list[float], batches: int) -> str:
    v = np.sort(np.asarray(values))
    med = float(np.median(v))
    reached = int(np.isfinite(v).sum())
    if not np.isfinite(med):
        return f"> {batches} ({reached}/{v.size})"
    return f"{med:.0f} ({reached}/{v.size})"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--wall-heights", type=float, nargs="+", default=[0.0, 0.1])
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.0, 0.01])
    ap.add_argument("--seeds", type=int, nargs="+", default=[3],
                    help="runs per (h, gamma); one number, or one per wall height")  # fmt: skip
    ap.add_argument("--batches", type=int, nargs="+", default=[150],
                    help="batches per run; one number, or one per wall height")  # fmt: skip
    ap.add_argument("--engine", default="joblib", help="experiments.sweep engine (dask: cluster)")
    ap.add_argument("--window", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--results", default="results/rescue_thresholds")
    ap.add_argument("--out", default="docs/hexapod_rescue_thresholds")
    args = ap.parse_args()
    nh = len(args.wall_heights)
    seeds = args.seeds * nh if len(args.seeds) == 1 else args.seeds
    nbatch = args.batches * nh if len(args.batches) == 1 else args.batches
    if len(seeds) != nh or len(nbatch) != nh:
        raise SystemExit("--seeds, --batches: one number, or one per wall height")
    configs = []
    for h, n, nb in zip(args.wall_heights, seeds, nbatch, strict=True):
        # seed outermost: the gammas of one seed run side by side
        configs += experiments.grid(task="hexapod-rescue", irf="pi", seed=range(n),
                                    gamma=list(args.gammas), batches=nb,
                                    task_params={"wall_height": h}, save_every=25)  # fmt: skip
    t0 = time.perf_counter()
    results = experiments.sweep(args.results, configs=configs, engine=args.engine, n_jobs=args.jobs)
    wall = time.perf_counter() - t0
    cpu = sum(r.wall_time for r in results)
    lines = [
        f"hexapod-rescue, {dict(zip(args.wall_heights, seeds, strict=True))} seeds per "
        f"(h, gamma) by h, {dict(zip(args.wall_heights, nbatch, strict=True))} batches by h, "
        f"moving mean over {args.window} batches; sweep wall time {wall:.0f} s, "
        f"run time summed over runs {cpu:.0f} s\n",
        "| h (m) | gamma | batches to R_ex = 5 | batches to R_ex = 20 | R_ex, last 10 batches "
        "| best R_ex | paper, batches to 5 |",
        "|---|---|---:|---:|---:|---:|---|",
    ]
    for h in args.wall_heights:
        best = None
        for g in args.gammas:
            runs = [
                r for r in results
                if r.config["gamma"] == g and r.config["task_params"]["wall_height"] == h
            ]  # fmt: skip
            nb = int(runs[0].config["batches"])
            to5 = [batches_to(r.r_ex, 5.0, args.window) for r in runs]
            to20 = [batches_to(r.r_ex, 20.0, args.window) for r in runs]
            last = np.array([r.r_ex[-10:].mean() for r in runs])
            top = max(runs, key=lambda r: r.best_r_ex)
            if best is None or top.best_r_ex > best.best_r_ex:
                best = top
            paper = PAPER.get(h)
            pcell = "" if paper is None else f"{paper[0] if g == 0 else paper[1]} (gamma {g:g})"
            if paper is not None and g not in (0.0, 0.01):
                pcell = ""
            lines.append(
                f"| {h:g} | {g:g} | {median_cell(to5, nb)} "
                f"| {median_cell(to20, nb)} | {last.mean():.1f} +- {last.std():.1f} "
                f"| {top.best_r_ex:.1f} | {pcell} |"
            )
        path = f"{args.out}_h{h:g}_best.npy"
        atomic_write(path, lambda f, th=best.best_theta: np.save(f, th))
        print(f"h = {h:g}: best R_ex {best.best_r_ex:.2f} (gamma {best.config['gamma']:g}, "
              f"seed {best.config['seed']}) -> {path}")  # fmt: skip
    table = "\n".join(lines) + "\n"
    print(table)
    write_text(args.out + ".md", table)


if __name__ == "__main__":
    main()
