"""KSG mutual information: infomotiv's "ksg" side by side with published implementations.

Bivariate Gaussian with correlation rho = 0.9 per coordinate pair, k = 4, KSG
algorithm 1 (max-norm), single thread everywhere:

* 1-D x 1-D at N = 10^3, 10^4, 10^5; 2-D x 2-D (x_c, y_c correlated pairwise)
  at N = 10^4, 10^5;
* peers: scikit-learn ``mutual_info_regression`` (1-D only), the same KSG
  algorithm 1 on scipy's ``cKDTree`` (k-NN query, then ``query_ball_point``
  counts, max-norm), infomeasure ``mutual_information(approach="ksg")`` and
  NPEET's ``mi`` (the ``npeet-plus`` fork on PyPI, the same code as
  github.com/gregversteeg/NPEET), each where installed;
* the issue-24 target is printed at the end: at N = 10^5, 1-D, scikit-learn's
  time over ours (target >= 12); ``--target ROUNDS`` measures only that case,
  in ROUNDS interleaved rounds of scikit-learn, ours on one thread and ours
  on all of numba's threads, and prints the medians of the per-round ratios
  (wall and CPU time) with the thread count;
* ``--theiler``: also the cost of a Theiler window (``theiler=w``) on MI and
  TE (k = l = 1) of AR(1) series at N = 10^4 and 10^5;
* every repeat runs all implementations back to back, the best of the repeats
  is reported, so a busy machine slows all of them alike;
* infomotiv's estimate is checked against a brute-force O(N^2) evaluation of
  the same formula for N <= 10^4.

Run ``python benchmarks/bench_ksg.py [--out table.md]``; estimates are in nats.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time

import numpy as np
from scipy.special import digamma

from infomotiv import estimators

RHO = 0.9
K = 4


def data(n: int, d: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, d))
    y = RHO * x + math.sqrt(1 - RHO * RHO) * rng.normal(size=(n, d))
    return x, y


def brute_ksg1(x: np.ndarray, y: np.ndarray, k: int, chunk: int = 400) -> float:
    """KSG algorithm 1 by exhaustive distances, in row chunks (O(N^2) time)."""
    n = len(x)
    z = np.hstack((x, y))
    total = 0.0
    for a in range(0, n, chunk):
        b = min(n, a + chunk)
        dz = np.abs(z[a:b, None, :] - z[None, :, :]).max(-1)
        dx = np.abs(x[a:b, None, :] - x[None, :, :]).max(-1)
        dy = np.abs(y[a:b, None, :] - y[None, :, :]).max(-1)
        rows = np.arange(b - a)
        dz[rows, rows + a] = np.inf  # exclude the point itself
        eps = np.partition(dz, k - 1, axis=1)[:, k - 1]
        nx = (dx < eps[:, None]).sum(1) - 1
        ny = (dy < eps[:, None]).sum(1) - 1
        total += (digamma(nx + 1) + digamma(ny + 1)).sum()
    return float(digamma(k) + digamma(n) - total / n)


def ckdtree_ksg1(x: np.ndarray, y: np.ndarray, k: int) -> float:
    """KSG algorithm 1 on scipy's cKDTree: the k-th neighbour in the joint
    space (the query returns the point itself first), then the marginal points
    strictly within eps (``<= nextafter(eps, 0)``), max-norm throughout."""
    from scipy.spatial import cKDTree

    n = len(x)
    z = np.hstack((x, y))
    eps = cKDTree(z).query(z, k=k + 1, p=np.inf)[0][:, -1]
    r = np.nextafter(eps, 0.0)
    nx = cKDTree(x).query_ball_point(x, r, p=np.inf, return_length=True) - 1
    ny = cKDTree(y).query_ball_point(y, r, p=np.inf, return_length=True) - 1
    return float(digamma(k) + digamma(n) - np.mean(digamma(nx + 1) + digamma(ny + 1)))


def peers(d: int) -> dict:
    out = {}
    est = estimators.get("ksg", k=K, base="e", standardise=False)
    out["infomotiv ksg"] = lambda x, y: est.mutual_information(x, y)
    if d == 1:
        try:
            from sklearn.feature_selection import mutual_info_regression

            out["scikit-learn"] = lambda x, y: float(
                mutual_info_regression(x, y[:, 0], n_neighbors=K, random_state=0)[0]
            )
        except ImportError:  # pragma: no cover - optional peer
            print("scikit-learn not installed: pip install scikit-learn", file=sys.stderr)
    out["scipy cKDTree"] = lambda x, y: ckdtree_ksg1(x, y, K)
    try:
        import infomeasure as im

        out["infomeasure"] = lambda x, y: float(
            im.mutual_information(x, y, approach="ksg", k=K, base="e")
        )
    except ImportError:  # pragma: no cover - optional peer
        print("infomeasure not installed: pip install infomeasure", file=sys.stderr)
    try:
        from npeet_plus import mi as npeet_mi

        out["NPEET"] = lambda x, y: float(npeet_mi(x, y, k=K, base=math.e))
    except ImportError:  # pragma: no cover - optional peer
        print("NPEET not installed: pip install npeet-plus", file=sys.stderr)
    return out


def run(cases, repeats: int) -> list[dict]:
    rows = []
    for d, n in cases:
        x, y = data(n, d)
        impls = peers(d)
        for f in impls.values():  # warm-up: numba compilation, imports
            f(x[:200], y[:200])
        best = {name: math.inf for name in impls}
        value = {}
        reps = repeats if n <= 10**4 else max(1, repeats // 2)
        for _ in range(reps):
            for name, f in impls.items():
                t = time.perf_counter()
                value[name] = f(x, y)
                best[name] = min(best[name], time.perf_counter() - t)
        exact = -0.5 * d * math.log(1 - RHO * RHO)
        brute = brute_ksg1(x, y, K) if n <= 10**4 else None
        rows.append({"d": d, "n": n, "best": best, "value": value, "exact": exact, "brute": brute})
        print(f"done d={d} n={n}", file=sys.stderr)
    return rows


def table(rows: list[dict]) -> str:
    names = []
    for r in rows:
        for name in r["best"]:
            if name not in names:
                names.append(name)
    peer_names = [n for n in names if n != "infomotiv ksg"]
    head = ["x, y dims", "N", "closed form", "infomotiv ksg", "= brute force"]
    for p in peer_names:
        head += [p, f"{p} / ours"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        ours = r["best"]["infomotiv ksg"]
        v = r["value"]["infomotiv ksg"]
        brute = r["brute"]
        check = "n/a (too big)" if brute is None else f"{abs(v - brute):.1e} off"
        cells = [
            f"{r['d']} x {r['d']}",
            f"{r['n']:.0e}".replace("e+0", "e"),
            f"{r['exact']:.4f}",
            f"{ours * 1e3:.1f} ms ({v:.4f})",
            check,
        ]
        for p in peer_names:
            if p in r["best"]:
                t = r["best"][p]
                cells += [f"{t * 1e3:.1f} ms ({r['value'][p]:.4f})", f"{t / ours:.1f}x"]
            else:
                cells += ["cannot (1-D y only)", "-"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def target(rows: list[dict]) -> str:
    """The issue-24 line: scikit-learn's time over ours at N = 10^5, 1-D."""
    for r in rows:
        if r["d"] == 1 and r["n"] == 10**5 and "scikit-learn" in r["best"]:
            ratio = r["best"]["scikit-learn"] / r["best"]["infomotiv ksg"]
            verdict = "met" if ratio >= 12 else "NOT met"
            return (
                f"1-D KSG MI at N = 1e5: scikit-learn / ours = {ratio:.1f}x "
                f"(target >= 12x: {verdict})"
            )
    return "1-D KSG MI at N = 1e5 with scikit-learn: not run"


