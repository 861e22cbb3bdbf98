"""The locomotion IRF on noise, a periodic gait and a learned gait (docs table).

R_PI = sum over n = 20 sensor pairs (k, l) of I(S_k, S_l (t+1) ; S_k, S_l (t))
(Zahedi, Martius & Ay 2013, Eqs. locomotion:piu and locomotion:pi), in bits,
on the 12 joint angles mapped to [-1, 1] by the joint limits and binned
uniformly, for T = 300 and 1250 samples, 5 and 10 bins per angle, plug-in,
Miller-Madow and Chao-Shen corrected. The normalised form divides by the bound
20 log2(bins^2) (the column "bound"). Data:

* i.i.d. noise: uniform on [-1, 1]^12 (mean +- std over ``--noise-draws``);
* periodic gait: the hand-set tripod ``handset_cpg_theta()``;
* learned gait: a PGPE result (``--theta best.npy``), if given.

The gaits are the first T iterations of a "hexapod-locomotion" episode, what
the IRF of a run with ``horizon=T`` sees. Pairs: drawn with ``--pair-seed``.
Run: ``python benchmarks/irf_hexapod.py --theta best.npy --out docs/hexapod_irf.md``.
"""

from __future__ import annotations

import argparse

import numpy as np

from infomotiv import estimators, tasks
from infomotiv._io import write_text
from infomotiv.tasks.hexapod import handset_cpg_theta


def angles(theta: np.ndarray, T: int) -> np.ndarray:
    task = tasks.get("hexapod-locomotion", horizon=T)
    S = task.evaluate(theta).sensors[:, :12]
    lo, hi = task.sensor_ranges[:12].T
    return (S - lo) / (hi - lo) * 2 - 1


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--theta", help="a learned controller (.npy)")
    ap.add_argument("--noise-draws", type=int, default=5)
    ap.add_argument("--pair-seed", type=int, default=0)
    ap.add_argument("--out", default="docs/hexapod_irf.md")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    gaits = {"periodic gait": handset_cpg_theta()}
    if args.theta:
        gaits["learned gait"] = np.load(args.theta)
    head = ["T", "bins", "correction", "bound", "i.i.d. noise", *gaits]
    lines = ["| " + " | ".join(head) + " |", "|" + "---:|" * len(head)]
    for T in (300, 1250):
        data = {name: angles(th, T) for name, th in gaits.items()}
        noise = [rng.uniform(-1, 1, (T, 12)) for _ in range(args.noise_draws)]
        for bins in (5, 10):
            for corr in ("none", "miller-madow", "chao-shen"):
                est = estimators.get("pairwise", pairs=20, seed=args.pair_seed, bins=bins,
                                     range=(-1, 1), correction=corr)  # fmt: skip
                nz = np.array([est.predictive_information(x, lag=1) for x in noise])
                cells = [f"{T}", f"{bins}", corr, f"{20 * np.log2(bins**2):.1f}",
                         f"{nz.mean():.2f} +- {nz.std():.2f}"]  # fmt: skip
                cells += [f"{est.predictive_information(x, lag=1):.2f}" for x in data.values()]
                lines.append("| " + " | ".join(cells) + " |")
    table = (
        "R_PI in bits (plain sum of 20 pair terms; normalised = value / bound), "
        f"pairs drawn with seed {args.pair_seed}\n\n" + "\n".join(lines) + "\n"
    )
    print(table)
    write_text(args.out, table)


if __name__ == "__main__":
    main()
