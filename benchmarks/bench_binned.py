"""Benchmark: binned entropy and one-step PI, infomotiv vs numpy and published peers.

Side by side in one run, on the same data (a wrapped random-walk "pole angle",
30 bins on [-pi, pi]), T = 2000 (one episode) and T = 10**6. Every peer's
estimate is printed next to its time so a fast wrong answer shows.

Run:  python benchmarks/bench_binned.py [--quick]
Peers (optional, ``pip install infomeasure pyitlib``) are skipped if absent.
"""

from __future__ import annotations

import argparse
import math
import platform
import timeit
from collections.abc import Callable

import numpy as np

from infomotiv import estimators

BINS = 30
LO, HI = -math.pi, math.pi


def make_trace(T: int, seed: int = 0) -> np.ndarray:
    walk = np.cumsum(np.random.default_rng(seed).normal(scale=0.2, size=T))
    return np.pi - np.mod(np.pi - walk, 2 * np.pi)


def numpy_codes(s: np.ndarray) -> np.ndarray:
    return np.clip(np.floor((s - LO) * (BINS / (HI - LO))), 0, BINS - 1).astype(np.int64)


def numpy_entropy(s: np.ndarray) -> float:
    p = np.bincount(numpy_codes(s), minlength=BINS) / len(s)
    p = p[p > 0]
    return float(-(p * np.log2(p)).sum())


def numpy_pi(s: np.ndarray) -> float:
    c = numpy_codes(s)
    joint = np.bincount(c[:-1] * BINS + c[1:], minlength=BINS * BINS).reshape(BINS, BINS)
    p = joint / joint.sum()
    px, py = p.sum(1), p.sum(0)
    nz = p > 0
    return float((p[nz] * np.log2(p[nz] / np.outer(px, py)[nz])).sum())


def _bare_kernels() -> tuple[Callable, Callable]:
    """Histogram loops with no validation and no entropy: the floor to compare with."""
    from numba import njit

    @njit(cache=True)
    def hist(s):
        w = BINS / (HI - LO)
        c = np.zeros(BINS, np.int64)
        for v in s:
            k = min(max(int((v - LO) * w), 0), BINS - 1)
            c[k] += 1
        return c

    @njit(cache=True)
    def hist2(s):
        w = BINS / (HI - LO)
        c = np.zeros(BINS * BINS, np.int64)
        prev = min(max(int((s[0] - LO) * w), 0), BINS - 1)
        for v in s[1:]:
            k = min(max(int((v - LO) * w), 0), BINS - 1)
            c[prev * BINS + k] += 1
            prev = k
        return c

    return (lambda s: _nan_of(hist(s)), lambda s: _nan_of(hist2(s)))


def _nan_of(_counts) -> float:
    return float("nan")  # a histogram is not an estimate; shown as NaN


def peers() -> dict[str, tuple[Callable, Callable]]:
    """name -> (entropy(s), pi(s)) for each importable peer, on the same binning."""
    out: dict[str, tuple[Callable, Callable]] = {}
    est = estimators.get("binned", bins=BINS, range=(LO, HI))
    out["infomotiv"] = (est.entropy, est.predictive_information)
    out["numpy (bincount)"] = (numpy_entropy, numpy_pi)
    out["bare jitted histogram (floor)"] = _bare_kernels()
    try:
        import infomeasure as im

        def im_h(s):
            return im.entropy(numpy_codes(s), approach="discrete", base=2)

        def im_pi(s):
            c = numpy_codes(s)
            return im.mutual_information(c[:-1], c[1:], approach="discrete", base=2)

        out[f"infomeasure {im.__version__}"] = (im_h, im_pi)
    except Exception as exc:  # pragma: no cover - optional peer
        print(f"# infomeasure unavailable: {exc}")
    try:
        from pyitlib import discrete_random_variable as drv

        def pyit_h(s):
            return float(drv.entropy(numpy_codes(s), base=2))

        def pyit_pi(s):
            c = numpy_codes(s)
            return float(drv.information_mutual(c[:-1], c[1:], base=2))

        out["pyitlib"] = (pyit_h, pyit_pi)
    except Exception as exc:  # pragma: no cover - optional peer
        print(f"# pyitlib unavailable: {exc}")
    return out


def best_time(fn: Callable, arg, budget: float = 0.5) -> float:
    fn(arg)
    n = max(1, int(budget / max(timeit.timeit(lambda: fn(arg), number=1), 1e-7)))
    return min(timeit.repeat(lambda: fn(arg), number=n, repeat=5)) / n


def fmt(t: float) -> str:
    return f"{t * 1e6:.1f} us" if t < 1e-3 else f"{t * 1e3:.2f} ms"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="smaller time budget")
    args = ap.parse_args()
    budget = 0.1 if args.quick else 0.5
    print(f"# {platform.processor() or platform.machine()}, numpy {np.__version__}")
    rows = []
    all_peers = peers()
    for T in (2000, 10**6):
        s = make_trace(T)
        base_h = base_pi = None
        for name, (h, pi) in all_peers.items():
            b = budget if T == 2000 else budget * 4
            th, tp = best_time(h, s, b), best_time(pi, s, b)
            if base_h is None:
                base_h, base_pi = th, tp
            rows.append((T, name, th, h(s), th / base_h, tp, pi(s), tp / base_pi))
    print(
        "| T | implementation | H time | H (bits) | x infomotiv "
        "| PI time | PI (bits) | x infomotiv |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for T, name, th, hv, rh, tp, pv, rp in rows:
        print(
            f"| {T:.0e} | {name} | {fmt(th)} | {hv:.6f} | {rh:.1f} | {fmt(tp)} | {pv:.6f} "
            f"| {rp:.1f} |"
        )


if __name__ == "__main__":
    main()
