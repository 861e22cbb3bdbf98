"""Reduced-scale version of the paper's cart-pole figure (controller B).

For irf in {pi, entropy} and gamma in {0, 1.25, 2.5, 3.75, 5} % (gamma = 0
learns from R_ex alone; its R_in is only logged), ``--seeds`` runs of
``--batches`` PGPE batches each, with the paper's PGPE settings, through
:func:`infomotiv.experiments.run`. The runs are one
:func:`infomotiv.experiments.sweep` (joblib processes); each run's record is
written to ``--out`` (``<run_id>.npz/.json``, content-addressed) and runs
already there are loaded instead of recomputed, so an interrupted sweep
resumes.

Writes a PNG (mean R_ex and R_in over seeds per batch, smoothed, with the
inter-quartile range shaded) and prints a markdown table of R_ex at a few
batches (mean +- standard error over seeds, and how many seeds reached
R_ex > 1000 at least once in a batch mean).

Run:  python benchmarks/figure_cartpole.py --seeds 10 --batches 2000 \
          --angle-input wrapped --png docs/img/cartpole_B_wrapped.png
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from infomotiv import experiments

GAMMAS = (0.0, 0.0125, 0.025, 0.0375, 0.05)


def settings() -> list[tuple[str, float]]:
    # gamma = 0 runs once per IRF: the same learning (R = R_ex), but R_in logged
    return [(irf, g) for irf in ("pi", "entropy") for g in GAMMAS]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--batches", type=int, default=2000)
    ap.add_argument("--angle-input", default="wrapped")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="results/figure_cartpole")
    ap.add_argument("--png", default=None)
    args = ap.parse_args()
    out = Path(args.out) / args.angle_input
    t0 = time.perf_counter()
    configs = [
        {"irf": irf, "gamma": g, "seed": s, "batches": args.batches, "save_every": args.batches,
         "task_params": {"controller": "B", "angle_input": args.angle_input}}
        for irf, g in settings()
        for s in range(args.seeds)
    ]  # fmt: skip
    results = experiments.sweep(out, configs=configs, n_jobs=args.jobs)
    wall = time.perf_counter() - t0
    curves = experiments.plot.group_results(results, ("irf", "gamma"))

    marks = [b for b in (100, 500, 1000, 2000, 5000) if b < args.batches] + [args.batches]
    print(f"controller B, angle_input={args.angle_input}, {args.seeds} seeds x "
          f"{args.batches} batches, wall {wall:.0f} s with {args.jobs} jobs")  # fmt: skip
    print()
    head = " | ".join(f"R_ex @ {b}" for b in marks)
    print(f"| IRF | gamma | {head} | median @ {args.batches} | seeds with a batch mean > 1000 |")
    print("|---|---|" + "---|" * len(marks) + "---|---|")
    for (irf, g), runs in curves.items():
        ex = np.array([r.r_ex for r in runs])
        w = max(1, args.batches // 20)
        cells = []
        for b in marks:
            v = ex[:, max(0, b - w) : b].mean(axis=1)  # mean over the w batches before b
            cells.append(f"{v.mean():.0f} +- {v.std(ddof=1) / np.sqrt(len(v)):.0f}")
        hit = int((ex.max(axis=1) > 1000).sum())
        med = np.median(ex[:, max(0, args.batches - w) :].mean(axis=1))
        print(f"| {irf} | {100 * g:g} % | " + " | ".join(cells) + f" | {med:.0f} | {hit} |")

    if args.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
        w = max(1, args.batches // 50)
        x = np.arange(1, args.batches + 1)
        for col, irf in enumerate(("pi", "entropy")):
            for g in GAMMAS:
                runs = curves[(irf, g)]
                for row, metric in enumerate(("r_ex", "r_in")):
                    mean, q1, q3 = experiments.plot.curves(runs, metric, smooth=w)
                    ax = axes[row, col]
                    (line,) = ax.plot(x, mean, label=f"gamma = {100 * g:g} %")
                    ax.fill_between(x, q1, q3, color=line.get_color(), alpha=0.12)
            axes[0, col].set_title(f"IRF = {'PI' if irf == 'pi' else 'entropy'}")
            axes[0, col].set_ylabel("R_ex (mean over seeds)")
            axes[1, col].set_ylabel(f"R_in ({irf}, normalised)")
            axes[1, col].set_xlabel("batch")
        axes[0, 0].legend(fontsize=8)
        fig.suptitle(
            f"cart-pole swing-up, controller B, angle input {args.angle_input}: "
            f"{args.seeds} seeds x {args.batches} batches (shaded: inter-quartile range)"
        )
        fig.tight_layout()
        Path(args.png).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.png, dpi=90)
        print(f"\nfigure: {args.png}")


if __name__ == "__main__":
    main()
