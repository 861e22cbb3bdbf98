"""Benchmark: the per-call overhead of the binned estimator's public API (issue 24).

A binned H or one-step PI call at T = 2000 (one cart-pole episode) against
1/100 of the same call at T = 2e5, on the same kind of data (a wrapped random
walk, 30 bins on [-pi, pi], normalised as the run's IRF is): if the API added
nothing per call the ratio would be 1 (the work is linear in T); the target
of issue 24 is at most 1.5, i.e. the per-call overhead at most half the work
of a T = 2000 call. Also shown: the jitted kernel alone at T = 2000 (the 1-D
kernel the public method calls for one plain column after its checks) and
the run loop's fast path per episode (:meth:`Estimator._batch_irf` on a batch
of 4 episodes, validation done once per run).

Rounds are interleaved, each the best of 40 short bursts (20 calls at
T = 2000, one at T = 2e5), and the best over rounds is shown: on a loaded
machine the minimum is the least disturbed time (timeit's advice).

Run:  python benchmarks/bench_estimator_overhead.py [--rounds 7]
"""

from __future__ import annotations

import argparse
import math
import platform
import time
import timeit

import numpy as np

from infomotiv import estimators
from infomotiv.estimators import _binned_kernels as K


def trace(T: int, seed: int = 0) -> np.ndarray:
    walk = np.cumsum(np.random.default_rng(seed).normal(scale=0.2, size=T))
    return np.pi - np.mod(np.pi - walk, 2 * np.pi)


def per_call(fn, number: int) -> float:
    """The best of 40 short bursts (a burst fits in a time slice of a loaded machine)."""
    return min(timeit.repeat(fn, number=number, repeat=40)) / number


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    est = estimators.get("binned", bins=30, range=(-math.pi, math.pi), normalise=True)
    small, big = trace(2000), trace(200_000, seed=1)
    S = np.repeat(small.reshape(-1, 1, 1), 4, axis=1)  # a batch of 4 episodes
    cols, one, zero = np.array([0]), np.array([1.0]), np.array([0.0])
    calls = {
        "PI": (lambda: est.predictive_information(small), lambda: est.predictive_information(big),
               lambda: K._pi_1d_lag1(small, -math.pi, math.pi, 30),
               lambda: est._batch_irf("pi", S, cols, one, zero)),
        "H": (lambda: est.entropy(small), lambda: est.entropy(big),
              lambda: K._entropy_1d(small, -math.pi, math.pi, 30),
              lambda: est._batch_irf("entropy", S, cols, one, zero)),
    }  # fmt: skip
    for fns in calls.values():
        for f in fns:
            f()  # compile
    best: dict[str, list[float]] = {k: [math.inf] * 4 for k in calls}
    for _ in range(args.rounds):
        for k, (api_small, api_big, kernel, batch) in calls.items():
            t = best[k]
            t[0] = min(t[0], per_call(api_small, 20))
            t[1] = min(t[1], per_call(api_big, 1))
            t[2] = min(t[2], per_call(kernel, 20))
            t[3] = min(t[3], per_call(batch, 20) / 4)
    print(f"{time.strftime('%Y-%m-%d')} {platform.platform()} ({platform.processor()})")
    print("| measure | API, T=2000 | API, T=2e5, /100 | ratio (target <= 1.5) "
          "| kernel, T=2000 | run loop's fast path, per episode |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for k, (t_small, t_big, t_kernel, t_batch) in best.items():
        print(f"| {k} | {t_small * 1e6:.2f} us | {t_big / 100 * 1e6:.2f} us "
              f"| {t_small / (t_big / 100):.2f} | {t_kernel * 1e6:.2f} us "
              f"| {t_batch * 1e6:.2f} us |")  # fmt: skip


if __name__ == "__main__":
    main()