def target_rounds(rounds: int) -> str:
    """The issue-24 ratio measured on its own: 1-D x 1-D, N = 10^5, k = 4, in
    ``rounds`` interleaved rounds of scikit-learn (single-threaded), ours on
    one thread and ours on all of numba's threads; the median over rounds of
    each round's ratio, wall and CPU time (CPU time only means something for
    the single-threaded runs; the machine's other jobs inflate wall time)."""
    import numba
    from sklearn.feature_selection import mutual_info_regression

    x, y = data(10**5, 1)
    threads = numba.config.NUMBA_NUM_THREADS
    impls = {
        "scikit-learn": lambda: float(
            mutual_info_regression(x, y[:, 0], n_neighbors=K, random_state=0)[0]
        ),
        "ours, 1 thread": lambda: estimators.get(
            "ksg", k=K, base="e", standardise=False
        ).mutual_information(x, y),
        f"ours, {threads} threads": lambda: estimators.get(
            "ksg", k=K, base="e", standardise=False, n_jobs=-1
        ).mutual_information(x, y),
    }
    for f in impls.values():  # warm-up: compilation
        f()
    wall = {name: [] for name in impls}
    cpu = {name: [] for name in impls}
    value = {}
    for _ in range(rounds):
        for name, f in impls.items():
            t, c = time.perf_counter(), time.process_time()
            value[name] = f()
            wall[name].append(time.perf_counter() - t)
            cpu[name].append(time.process_time() - c)
    ref = "scikit-learn"
    lines = [
        f"1-D KSG MI at N = 1e5, k = 4: {rounds} interleaved rounds, medians "
        f"(numba threads: {threads}; scikit-learn single-threaded)",
        "| implementation | wall | CPU | estimate | scikit-learn / it, wall | ... CPU |",
        "|---|---|---|---|---|---|",
    ]
    for name in impls:
        rw = np.median(np.array(wall[ref]) / np.array(wall[name]))
        rc = np.median(np.array(cpu[ref]) / np.array(cpu[name]))
        lines.append(
            f"| {name} | {np.median(wall[name]) * 1e3:.1f} ms | "
            f"{np.median(cpu[name]) * 1e3:.1f} ms | {value[name]:.6f} | {rw:.1f}x | "
            + ("(threads)" if "threads" in name else f"{rc:.1f}x")
            + " |"
        )
    one = np.median(np.array(wall[ref]) / np.array(wall["ours, 1 thread"]))
    verdict = "met" if one >= 12 else "NOT met"
    lines.append(
        f"\nissue 24: scikit-learn / ours (1 thread, wall) = {one:.1f}x (target >= 12x: {verdict})"
    )
    return "\n".join(lines)


