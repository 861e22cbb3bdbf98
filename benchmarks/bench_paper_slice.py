"""Benchmark: the paper's full controller-B figure, scaled from a slice (issue 24).

``paper:cartpole-B`` is 900 runs of 10000 batches: per seed 2 IRFs x 4
non-zero gammas plus the gamma = 0 run both IRFs share (the sweep's
``irf=["entropy", "pi"]``). This script runs every run of the first
``--seeds`` seeds exactly as the sweep does (``experiments.run`` with ``out=``
a fresh folder, records written), times each in CPU seconds of this process,
and scales: 900 runs x the mean CPU seconds per run / 2 cores. On a shared,
loaded machine CPU time is the honest measure (wall time counts the other
jobs); the scaled figure is the wall time on 2 idle cores, with the runs
spread over both (the sweep's local engine runs one process per core).

Run:  python benchmarks/bench_paper_slice.py [--seeds 1] [--batches 10000]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

from infomotiv import experiments

GAMMAS = (0.0125, 0.025, 0.0375, 0.05)
B = {"controller": "B"}


def slice_configs(seeds: int) -> list[dict]:
    out = []
    for seed in range(seeds):
        out.append({"irf": ["entropy", "pi"], "gamma": 0.0, "seed": seed})
        out += [{"irf": irf, "gamma": g, "seed": seed} for irf in ("pi", "entropy")
                for g in GAMMAS]  # fmt: skip
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--batches", type=int, default=10000)
    args = ap.parse_args()
    experiments.run(irf=["entropy", "pi"], batches=2, task_params=B)  # compile
    experiments.run(irf="pi", gamma=0.01, batches=2, task_params=B)
    cpu = []
    with tempfile.TemporaryDirectory(prefix="paper_slice_") as out:
        for kw in slice_configs(args.seeds):
            c, w = time.process_time(), time.perf_counter()
            experiments.run(**kw, task_params=B, batches=args.batches, out=out)
            cpu.append(time.process_time() - c)
            print(f"  {kw['irf']!s:18s} gamma {kw['gamma']:<7g} seed {kw['seed']}: "
                  f"{cpu[-1]:.2f} CPU s ({time.perf_counter() - w:.1f} s wall)",
                  flush=True)  # fmt: skip
    per_run = statistics.mean(cpu) * 10000 / args.batches
    hours = 900 * per_run / 2 / 3600
    print(f"slice: {len(cpu)} runs x {args.batches} batches, {sum(cpu):.1f} CPU s; "
          f"{per_run:.2f} CPU s per 10000-batch run -> paper:cartpole-B (900 runs) on "
          f"2 idle cores: {hours:.2f} h (target < 1 h)")  # fmt: skip


if __name__ == "__main__":
    main()
