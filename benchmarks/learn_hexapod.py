"""Reduced-scale PGPE learning curves on the hexapod tasks, gamma = 0 vs 1 %.

The paper's set-up (sections "Hexapod locomotion" / "self-rescue") at a smaller
scale: PGPE with the task's ``paper_pgpe`` settings (locomotion: sigma_init 2,
alpha 0.1, 2 rollouts per batch = 4 episodes; rescue: sigma_init 2, alpha 0.5,
alpha_sigma 0.05, 1 rollout = 2 episodes), reward
R = R_ex + beta(gamma) R_PI with beta = gamma * task.reward_scale and R_PI the
pairwise approximation over the 12 joint-angle sensors, n = 20 pairs, each
PI_u on 10 x 10 bins of the joint angles scaled to [-1, 1] by the joint
limits and normalised by its bound log2(10^2) (so R_PI <= 20).
Reduced: T = ``--horizon`` control steps (locomotion default 300 = 30 s instead
of 100 s; rescue default the paper's 1250), ``--batches`` batches (default 60;
paper 250 / 5000+), ``--seeds`` runs per gamma.

Writes a markdown table and a PNG of the mean curves (atomically). Run:
``python benchmarks/learn_hexapod.py --batches 250 --seeds 3 --out docs/hexapod_learning``,
``python benchmarks/learn_hexapod.py --task hexapod-rescue --wall-height 0 --batches 300
--seeds 2 --out docs/hexapod_rescue_learning``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from infomotiv import estimators, learners, tasks
from infomotiv._io import atomic_write, write_text


def run(gamma: float, seed: int, task_name: str, task_params: dict, batches: int) -> dict:
    task = tasks.get(task_name, **task_params)
    lo, hi = task.sensor_ranges[:12].T
    est = estimators.get(
        "pairwise", estimator="binned", pairs=20, seed=seed, bins=10, range=(-1.0, 1.0)
    )
    bound = math.log2(10**2)
    beta = gamma * task.reward_scale
    # the paper's settings for this task (sigma_init, alpha, alpha_sigma, rollouts)
    pgpe = learners.get("pgpe", n_params=task.n_params, seed=seed, **task.paper_pgpe)
    r_ex_curve, r_pi_curve = [], []
    for _ in range(batches):
        thetas = pgpe.ask()
        eps = task.evaluate_batch(thetas)
        r_ex = np.array([ep.r_ex for ep in eps])
        # the IRF is recorded for gamma = 0 too (it then only is not rewarded)
        r_pi = np.array(
            [
                est.predictive_information(2 * (ep.sensors[:, :12] - lo) / (hi - lo) - 1) / bound
                for ep in eps
            ]
        )
        pgpe.tell(r_ex + beta * r_pi)
        r_ex_curve.append(r_ex.mean())
        r_pi_curve.append(r_pi.mean())
    return {"r_ex": np.array(r_ex_curve), "r_pi": np.array(r_pi_curve)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="hexapod-locomotion")
    ap.add_argument("--wall-height", type=float, help="hexapod-rescue only")
    ap.add_argument("--horizon", type=int, help="default: 300 (locomotion), 1250 (rescue)")
    ap.add_argument("--batches", type=int, default=60)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.0, 0.01])
    ap.add_argument("--out", default="docs/hexapod_learning")
    args = ap.parse_args()
    params = {"horizon": args.horizon or (300 if args.task.endswith("locomotion") else 1250)}
    if args.wall_height is not None:
        params["wall_height"] = args.wall_height
    t0 = time.perf_counter()
    curves = {
        g: [run(g, s, args.task, params, args.batches) for s in range(args.seeds)]
        for g in args.gammas
    }
    wall = time.perf_counter() - t0
    marks = sorted({0, args.batches // 4, args.batches // 2, args.batches - 1})
    lines = [
        f"{args.task} {params}, {args.batches} batches, "
        f"{args.seeds} seeds per gamma, wall time {wall:.0f} s; mean +- std over seeds of "
        "the 10-batch mean reward\n",
        "| gamma | "
        + " | ".join(f"R_ex, batches {max(1, b - 8)}-{b + 1}" for b in marks)
        + " | R_PI, last 10 |",
        "|---|" + "---:|" * (len(marks) + 1),
    ]
    for g, runs in curves.items():
        ex = np.array([r["r_ex"] for r in runs])
        pi = np.array([r["r_pi"] for r in runs])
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
        for ax, key in zip(axes, ("r_ex", "r_pi"), strict=True):
            arr = np.array([r[key] for r in runs])
            x = np.arange(1, arr.shape[1] + 1)
            ax.plot(x, arr.mean(0), label=f"gamma = {g:g}")
            ax.fill_between(x, arr.mean(0) - arr.std(0), arr.mean(0) + arr.std(0), alpha=0.2)
    axes[0].set(xlabel="batch", ylabel="R_ex (m)", title="extrinsic reward")
    axes[1].set(xlabel="batch", ylabel="R_PI (normalised, sum of 20)", title="pairwise PI")
    axes[0].legend()
    fig.tight_layout()
    atomic_write(args.out + ".png", lambda f: fig.savefig(f, format="png"))


if __name__ == "__main__":
    main()
