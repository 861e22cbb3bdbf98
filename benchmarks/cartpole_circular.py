"""Cart-pole sensitivity to circular binning of the wrapped pole angle (issue 12).

The sensor is theta wrapped to (-pi, pi], mapped to [-1, 1] and binned in 30
bins over (-1, 1) (the runs' default). The hanging pole sits on the wrap point,
so a small wobble about theta = pi alternates between the first and the last
bin. ``circular=True`` places the wrap point in the middle of one bin instead.
Controller B, wrapped angle input, paper PGPE settings; gamma = 0 (learns from
R_ex alone, the same runs for either binning) and gamma = 1.25 % for the PI and
the entropy IRF, each with the default binning and with ``circular=True``.

Run:  nice -n 5 python benchmarks/cartpole_circular.py --seeds 20 --batches 3000
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from infomotiv import experiments

SETTINGS = [  # (label, irf, gamma, circular)
    ("-", "pi", 0.0, False),
    ("pi", "pi", 0.0125, False),
    ("pi", "pi", 0.0125, True),
    ("entropy", "entropy", 0.0125, False),
    ("entropy", "entropy", 0.0125, True),
]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--batches", type=int, default=3000)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", default="results/cartpole_circular")
    args = ap.parse_args()
    configs = []
    for _, irf, g, circ in SETTINGS:
        for s in range(args.seeds):
            configs.append({
                "irf": irf, "gamma": g, "seed": s, "batches": args.batches,
                "save_every": args.batches, "task_params": {"controller": "B"},
                # off: today's default configuration, unchanged (no circular key)
                "estimator_params": {"circular": True} if circ else {},
            })  # fmt: skip
    t0 = time.perf_counter()
    results = experiments.sweep(args.out, configs=configs, n_jobs=args.jobs, progress=False)
    wall = time.perf_counter() - t0
    B = args.batches
    marks = [b for b in (100, 500, 1000, 2000, 5000) if b < B] + [B]
    w = max(1, B // 20)
    print(f"controller B, wrapped angle, {args.seeds} seeds (0-{args.seeds - 1}) x {B} batches, "
          f"wall {wall:.0f} s with {args.jobs} job(s)\n")  # fmt: skip
    head = " | ".join(f"R_ex @ {b}" for b in marks)
    print(f"| IRF | gamma | circular | {head} | median @ {B} | seeds > 1000 | R_in @ {B} |")
    print("|---|---|---|" + "---|" * len(marks) + "---|---|---|")
    for i, (label, _, g, circ) in enumerate(SETTINGS):
        runs = results[i * args.seeds : (i + 1) * args.seeds]
        ex = np.array([r.r_ex for r in runs])
        rin = np.array([r.r_in for r in runs])
        cells = []
        for b in marks:
            v = ex[:, max(0, b - w) : b].mean(axis=1)
            cells.append(f"{v.mean():.0f} +- {v.std(ddof=1) / np.sqrt(len(v)):.0f}")
        hit = int((ex.max(axis=1) > 1000).sum())
        med = np.median(ex[:, B - w :].mean(axis=1))
        r_in = rin[:, B - w :].mean(axis=1)
        circ_s = "-" if g == 0 else ("yes" if circ else "no")
        print(
            f"| {label} | {100 * g:g} % | {circ_s} | " + " | ".join(cells)
            + f" | {med:.0f} | {hit} | {r_in.mean():.3f} |"
        )  # fmt: skip
    Path(args.out).mkdir(parents=True, exist_ok=True)


if __name__ == "__main__":
    main()
