"""Pairwise IRF: the one-call jitted fast path against a Python loop over pairs.

The paper's hexapod setting: d = 12 joint-angle sensors, n = 20 pairs, binned
plug-in with 10 bins on (-1, 1). The loop calls the binned estimator's public
``predictive_information`` / ``entropy`` on each pair's two columns, as a user
would without the pairwise estimator. Both give the same value (checked).

Run ``python benchmarks/bench_pairwise.py``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from infomotiv import estimators

D, PAIRS, BINS, RANGE = 12, 20, 10, (-1.0, 1.0)


def stream(T: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    phase = np.linspace(0, 40 * math.pi, T)[:, None] + rng.uniform(0, 2 * math.pi, D)
    return np.sin(phase) * 0.9 + 0.05 * rng.normal(size=(T, D))


def best_of(f, repeats: int) -> tuple[float, float]:
    value = f()
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best, value


def main() -> None:
    fast = estimators.get("pairwise", pairs=PAIRS, seed=0, bins=BINS, range=RANGE)
    inner = estimators.get("binned", bins=BINS, range=RANGE)
    print("| T | measure | fast path | loop over pairs | loop / fast |")
    print("|---|---|---|---|---|")
    for T in (100, 1000, 10000):
        S = stream(T)
        fast.entropy(S)
        pairs = [list(p) for p in fast.pairs_]
        for name in ("predictive_information", "entropy"):
            f_fast = lambda: getattr(fast, name)(S)  # noqa: B023, E731
            f_loop = lambda: sum(getattr(inner, name)(S[:, p]) for p in pairs)  # noqa: B023, E731
            reps = 200 if T <= 1000 else 30
            t_fast, v_fast = best_of(f_fast, reps)
            t_loop, v_loop = best_of(f_loop, reps)
            assert math.isclose(v_fast, v_loop, rel_tol=1e-12), (v_fast, v_loop)
            print(
                f"| {T} | {name} | {t_fast * 1e6:.0f} us | {t_loop * 1e6:.0f} us "
                f"| {t_loop / t_fast:.1f}x |"
            )


if __name__ == "__main__":
    main()
