"""Reduced-scale PGPE learning curves on the hexapod tasks, gamma = 0 vs 1 %.

The paper's set-up (sections "Hexapod locomotion" / "self-rescue") at a smaller
scale: PGPE with the task's ``paper_pgpe`` settings (locomotion: sigma_init 2,
alpha 0.1, 2 rollouts per batch = 4 episodes; rescue: sigma_init 2, alpha 0.5,
alpha_sigma 0.05, 1 rollout = 2 episodes), reward
R = R_ex + beta(gamma) R_PI with beta = gamma * task.reward_scale and R_PI the
task's default IRF in :func:`infomotiv.experiments.run`: the pairwise
approximation over the 12 joint-angle sensors, n = 20 pairs, each PI_u on
binned joint angles mapped to [-1, 1] by the joint limits (locomotion: 5 bins,
Chao-Shen corrected, the plain sum in bits as in the paper; rescue: 10 x 10
bins, the sum divided by the sum of the pairs' bounds 20 log(10^2)). The
runs are one :func:`infomotiv.experiments.sweep` (``--jobs`` processes,
resumable in ``--results``).
Reduced: T = ``--horizon`` (locomotion default the paper's 1000 iterations =
10 s; rescue default the paper's 1250 control steps), ``--batches`` batches (default 60;
paper 250 / 5000+), ``--seeds`` runs per gamma.

Writes a markdown table and a PNG of the mean curves (atomically). Run:
``python benchmarks/learn_hexapod.py --batches 250 --seeds 3 --out docs/hexapod_learning``,
``python benchmarks/learn_hexapod.py --task hexapod-rescue --wall-height 0 --batches 300
--seeds 2 --out docs/hexapod_rescue_learning``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from infomotiv import experiments
from infomotiv._io import atomic_write, write_text


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="hexapod-locomotion")
    ap.add_argument("--wall-height", type=float, help="hexapod-rescue only")
    ap.add_argument("--horizon", type=int, help="default: 1000 (locomotion), 1250 (rescue)")
    ap.add_argument("--batches", type=int, default=60)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.0, 0.01])
    ap.add_argument("--out", default="docs/hexapod_learning")
    ap.add_argument("--results", default="results/learn_hexapod")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    params = {"horizon": args.horizon or (1000 if args.task.endswith("locomotion") else 1250)}
    if args.wall_height is not None:
        params["wall_height"] = args.wall_height
    t0 = time.perf_counter()
    configs = experiments.grid(task=args.task, irf="pi", gamma=list(args.gammas),
                               seed=range(args.seeds), batches=args.batches,
                               task_params=params, save_every=args.batches)  # fmt: skip
    results = experiments.sweep(args.results, configs=configs, n_jobs=args.jobs)
    wall = time.perf_counter() - t0
    curves: dict[float, list] = {}
    for res in results:
        curves.setdefault(res.config["gamma"], []).append(res)
    marks = sorted({0, args.batches // 4, args.batches // 2, args.batches - 1})
    lines = [
        f"{args.task} {params}, {args.batches} batches, "
        "R_PI: the task's default pairwise IRF, "
        f"{args.seeds} seeds per gamma, wall time {wall:.0f} s; mean +- std over seeds of "
        "the 10-batch mean reward\n",
        "| gamma | "
        + " | ".join(f"R_ex, batches {max(1, b - 8)}-{b + 1}" for b in marks)
        + " | R_PI, last 10 |",
        "|---|" + "---:|" * (len(marks) + 1),
    ]
    for g, runs in curves.items():
        ex = np.array([r.r_ex for r in runs])
        pi = np.array([r.r_in for r in runs])
        # mean over the 10 batches up to the mark (single batches are 4 episodes)
        win = [ex[:, max(0, b - 9) : b + 1].mean(1) for b in marks]
        cells = [f"{w.mean():.2f} +- {w.std():.2f}" for w in win]
        lines.append(f"| {g:g} | " + " | ".join(cells) + f" | {pi[:, -10:].mean():.2f} |")
    table = "\n".join(lines) + "\n"
    print(table)
    write_text(args.out + ".md", table)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    for g, runs in curves.items():
        for ax, key in zip(axes, ("r_ex", "r_in"), strict=True):
            arr = np.array([getattr(r, key) for r in runs])
            x = np.arange(1, arr.shape[1] + 1)
            ax.plot(x, arr.mean(0), label=f"gamma = {g:g}")
            ax.fill_between(x, arr.mean(0) - arr.std(0), arr.mean(0) + arr.std(0), alpha=0.2)
    axes[0].set(xlabel="batch", ylabel="R_ex (m)", title="extrinsic reward")
    axes[1].set(xlabel="batch", ylabel="R_PI (sum of 20 pairs / its bound)", title="pairwise PI")
    axes[0].legend()
    fig.tight_layout()
    atomic_write(args.out + ".png", lambda f: fig.savefig(f, format="png"))


if __name__ == "__main__":
    main()
