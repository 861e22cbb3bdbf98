"""Write tests/data/run_reference.npz + .json: short runs of experiments.run.

Made with the run loop of main at a5df18c (before the fast path of issue 24),
``python tests/data/make_run_reference.py``; tests/test_run_reference.py checks
that today's run() reproduces every array bit for bit and that the run ids are
unchanged. Do not regenerate it to make that test pass: a difference means the
run loop changed the numbers of earlier records.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from infomotiv import experiments

HERE = Path(__file__).parent
B = {"controller": "B"}

#: (label, run() keyword arguments)
CONFIGS = [
    ("pi-linear", dict(irf="pi", gamma=0.0125, batches=300, seed=0, task_params=B)),
    ("entropy-linear", dict(irf="entropy", gamma=0.0125, batches=300, seed=1, task_params=B)),
    ("pi-gamma0", dict(irf="pi", gamma=0.0, batches=300, seed=2, task_params=B)),
    ("entropy-gamma0", dict(irf="entropy", gamma=0.0, batches=200, seed=3, task_params=B)),
    ("shared-gamma0", dict(irf=["entropy", "pi"], gamma=0.0, batches=200, seed=4)),
    ("none", dict(irf=None, gamma=0.0, batches=200, seed=5)),
    (
        "pi-decaying-half",
        dict(
            irf="pi",
            gamma=0.05,
            combiner="decaying",
            combiner_params={"half_life": 50.0},
            batches=200,
            seed=6,
        ),
    ),
    (
        "entropy-decaying-zero",
        dict(
            irf="entropy",
            gamma=0.05,
            combiner="decaying",
            combiner_params={"zero_at": 120.0},
            batches=200,
            seed=7,
        ),
    ),
    (
        "pi-multiplicative",
        dict(irf="pi", gamma=0.5, combiner="multiplicative", batches=200, seed=8),
    ),
    (
        "entropy-exponential",
        dict(irf="entropy", gamma=0.5, combiner="exponential", batches=200, seed=9),
    ),
    (
        "pi-linear-unwrapped",
        dict(
            irf="pi",
            gamma=0.025,
            batches=200,
            seed=10,
            task_params={"controller": "B", "angle_input": "unwrapped"},
        ),
    ),
    (
        "pi-controller-D",
        dict(irf="pi", gamma=0.0125, batches=150, seed=11, task_params={"controller": "D"}),
    ),
    (
        "pi-linear-rollouts3",
        dict(irf="pi", gamma=0.0125, batches=150, seed=12, learner_params={"rollouts": 3}),
    ),
    (
        "rescue-pi",
        dict(
            task="hexapod-rescue",
            irf="pi",
            gamma=0.01,
            batches=3,
            seed=0,
            task_params={"wall_height": 0.1, "horizon": 60},
        ),
    ),
]

KEYS = ("r_ex", "r_in", "reward", "beta", "best_theta", "mu", "sigma")


def main() -> None:
    arrays: dict[str, np.ndarray] = {}
    meta: dict[str, dict] = {}
    for label, kw in CONFIGS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = experiments.run(**kw)
        for k in KEYS:
            arrays[f"{label}/{k}"] = np.asarray(getattr(res, k), dtype=np.float64)
        for irf, v in res.r_in_by_irf.items():
            arrays[f"{label}/r_in_{irf}"] = np.asarray(v, dtype=np.float64)
        meta[label] = {
            "kwargs": kw,
            "run_id": experiments.run_id(res.config),
            "best_r_ex": repr(float(res.best_r_ex)),
            "unstable_episodes": res.unstable_episodes,
        }
        print(label, meta[label]["run_id"], res.r_ex[-1])
    np.savez_compressed(HERE / "run_reference.npz", **arrays)
    (HERE / "run_reference.json").write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
