"""Benchmark: a whole cart-pole learning run against its episodes alone (issue 24).

For each configuration (controller B; PI and entropy IRF; gamma = 1.25 % and
gamma = 0) one recording pass keeps the policies the run evaluates, then the
rounds time, interleaved (one of each per round, so the load of the shared
machine hits all alike):

* ``run``: ``experiments.run(...)`` of ``--batches`` batches (set-up, the loop,
  the record in memory);
* ``run, out=``: the same with ``out=`` a fresh folder (lock, checkpoints by
  elapsed time, the final record written atomically);
* ``evaluate_batch``: ``task.evaluate_batch(thetas, seeds)`` of the same
  policies and seeds, batch by batch: the episodes alone, the run's floor.

Times are CPU seconds of this process (``time.process_time``; the machine is
shared, so wall time would count other jobs) and the medians over rounds are
reported with the ratios run / evaluate_batch. The targets of issue 24 are
1.2 (run) and 1.25 (run with out=). The script also prints the CPU time of a
10000-batch run, from which the paper's full controller-B figure
(paper:cartpole-B, 900 runs) is scaled to two idle cores.

Run:  python benchmarks/bench_run.py [--batches 10000] [--rounds 3] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from infomotiv import experiments, tasks

CONFIGS = [
    ("PI, gamma 1.25 %", {"irf": "pi", "gamma": 0.0125}),
    ("PI, gamma 0", {"irf": "pi", "gamma": 0.0}),
    ("entropy, gamma 1.25 %", {"irf": "entropy", "gamma": 0.0125}),
    ("entropy, gamma 0", {"irf": "entropy", "gamma": 0.0}),
]
B = {"controller": "B"}


def record_policies(kw: dict, batches: int, seed: int) -> tuple[list, list]:
    """The (thetas, seeds) of every batch of the run (a recording pass)."""
    task = tasks.get("cartpole-swingup", **B)
    seen: list[np.ndarray] = []
    inner = task._episode_arrays

    def spy(thetas, seeds):
        seen.append(thetas.copy())
        return inner(thetas, seeds)

    task._episode_arrays = spy  # an instance attribute: the run's fast path calls it
    experiments.run(task=task, **kw, batches=batches, seed=seed)
    assert len(seen) == batches, "the run did not take the fast path"
    rng = np.random.default_rng([seed, 0x7A5C])  # the run's seed generator
    seeds = [rng.integers(0, 2**31 - 1, 4).tolist() for _ in range(batches)]
    return seen, seeds


def time_run(kw: dict, batches: int, out: Path | None) -> float:
    """CPU seconds of one run (``out``: a fresh folder, so nothing is resumed)."""
    c = time.process_time()
    experiments.run(**kw, task_params=B, batches=batches, seed=1, out=out)
    return time.process_time() - c


def time_episodes(task: tasks.Task, thetas: list, seeds: list) -> float:
    """CPU seconds of evaluate_batch on the run's policies and seeds."""
    c = time.process_time()
    for th, sd in zip(thetas, seeds, strict=True):
        task.evaluate_batch(th, sd)
    return time.process_time() - c


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batches", type=int, default=10000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--json")
    args = ap.parse_args()
    n = args.batches
    task = tasks.get("cartpole-swingup", **B)
    experiments.run(irf="pi", gamma=0.0125, batches=3, seed=0, task_params=B)  # compile
    experiments.run(irf="entropy", gamma=0.0125, batches=3, seed=0, task_params=B)
    rows = []
    tmp = Path(tempfile.mkdtemp(prefix="bench_run_"))
    for label, kw in CONFIGS:
        thetas, seeds = record_policies(kw, n, seed=1)
        times: dict[str, list[float]] = {"run": [], "out": [], "eval": []}
        for r in range(args.rounds):
            times["run"].append(time_run(kw, n, None))
            times["eval"].append(time_episodes(task, thetas, seeds))
            times["out"].append(time_run(kw, n, tmp / f"{label[:3]}{kw['gamma']}-{r}"))
        med = {k: statistics.median(v) for k, v in times.items()}
        rows.append({"config": label, "batches": n, **{f"{k}_cpu_s": v for k, v in med.items()},
                     "run_ratio": med["run"] / med["eval"],
                     "out_ratio": med["out"] / med["eval"]})  # fmt: skip
        print(f"{label:24s} run {med['run']:.2f} s  run+out {med['out']:.2f} s  "
              f"evaluate_batch {med['eval']:.2f} s  ->  run/eval {rows[-1]['run_ratio']:.3f} "
              f"(target 1.2)  out/eval {rows[-1]['out_ratio']:.3f} (target 1.25)",
              flush=True)  # fmt: skip
    per_run = statistics.median(r["run_cpu_s"] for r in rows) * 10000 / n
    full = 900 * per_run / 2 / 3600
    print(
        f"one 10000-batch run: {per_run:.2f} CPU s (median of the configurations); "
        f"paper:cartpole-B, 900 runs on 2 idle cores: {full:.2f} h (target < 1 h)"
    )
    if args.json:
        Path(args.json).write_text(json.dumps({
            "date": time.strftime("%Y-%m-%d"), "machine": platform.platform(),
            "processor": platform.processor(), "rows": rows,
            "cpu_s_per_10000_batch_run": per_run, "paper_cartpole_B_hours_2_cores": full,
        }, indent=1))  # fmt: skip


if __name__ == "__main__":
    main()
