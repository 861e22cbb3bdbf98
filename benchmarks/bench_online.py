"""Benchmark: the streaming binned estimator against recomputing the window.

A dense intrinsic reward needs, at every step, the local PI of the newest pair
against the last W samples. Side by side in one run, on the same stream (a
wrapped random-walk "pole angle", 30 bins on [-pi, pi]):

* ``OnlineBinned.update_many`` (one jitted call for the whole stream) and
  ``OnlineBinned.update`` (one Python call per sample, as an environment step
  makes it), against
* the batch ``BinnedEstimator`` recomputing PI and the local PI on the window at
  every step (what one would write without a streaming estimator),

for windows W = 100 and 1000. Each line prints samples per second and the
ratio to the batch recomputation, and the largest difference between the two
(to be ~1e-15: a fast wrong answer shows).

Run:  python benchmarks/bench_online.py [--quick]
"""

from __future__ import annotations

import argparse
import math
import platform
import time

import numpy as np

from infomotiv.estimators import BinnedEstimator, OnlineBinned

BINS = 30
RANGE = (-math.pi, math.pi)


def make_trace(T: int, seed: int = 0) -> np.ndarray:
    walk = np.cumsum(np.random.default_rng(seed).normal(scale=0.2, size=T))
    return np.pi - np.mod(np.pi - walk, 2 * np.pi)


def best_of(fn, rounds: int) -> float:
    best = math.inf
    for _ in range(rounds):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter streams")
    args = ap.parse_args()
    n_fast = 200_000 if args.quick else 2_000_000
    n_calls = 50_000 if args.quick else 400_000
    n_batch = 2_000 if args.quick else 10_000
    rounds = 3
    print(f"# {platform.node()} {platform.processor() or platform.machine()}, "
          f"python {platform.python_version()}; best of {rounds} rounds")  # fmt: skip
    batch = BinnedEstimator(bins=BINS, range=RANGE)
    for W in (100, 1000):
        x = make_trace(max(n_fast, n_batch))
        est = OnlineBinned("pi", window=W, bins=BINS, range=RANGE)
        est.update_many(x[:10])  # compile outside the timing

        def many(est=est, x=x):
            est.reset()
            est.update_many(x[:n_fast])

        xs = x[:n_calls].tolist()

        def calls(est=est, xs=xs):
            est.reset()
            up = est.update
            for v in xs:
                up(v)

        def recompute(x=x, W=W):
            for t in range(W, n_batch):
                w = x[t - W + 1 : t + 1]
                batch.predictive_information(w)
                batch.local_predictive_information(w)

        t_many = best_of(many, rounds) / n_fast
        t_calls = best_of(calls, rounds) / n_calls
        t_batch = best_of(recompute, 1) / (n_batch - W)
        # the same numbers: the window's PI and the newest local value
        est.reset()
        local = est.update_many(x[:n_batch])
        w = x[n_batch - W : n_batch]
        err = max(
            abs(est.value - batch.predictive_information(w)),
            abs(local[-1] - batch.local_predictive_information(w)[-1]),
        )
        print(f"W = {W:5d}: update_many {1 / t_many:12,.0f} samples/s ({t_batch / t_many:8.0f}x), "
              f"update {1 / t_calls:10,.0f} calls/s ({t_batch / t_calls:6.0f}x), "
              f"batch recompute {1 / t_batch:8,.0f} steps/s; "
              f"max |online - batch| {err:.1e}")  # fmt: skip


if __name__ == "__main__":
    main()
