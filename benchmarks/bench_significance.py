"""Benchmark: 1000-surrogate permutation test of a binned one-step PI at T = 2000.

infomotiv (surrogate orders drawn once, all surrogates in one parallel jitted
call) side by side with infomeasure's ``statistical_test`` on the same codes.

Run:  python benchmarks/bench_significance.py
"""

from __future__ import annotations

import math
import time

import numpy as np

from infomotiv import estimators

T, BINS, N = 2000, 30, 1000


def timed(fn, repeat: int = 3) -> tuple[float, object]:
    fn()
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    walk = np.cumsum(np.random.default_rng(0).normal(scale=0.2, size=T))
    s = np.pi - np.mod(np.pi - walk, 2 * np.pi)
    est = estimators.get("binned", bins=BINS, range=(-np.pi, np.pi))
    rows = []
    t_ours, res = timed(lambda: est.significance("pi", s, n=N, seed=0))
    rows.append(("infomotiv", t_ours, res.estimate, res.p_value))
    try:
        import infomeasure as im

        codes = np.clip(np.floor((s + np.pi) * (BINS / (2 * np.pi))), 0, BINS - 1).astype(int)

        def peer():
            e = im.estimator(codes[:-1], codes[1:], measure="mi", approach="discrete", base=2)
            r = e.statistical_test(n_tests=N, method="permutation_test")
            return e.result(), r.p_value

        t_im, (value, p) = timed(peer, repeat=1)
        rows.append((f"infomeasure {im.__version__}", t_im, value, p))
    except ImportError as exc:  # pragma: no cover - optional peer
        print(f"# infomeasure unavailable: {exc}")
    print(f"| implementation ({N} surrogates, T={T}) | time | PI (bits) | p-value | x infomotiv |")
    print("|---|---|---|---|---|")
    for name, t, v, p in rows:
        print(f"| {name} | {t * 1e3:.1f} ms | {v:.6f} | {p:.4g} | {t / t_ours:.1f} |")


if __name__ == "__main__":
    main()
