"""Do learned rescue gaits go as far at half the physics timestep?

The speed-up of issue 11 runs the physics at LpzRobots' own 0.01 s step
(``odeconfig.cpp`` simstepsize) instead of the old model's 0.005 s. This
script takes the best controller of every run of a
``benchmarks/rescue_thresholds.py`` sweep, evaluates it with the task as it
is and with the timestep halved (0.005 s, 4 physics steps per 0.02 s control
step, same servos updated every step), for ``--noise-seeds`` sensor-noise
seeds each, and compares the change of R_ex with the spread of R_ex between
the runs (the seed spread). Run:
``nice -n 5 python benchmarks/rescue_timestep_check.py --results results/rescue_thresholds``.
"""

from __future__ import annotations

import argparse
import glob
import json

import numpy as np

from infomotiv import tasks
from infomotiv.tasks import hexapod_models as hm


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", default="results/rescue_thresholds")
    ap.add_argument("--noise-seeds", type=int, default=3)
    args = ap.parse_args()
    runs = []
    for path in sorted(glob.glob(f"{args.results}/*.json")):
        meta = json.load(open(path))
        if meta.get("batches_done") != meta["config"]["batches"]:
            continue
        z = np.load(path[:-5] + ".npz")
        runs.append((meta["config"], z["best_theta"]))
    by_h: dict[float, list] = {}
    base_dt = hm.RESCUE["timestep"]
    for cfg, theta in runs:
        h = cfg["task_params"]["wall_height"]
        r = {}
        for dt in (base_dt, base_dt / 2):
            hm.RESCUE["timestep"] = dt
            try:
                task = tasks.get("hexapod-rescue", wall_height=h)
            finally:
                hm.RESCUE["timestep"] = base_dt
            r[dt] = np.mean([task.evaluate(theta, seed=s).r_ex for s in range(args.noise_seeds)])
        by_h.setdefault(h, []).append((r[base_dt], r[base_dt / 2]))
    lines = [
        f"best controller of each run, R_ex averaged over {args.noise_seeds} noise seeds\n",
        "| h (m) | runs | R_ex, dt 0.01 s | R_ex, dt 0.005 s | change, mean +- std "
        "| seed spread (std over runs) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for h, pairs in sorted(by_h.items()):
        a = np.array(pairs)
        diff = a[:, 1] - a[:, 0]
        lines.append(
            f"| {h:g} | {len(a)} | {a[:, 0].mean():.1f} +- {a[:, 0].std():.1f} "
            f"| {a[:, 1].mean():.1f} +- {a[:, 1].std():.1f} "
            f"| {diff.mean():+.1f} +- {diff.std():.1f} "
            f"| {a[:, 0].std():.1f} |"
        )
    print("\n".join(lines))


if __name__ == "__main__":
    main()
