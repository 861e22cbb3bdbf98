"""Does the intrinsic reward's effect on the cart-pole depend on the learner?

The cart-pole finding (controller B, wrapped angle input, entropy and PI IRFs
at gamma = 1.25 % against gamma = 0) repeated with each learner, through
``experiments.sweep`` with a ``learner`` axis:

* ``pgpe``: the paper's PGPE (``experiments.PAPER_PGPE``: alpha 0.1,
  sigma_init 5, 2 symmetric pairs, max-reward normalisation, plain steps);
* ``pgpe-clipup``: the same PGPE with centred-rank fitness shaping, ClipUp
  (alpha 0.1, max_speed 0.2) and sigma_max_change 0.2 (pgpelib's recipe);
* ``cma``: pycma's CMA-ES, sigma_init 5, its default population (14 for 29
  parameters), run for the same number of *episodes* (``batches * 4 / 14``
  batches).

gamma = 0 runs learn from R_ex alone (``irf=None``; with gamma = 0 the IRF
does not change the learner's reward). Per run the score is the mean R_ex over
the last 10 % of its batches; per learner and IRF the table gives mean +-
standard error over seeds and the two-sided Mann-Whitney U p-value of the
scores against gamma = 0 (``scipy.stats.mannwhitneyu``).

Run:  nice python benchmarks/sweep_learners.py --seeds 20 --batches 3000 --out DIR
      [--jobs 2] [--md table.md]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # pycma's small products: 1 thread
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.stats import mannwhitneyu  # noqa: E402

from infomotiv import experiments  # noqa: E402

PGPE_EPISODES_PER_BATCH = 4
CMA_POPSIZE = 14  # pycma's 4 + floor(3 ln 29)

LEARNERS = {
    "pgpe": ("pgpe", {}),
    "pgpe-clipup": (
        "pgpe",
        {"optimizer": "clipup", "fitness_shaping": "centered-ranks", "sigma_max_change": 0.2},
    ),
    "cma": ("cma", {"sigma_init": 5.0, "popsize": CMA_POPSIZE}),
}
CELLS = [(None, 0.0), ("pi", 0.0125), ("entropy", 0.0125)]


def configs(seeds: int, batches: int) -> list[dict]:
    """Seed-major, so that a sweep cut short has the same seeds in every cell."""
    out = []
    for seed in range(seeds):
        for label, (learner, lp) in LEARNERS.items():
            b = batches
            if learner == "cma":
                b = round(batches * PGPE_EPISODES_PER_BATCH / CMA_POPSIZE)
            for irf, gamma in CELLS:
                out.append(
                    {
                        "task": "cartpole-swingup",
                        "task_params": {"controller": "B"},
                        "learner": learner,
                        "learner_params": dict(lp),
                        "irf": irf,
                        "gamma": gamma,
                        "batches": b,
                        "seed": seed,
                        "_label": label,
                    }
                )
    return out


def score(res: experiments.RunResult) -> float:
    n = len(res.r_ex)
    return float(res.r_ex[-max(1, n // 10) :].mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--batches", type=int, default=3000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", required=True)
    ap.add_argument("--md", default=None, help="write the table (markdown) here")
    args = ap.parse_args()

    cfgs = configs(args.seeds, args.batches)
    labels = [c.pop("_label") for c in cfgs]
    t0 = time.perf_counter()
    results = experiments.sweep(args.out, configs=cfgs, n_jobs=args.jobs, progress=False)
    wall = time.perf_counter() - t0
    cpu = sum(r.wall_time for r in results)

    table: dict[str, dict[str, list[float]]] = {}
    for label, cfg, res in zip(labels, cfgs, results, strict=True):
        cell = "none" if cfg["irf"] is None else cfg["irf"]
        table.setdefault(label, {}).setdefault(cell, []).append(score(res))
    lines = [
        f"{args.seeds} seeds (0-{args.seeds - 1}); PGPE {args.batches} batches x 4 episodes, "
        f"CMA-ES {round(args.batches * 4 / CMA_POPSIZE)} batches x {CMA_POPSIZE} episodes "
        f"(the same {args.batches * 4} episodes); score: mean R_ex over the last 10 % of the "
        "batches.",
        "",
        "| learner | IRF | gamma | score (mean +- s.e.) | median | p vs gamma = 0 |",
        "| --- | --- | ---: | ---: | ---: | ---: |",
    ]
    summary = {}
    for label, cells in table.items():
        base = np.asarray(cells["none"])
        for cell, vals in cells.items():
            v = np.asarray(vals)
            se = v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan")
            p = (
                float(mannwhitneyu(v, base, alternative="two-sided").pvalue)
                if cell != "none"
                else None
            )
            gamma = "0" if cell == "none" else "1.25 %"
            lines.append(
                f"| {label} | {'-' if cell == 'none' else cell} | {gamma} | "
                f"{v.mean():.0f} +- {se:.0f} | {np.median(v):.0f} | "
                f"{'-' if p is None else f'{p:.2g}'} |"
            )
            summary[f"{label}/{cell}"] = {"scores": v.tolist(), "p": p}
    md = "\n".join(lines)
    print(md)
    print(
        f"\n{len(results)} runs, {cpu / 60:.1f} min summed over runs (wall time inside each run), "
        f"{wall / 60:.1f} min wall, "
        f"{args.jobs} jobs; {platform.machine()}, Python {platform.python_version()}"
    )
    if args.md:
        with open(args.md, "w") as f:
            f.write(md + "\n")
        with open(os.path.splitext(args.md)[0] + ".json", "w") as f:
            json.dump({"summary": summary, "cpu_s": cpu, "wall_s": wall}, f)


if __name__ == "__main__":
    main()