def ar1(n: int, a: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    e = rng.normal(size=n)
    s = np.empty(n)
    s[0] = e[0]
    for t in range(1, n):
        s[t] = a * s[t - 1] + e[t]
    return s


def theiler_table(repeats: int) -> str:
    """Time of MI (x_t, x_{t+1}) and TE (k = l = 1) with a Theiler window w
    against w = 0, on AR(1) series (a = 0.9: strongly autocorrelated)."""
    lines = [
        "| measure | N | theiler | time | estimate (nats) | time / theiler=0 |",
        "|---|---|---|---|---|---|",
    ]
    for n in (10**4, 10**5):
        x = ar1(n + 1, 0.9, 1)
        src = ar1(n + 1, 0.5, 2)
        tgt = 0.5 * np.r_[0.0, src[:-1]] + ar1(n + 1, 0.6, 3)
        for name in ("MI", "TE"):
            base = None
            for w in (0, 10, 100):
                est = estimators.get("ksg", k=K, base="e", standardise=False, theiler=w)
                best = math.inf
                for _ in range(max(1, repeats // (1 if n <= 10**4 else 2))):
                    t = time.perf_counter()
                    if name == "MI":
                        v = est.mutual_information(x[:-1], x[1:])
                    else:
                        v = est.transfer_entropy(src, tgt)
                    best = min(best, time.perf_counter() - t)
                base = best if w == 0 else base
                ms = best * 1e3
                lines.append(
                    f"| {name} | {n:.0e} | {w} | {ms:.1f} ms | {v:.4f} | {best / base:.2f}x |"
                )
        print(f"done theiler n={n}", file=sys.stderr)
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", help="also write the markdown table here (atomically)")
    ap.add_argument("--quick", action="store_true", help="N <= 10^4 only")
    ap.add_argument("--theiler", action="store_true", help="also time Theiler windows")
    ap.add_argument(
        "--target",
        type=int,
        metavar="ROUNDS",
        help="only the issue-24 ratio (N = 1e5, 1-D) in ROUNDS interleaved rounds",
    )
    args = ap.parse_args()
    if args.target:
        print(target_rounds(args.target))
        return
    cases = [(1, 10**3), (1, 10**4), (1, 10**5), (2, 10**4), (2, 10**5)]
    if args.quick:
        cases = [c for c in cases if c[1] <= 10**4]
    rows = run(cases, args.repeats)
    text = table(rows) + "\n\n" + target(rows)
    if args.theiler:
        estimators.get("ksg", theiler=2).transfer_entropy(np.arange(50.0), np.arange(50.0) ** 2)
        text += "\n\n" + theiler_table(args.repeats)
    print(text)
    if args.out:
        folder = os.path.dirname(os.path.abspath(args.out))
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(text + "\n")
        os.replace(tmp, args.out)


if __name__ == "__main__":
    main()
