"""Benchmark: a hexapod-rescue learning run against its episodes alone (issue 24).

A ``hexapod-rescue`` run (wall 0.1 m, the paper's T = 1250, its PGPE, the
default pairwise PI with gamma = 1 %) of ``--batches`` batches, its
``task.evaluate_batch`` calls timed inside the run: the ratio of the run's
CPU seconds to those of its episodes is measured in the same run, on the
same episodes, so the load of a shared machine does not enter it (an episode
costs ~100 ms, the loop around it a few ms, less than the noise between two
separate timings). The target of issue 24 is run / episodes <= 1.05.

Run:  python benchmarks/bench_run_hexapod.py [--batches 20] [--rounds 3]
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

from infomotiv import experiments, tasks

KW = {"task": "hexapod-rescue", "irf": "pi", "gamma": 0.01, "seed": 1,
      "task_params": {"wall_height": 0.1}}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batches", type=int, default=20)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    experiments.run(**KW, batches=1)  # compile
    ratios, per_batch = [], []
    for _ in range(args.rounds):
        task = tasks.get("hexapod-rescue", **KW["task_params"])
        inner = task.evaluate_batch
        spent = [0.0]

        def timed(thetas, seeds=None, inner=inner, spent=spent, **kw):
            c = time.process_time()
            try:
                return inner(thetas, seeds, **kw)
            finally:
                spent[0] += time.process_time() - c

        task.evaluate_batch = timed  # an instance attribute: the run's Python path calls it
        c = time.process_time()
        experiments.run(**{**KW, "task": task, "task_params": None}, batches=args.batches)
        total = time.process_time() - c
        ratios.append(total / spent[0])
        per_batch.append((total - spent[0]) / args.batches)
        print(f"  run {total:.2f} CPU s, of which episodes {spent[0]:.2f} s: "
              f"{ratios[-1]:.4f}", flush=True)  # fmt: skip
    r = statistics.median(ratios)
    print(f"hexapod-rescue, {args.batches} batches, T = 1250: run / its episodes {r:.4f} "
          f"(target 1.05); the loop around the episodes "
          f"{statistics.median(per_batch) * 1e3:.1f} ms per batch")  # fmt: skip


if __name__ == "__main__":
    main()
